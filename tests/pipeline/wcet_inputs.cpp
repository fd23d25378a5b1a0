#include "wcet_inputs.hpp"

#include <algorithm>
#include <cstring>
#include <new>

#include "lcv/core/random.hpp"

namespace lcv::test {

namespace {

// Rectangle sizes painted, largest first, each covering about kCoverage of the wall (so every
// scale stays visible under the smaller ones): corners for every level of an 8-level ORB pyramid
// with scale factor 1.2 (the coarsest sees the wall 3.6 times smaller).
constexpr std::uint32_t kSizes[] = {48, 32, 21, 14, 9, 6, 4, 2};
constexpr double kCoverage = 0.7;
// The wall is not flat (a flat scene makes the fundamental matrix degenerate, and verification
// would fail): horizontal bands of a kBandRows-th of the image height lie at four depths, with
// disparity and per-frame shift (disparity_px, shift_px) times kBandHalves[b] / 2, so every
// band moves by the same lateral camera motion.
constexpr std::uint32_t kBandRows = 4;  // bands per image height
constexpr std::uint32_t kBandHalves[] = {2, 3, 4, 5};

}  // namespace

Status WcetStereoSource::init(const WcetSceneOptions& options) {
  if (options.width < 64 || options.height < 64 || options.texture_width < options.width * 2 ||
      options.disparity_px == 0 || options.disparity_px % 2U != 0 || options.shift_px % 2U != 0 ||
      options.disparity_px * 5U / 2U >= options.width / 4) {
    return Status::error(StatusCode::kInvalidArgument,
                         "WcetStereoSource: %ux%u images, texture %u, disparity %u px, shift %u "
                         "px do not fit (even disparity and shift, 2.5 x disparity < width / 4)",
                         options.width, options.height, options.texture_width, options.disparity_px,
                         options.shift_px);
  }
  options_ = options;
  const std::size_t texture_bytes = std::size_t{options.texture_width} * options.height;
  texture_.reset(new (std::nothrow) std::uint8_t[texture_bytes]);
  raw_.reset(new (std::nothrow) std::uint8_t[2U * std::size_t{options.width} * options.height]);
  if (!texture_ || !raw_) {
    return Status::error(StatusCode::kCapacityExceeded, "WcetStereoSource: out of memory");
  }
  std::memset(texture_.get(), 128, texture_bytes);
  Pcg32 random(options.seed, 0x77636574ULL);
  const auto below = [&random](std::uint32_t n) { return random.next_u32() % n; };
  for (const std::uint32_t size : kSizes) {
    const auto count = static_cast<std::size_t>(kCoverage * static_cast<double>(texture_bytes) /
                                                (1.5 * size * 1.5 * size));
    for (std::size_t r = 0; r < count; ++r) {
      const std::uint32_t w = size + below(size);
      const std::uint32_t h = size + below(size);
      const std::uint32_t x0 = below(options.texture_width);
      const std::uint32_t y0 = below(options.height);
      // High contrast: dark or bright, never mid grey.
      const std::uint32_t value = below(2) == 0 ? below(70) : 185 + below(71);
      for (std::uint32_t y = y0; y < std::min(options.height, y0 + h); ++y) {
        std::uint8_t* row = texture_.get() + std::size_t{y} * options.texture_width;
        for (std::uint32_t x = 0; x < w; ++x) {
          row[(x0 + x) % options.texture_width] = static_cast<std::uint8_t>(value);
        }
      }
    }
  }
  return Status();
}

RawFrame WcetStereoSource::frame(std::uint32_t index) noexcept {
  const WcetSceneOptions& o = options_;
  const std::uint32_t band_height = std::max(1U, o.height / kBandRows);
  for (std::uint32_t y = 0; y < o.height; ++y) {
    const std::uint32_t halves = kBandHalves[(y / band_height) % 4U];
    const std::size_t start = (std::size_t{index} * (o.shift_px * halves / 2U)) % o.texture_width;
    const std::uint32_t disparity = o.disparity_px * halves / 2U;
    const std::uint8_t* row = texture_.get() + std::size_t{y} * o.texture_width;
    std::uint8_t* out = raw_.get() + std::size_t{y} * 2U * o.width;
    std::size_t left = start;
    std::size_t right = (start + disparity) % o.texture_width;
    for (std::uint32_t x = 0; x < o.width; ++x) {
      out[2U * x] = row[left];
      out[2U * x + 1U] = row[right];
      left = left + 1U == o.texture_width ? 0U : left + 1U;
      right = right + 1U == o.texture_width ? 0U : right + 1U;
    }
  }
  RawFrame raw;
  raw.data = raw_.get();
  raw.width = o.width;
  raw.height = o.height;
  raw.stride = 2U * std::size_t{o.width};
  raw.bytes = raw.stride * o.height;
  raw.format = PixelFormat::kStereoInterleaved16;
  raw.sequence = index;
  return raw;
}

double WcetStereoSource::metres_per_frame(double focal, double baseline) const noexcept {
  const double depth = focal * baseline / static_cast<double>(options_.disparity_px);
  return static_cast<double>(options_.shift_px) * depth / focal;
}

void make_adversarial(const WcetSceneOptions& scene, PipelineConfig* config) {
  const double focal = config->camera.focal;
  const double baseline = config->camera.baseline;
  config->camera = StereoCameraModel{
      scene.width, scene.height, focal, 0.5 * (scene.width - 1.0), 0.5 * (scene.height - 1.0),
      baseline};
  config->calibration_stereo.clear();
  config->calibration_euroc_left.clear();
  config->calibration_euroc_right.clear();
  config->decoder_order = "left_first";
  config->decoder_bayer = "none";
  config->stop_word_fraction = 1.0;
}

Status small_wcet_config(const std::string& vocabulary, WcetSceneOptions* scene,
                         PipelineConfig* config) {
  ConfigSchema schema;
  declare_pipeline_config(&schema, config);
  apply_config_defaults(schema);
  *scene = WcetSceneOptions{};
  scene->width = 256;
  scene->height = 192;
  scene->texture_width = 2048;
  scene->disparity_px = 8;
  scene->shift_px = 6;  // 250 px focal, 0.12 m baseline: 1.5-3.75 m depth, 0.09 m per frame
  config->camera.focal = 250.0;
  config->camera.baseline = 0.12;
  make_adversarial(*scene, config);
  config->vocabulary = vocabulary;
  // Features: 100 per image and 32 RANSAC points per verification (fewer than the putative
  // matches of a pair), ORB on 3 pyramid levels and a 3 x 2 grid: on 256x192 images the campus'
  // 8 levels and 8 x 6 cells leave the coarsest level and the border cells inside ORB's 31-pixel
  // edge, which no texture can fill; small images and counts keep the test fast under qemu.
  OrbOptions& orb = config->odometry.features;
  orb.max_features = 100;
  orb.candidate_features = 400;
  orb.pyramid_levels = 3;
  orb.grid_columns = 3;
  orb.grid_rows = 2;
  // Capacities: the database keeps 12 frames, the constraint ring 6 frames of N_t = 6, the
  // frame store 24 frames — so every candidate (at most 12 frames old) and every stored
  // constraint (query at most 6, match at most 18 frames old) can still be verified. Candidates
  // start after 0.4 m (5 frames); full after 11 frames (constraints), 12 (database), about 18
  // (the map's 24 loops at 2 loop poses per frame), 24 (frame store, trajectory; 4 hypotheses at
  // W = 5, the first window with candidates ending at frame 9): a 36-frame run wraps them all and
  // replaces hypotheses.
  config->frame_store_capacity = 24;
  config->database.max_frames = 12;
  config->sampler.setting = "7";  // the campus setting (BF; TS only)
  GuidedSamplerOptions& sampler = config->sampler.values;
  sampler.pairs_per_frame = 5;
  sampler.candidates_per_frame = 6;
  sampler.window = 5;
  sampler.minimum_travel_m = 0.4;
  sampler.constraint_capacity = 36;
  sampler.verified_history = 128;
  sampler.frame_capacity = 24;
  sampler.hypotheses.capacity = 4;
  sampler.matched_log_capacity = 64;
  config->map.max_loops = 24;
  config->map_loop_burst = 0;    // no loop budget: every loop enters until the map is full
  config->map_min_inliers = 16;  // of at most 32 RANSAC points (campus: 30 of 128)
  config->map.max_windows = 64;
  LCV_RETURN_IF_ERROR(config->finalise());
  config->verifier.max_ransac_points = 32;  // derived by finalise(): set after it
  return Status();
}

}  // namespace lcv::test

// lcv_learn_orb_pattern: learns FastOrbExtractor's binary-test pattern (orb_pattern_learner.hpp:
// greedy rBRIEF selection, ORB section 4.3) and writes it as the committed table
// lib/features/src/orb_pattern_table.cpp.
//
//   lcv_learn_orb_pattern [--output FILE] [--patches N] [--candidates M] [--campus-frames F]
//                         [--campus-seed S] [--max-bias B]
//
// Training patches, all from FastOrbExtractor itself (OrbOptions{}: 500 features, 8 levels of 1.2,
// its detector, orientation and angle bins; the pattern does not influence them):
//   - half of N from the EuRoC excerpt ../shared/data/images/euroc_micro (cam0 and cam1, every
//     image listed in data.csv, 752x480);
//   - half from F rendered campus frames (left and right images, 640x480) of the simulator with
//     world seed S (default 2: not the world of the tests and benchmarks, seed 1), every 10th frame
//     of the demo route.
// From each image it takes `per image` features evenly spread over the response order (feature
// floor(k * count / per_image), k = 0 .. per_image - 1), per_image = ceil(half / images). Images
// decode and render bit-identically on every machine (docs/simulator.md) and the learner is
// integer-only, so the same arguments give the same table. --candidates M: a seeded subset of the
// candidate tests (0: all); --max-bias B: only candidates with |mean - 1/2| <= B / 1000 (0: all;
// an experiment, not used for the committed table). Without --output the table is only
// reported. Progress and the report go to stdout. Exit codes: 0 done, 1 error, 2 usage.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lcv/capture/pgm.hpp"
#include "lcv/capture/stereo_decoder.hpp"
#include "lcv/features/fast_orb.hpp"
#include "lcv/port/sim_camera.hpp"
#include "orb_pattern_learner.hpp"

namespace {

void usage() {
  std::fprintf(
      stderr,
      "usage: lcv_learn_orb_pattern [--output FILE] [--patches N] [--candidates M]\n"
      "                             [--campus-frames F] [--campus-seed S] [--max-bias B]\n");
}

std::vector<cv::Mat> load_euroc() {
  std::vector<cv::Mat> images;
  const std::string root = std::string(LCV_DATA_DIR) + "/images/euroc_micro/";
  for (const char* camera : {"cam0", "cam1"}) {
    std::ifstream csv(root + camera + "/data.csv");
    std::string line;
    while (std::getline(csv, line)) {
      if (line.empty() || line[0] == '#') {
        continue;
      }
      std::string name = line.substr(line.find(',') + 1);
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) {
        name.pop_back();
      }
      const std::size_t dot = name.rfind('.');
      if (dot != std::string::npos) {
        name = name.substr(0, dot) + ".pgm";  // the excerpt holds PGM conversions of the PNGs
      }
      cv::Mat image;
      if (lcv::read_pgm((root + camera + "/data/" + name).c_str(), &image).ok()) {
        images.push_back(image);
      }
    }
  }
  return images;
}

bool render_campus(std::uint32_t frames, std::uint64_t seed, std::vector<cv::Mat>* images) {
  lcv::port::SimOptions options;
  options.seed = seed;
  options.route.frames = 10U * frames;
  lcv::port::SimCamera camera(options);
  lcv::port::CameraOptions camera_options;
  camera_options.width = 640;
  camera_options.height = 480;
  camera_options.buffer_count = 4;
  if (!camera.open(camera_options).ok()) {
    return false;
  }
  lcv::StereoDecoder decoder;
  if (!decoder.init(lcv::StereoDecoderOptions{}).ok()) {
    return false;
  }
  for (std::uint32_t i = 0; i < frames; ++i) {
    camera.seek(std::uint64_t{10U} * i);
    lcv::port::CameraFrame frame;
    cv::Mat left;
    cv::Mat right;
    if (!decoder.allocate_output(&left).ok() || !decoder.allocate_output(&right).ok() ||
        !camera.acquire(&frame, 0).ok() || !decoder.decode(frame.raw, left, right).ok() ||
        !camera.release(frame).ok()) {
      return false;
    }
    images->push_back(left);
    images->push_back(right);
  }
  return true;
}

bool add_patches(const std::vector<cv::Mat>& images, std::uint32_t wanted,
                 lcv::FastOrbExtractor* extractor, lcv::FeatureSet* features,
                 lcv::OrbPatchSet* patches) {
  const auto count = static_cast<std::uint32_t>(images.size());
  const std::uint32_t per_image = (wanted + count - 1U) / count;
  for (const cv::Mat& image : images) {
    const lcv::Status status = extractor->extract(image, features);
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s\n", status.message());
      return false;
    }
    const std::uint32_t found = features->count();
    const std::uint32_t take = std::min(per_image, found);
    for (std::uint32_t k = 0; k < take; ++k) {
      (void)patches->add_feature(*extractor,
                                 static_cast<std::uint32_t>(std::uint64_t{k} * found / take));
    }
  }
  return true;
}

// Mean |correlation| over all pairs of tests and mean |mean - 1/2| of `pairs` on the patches.
void statistics(const lcv::OrbPatchSet& patches, const lcv::OrbPatternPair* pairs,
                double* mean_correlation, double* max_correlation, double* mean_bias) {
  const std::uint32_t n = patches.patch_count();
  const std::uint32_t tests = lcv::FastOrbExtractor::kDescriptorPairs;
  std::vector<std::vector<std::uint8_t>> bits(tests, std::vector<std::uint8_t>(n));
  std::vector<double> mean(tests);
  for (std::uint32_t t = 0; t < tests; ++t) {
    double ones = 0.0;
    for (std::uint32_t k = 0; k < n; ++k) {
      bits[t][k] = patches.bit(pairs[t], k) ? 1U : 0U;
      ones += bits[t][k];
    }
    mean[t] = ones / n;
  }
  double sum = 0.0;
  double worst = 0.0;
  double bias = 0.0;
  for (std::uint32_t i = 0; i < tests; ++i) {
    bias += std::abs(mean[i] - 0.5);
    for (std::uint32_t j = 0; j < i; ++j) {
      double both = 0.0;
      for (std::uint32_t k = 0; k < n; ++k) {
        both += bits[i][k] & bits[j][k];
      }
      const double covariance = both / n - mean[i] * mean[j];
      const double deviation = std::sqrt(mean[i] * (1.0 - mean[i]) * mean[j] * (1.0 - mean[j]));
      const double correlation = deviation > 0.0 ? std::abs(covariance) / deviation : 1.0;
      sum += correlation;
      worst = std::max(worst, correlation);
    }
  }
  *mean_correlation = sum / (tests * (tests - 1.0) / 2.0);
  *max_correlation = worst;
  *mean_bias = bias / tests;
}

std::uint32_t fnv1a(const std::vector<lcv::OrbPatternPair>& pairs) {
  std::uint32_t hash = 2166136261U;
  for (const lcv::OrbPatternPair& pair : pairs) {
    for (const std::int8_t v : {pair.px, pair.py, pair.qx, pair.qy}) {
      hash = (hash ^ static_cast<std::uint8_t>(v)) * 16777619U;
    }
  }
  return hash;
}

bool write_table(const std::string& path, const std::string& arguments,
                 const lcv::OrbPatternLearned& learned, std::uint32_t euroc_images,
                 std::uint32_t campus_images, std::uint64_t campus_seed) {
  std::string text;
  char line[512];
  text +=
      "// The binary-test pattern of lcv's own ORB (FastOrbExtractor, fast_orb.hpp): 256 point "
      "pairs\n"
      "// learned by lcv's own tool, not copied from another library.\n"
      "//\n"
      "// GENERATED by lcv_learn_orb_pattern (tests/features/learn_orb_pattern.cpp and\n"
      "// orb_pattern_learner.hpp: greedy rBRIEF selection, Rublee et al. ICCV 2011 section 4.3) "
      "- do\n"
      "// not edit by hand. Regenerate (a few minutes on one core) with:\n"
      "//   cmake --build build/host --target lcv_learn_orb_pattern\n"
      "//   build/host/bin/lcv_learn_orb_pattern --output lib/features/src/orb_pattern_table.cpp" +
      arguments +
      "\n"
      "// (the vocabulary and the golden feature digests depend on this table: docs/vision.md).\n"
      "//\n";
  std::snprintf(line, sizeof(line),
                "// Training: %u oriented patches of the extractor's own features on %u EuRoC "
                "images\n// (euroc_micro) and %u rendered campus images (world seed %llu); %u "
                "candidate tests\n// (point pairs of the radius-15 disc, Chebyshev distance >= "
                "5); %u greedy passes,\n",
                learned.patches, euroc_images, campus_images,
                static_cast<unsigned long long>(campus_seed), learned.candidates, learned.passes);
  text += line;
  std::snprintf(line, sizeof(line),
                "// final threshold |correlation| < %u.%03u. FNV-1a digest of the table: "
                "0x%08x.\n",
                learned.threshold_permille / 1000U, learned.threshold_permille % 1000U,
                fnv1a(learned.pairs));
  text += line;
  text +=
      "#include \"lcv/features/fast_orb.hpp\"\n"
      "\n"
      "namespace lcv {\n"
      "\n"
      "namespace {\n"
      "\n"
      "// {px, py, qx, qy}: bit i = smoothed(p) < smoothed(q), in the order the learner chose "
      "them.\n"
      "// clang-format off\n"
      "constexpr OrbPatternPair kLearnedPattern[FastOrbExtractor::kDescriptorPairs] = {\n";
  for (std::size_t i = 0; i < learned.pairs.size(); ++i) {
    const lcv::OrbPatternPair& pair = learned.pairs[i];
    std::snprintf(line, sizeof(line), "%s{%d, %d, %d, %d},", i % 4U == 0 ? "    " : " ", pair.px,
                  pair.py, pair.qx, pair.qy);
    text += line;
    if (i % 4U == 3U) {
      text += "\n";
    }
  }
  text +=
      "};\n"
      "// clang-format on\n"
      "\n"
      "}  // namespace\n"
      "\n"
      "const OrbPatternPair* learned_orb_pattern() noexcept {\n"
      "  return kLearnedPattern;\n"
      "}\n"
      "\n"
      "}  // namespace lcv\n";
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    std::fprintf(stderr, "error: %s: cannot open for writing: %s\n", path.c_str(),
                 std::strerror(errno));
    return false;
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  if (std::fclose(file) != 0 || !written) {
    std::fprintf(stderr, "error: %s: write failed: %s\n", path.c_str(), std::strerror(errno));
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string output;
  std::uint32_t patch_target = 16384;
  std::uint32_t candidates = 0;
  std::uint32_t campus_frames = 60;
  std::uint64_t campus_seed = 2;
  std::uint32_t max_bias = 0;
  std::string arguments;  // the options given (but --output), for the table's header
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      usage();
      return 2;
    }
    const char* value = argv[++i];
    char* end = nullptr;
    const unsigned long long number = std::strtoull(value, &end, 10);
    const bool numeric = end != value && *end == '\0' && value[0] != '-' && number <= 1000000000;
    if (flag == "--output") {
      output = value;
      continue;
    }
    if (!numeric) {
      usage();
      return 2;
    }
    if (flag == "--patches" && number > 0) {
      patch_target = static_cast<std::uint32_t>(number);
    } else if (flag == "--candidates") {
      candidates = static_cast<std::uint32_t>(number);
    } else if (flag == "--campus-frames" && number > 0) {
      campus_frames = static_cast<std::uint32_t>(number);
    } else if (flag == "--max-bias") {
      max_bias = static_cast<std::uint32_t>(number);
    } else if (flag == "--campus-seed") {
      campus_seed = number;
    } else {
      usage();
      return 2;
    }
    arguments += " " + flag + " " + value;
  }
  const auto start = std::chrono::steady_clock::now();
  const std::vector<cv::Mat> euroc = load_euroc();
  std::vector<cv::Mat> campus;
  if (euroc.empty()) {
    std::fprintf(stderr, "error: no EuRoC images under %s/images/euroc_micro\n", LCV_DATA_DIR);
    return 1;
  }
  if (!render_campus(campus_frames, campus_seed, &campus)) {
    std::fprintf(stderr, "error: the simulator did not render %u campus frames\n", campus_frames);
    return 1;
  }
  lcv::OrbOptions options;
  options.implementation = lcv::OrbImplementation::kOwn;
  options.max_image_width = 752;
  options.max_image_height = 480;
  lcv::FastOrbExtractor extractor;
  lcv::FeatureSet features;
  if (!extractor.init(options).ok() || !features.init(options.max_features).ok()) {
    std::fprintf(stderr, "error: cannot initialise the extractor\n");
    return 1;
  }
  lcv::OrbPatchSet patches;
  if (!add_patches(euroc, patch_target / 2U, &extractor, &features, &patches) ||
      !add_patches(campus, patch_target - patch_target / 2U, &extractor, &features, &patches)) {
    return 1;
  }
  const double seconds_patches =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%u patches from %zu EuRoC and %zu campus images (%.1f s)\n", patches.patch_count(),
              euroc.size(), campus.size(), seconds_patches);
  lcv::OrbPatternLearnerOptions learner;
  learner.candidate_tests = candidates;
  learner.max_bias_permille = max_bias;
  lcv::OrbPatternLearned learned;
  const lcv::Status status = lcv::learn_orb_pattern(patches, learner, &learned);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!status.ok()) {
    std::fprintf(stderr, "error: %s\n", status.message());
    return 1;
  }
  std::printf("%u candidate tests, %u passes, threshold %u per mille, digest 0x%08x (%.1f s)\n",
              learned.candidates, learned.passes, learned.threshold_permille, fnv1a(learned.pairs),
              seconds);
  std::vector<lcv::OrbPatternPair> random(lcv::FastOrbExtractor::kDescriptorPairs);
  lcv::random_orb_pattern(31, random.data());
  double mean_corr = 0.0;
  double max_corr = 0.0;
  double bias = 0.0;
  statistics(patches, random.data(), &mean_corr, &max_corr, &bias);
  std::printf("random G II pattern: mean |corr| %.4f, max %.4f, mean |mean - 1/2| %.4f\n",
              mean_corr, max_corr, bias);
  statistics(patches, learned.pairs.data(), &mean_corr, &max_corr, &bias);
  std::printf("learned pattern:     mean |corr| %.4f, max %.4f, mean |mean - 1/2| %.4f\n",
              mean_corr, max_corr, bias);
  if (!output.empty()) {
    if (!write_table(output, arguments, learned, static_cast<std::uint32_t>(euroc.size()),
                     static_cast<std::uint32_t>(campus.size()), campus_seed)) {
      return 1;
    }
    std::printf("wrote %s\n", output.c_str());
  }
  return 0;
}

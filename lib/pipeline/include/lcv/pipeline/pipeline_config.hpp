// PipelineConfig: the one YAML configuration of the onboard pipeline — every parameter of every
// stage, with the paper's values (MISSION.md) as defaults. Keys, grouped by stage:
//
//   camera.*            the rectified stereo model (width, height, focal, center_x, center_y,
//                       baseline) used when no calibration file is given; calibration.* files
//                       (EuRoC sensor.yaml pair, or lcv's stereo layout) switch rectification on
//                       and replace it.
//   decoder.*           order (left_first | right_first), bayer (none | rggb | grbg | gbrg | bggr)
//   features.*          ORB: max_features, candidate_features, grid, pyramid, fast_threshold
//   odometry.*          stereo VO bounds and RANSAC
//   place_recognition.* vocabulary file, database capacity, stop words
//   verification.*      preset (recall | precision), features, RANSAC iterations, Sampson px
//   frame_store.*       capacity (frames whose features are kept for verification)
//   guided_sampling.*   the sampler (sampler_config.hpp): setting, K, N_t, W, TH, T_p, ...
//   map.*               main map: loop sigma, robust kernel width, iterations; the online map
//                       (iterations_per_solve, adopt_lag_frames, queue_capacity, the correction's
//                       step limit) and the fallback edges' sigma scale
//   degrade.*           the overload ladder of live mode (degrade_ladder.hpp)
//   budget.*            per-stage budgets in milliseconds (overruns are counted)
//
//   ConfigSchema schema;
//   PipelineConfig config;
//   declare_pipeline_config(&schema, &config);
//   LCV_RETURN_IF_ERROR(load_config_file(path, schema));   // unknown keys are errors
//   LCV_RETURN_IF_ERROR(config.finalise());                 // parses enums, checks consistency
//
// Allocation: strings and the schema allocate; this is init-time only.
#pragma once

#include <array>
#include <string>

#include "lcv/capture/stereo_decoder.hpp"
#include "lcv/core/config.hpp"
#include "lcv/guided_sampling/sampler_config.hpp"
#include "lcv/map/online_map.hpp"
#include "lcv/odometry/stereo_odometry.hpp"
#include "lcv/pipeline/degrade_ladder.hpp"
#include "lcv/place_recognition/database.hpp"
#include "lcv/verification/loop_pose.hpp"
#include "lcv/verification/pair_verifier.hpp"

namespace lcv {

struct PipelineConfig {
  // Camera (rectified model) and calibration files.
  // Defaults: a Bumblebee2 BB2-03S2 (640x480, 3.8 mm lens: about 500 px, 12 cm baseline).
  StereoCameraModel camera{640, 480, 500.0, 319.5, 239.5, 0.12};
  std::string calibration_euroc_left;   ///< cam0 sensor.yaml (with calibration_euroc_right)
  std::string calibration_euroc_right;  ///< cam1 sensor.yaml
  std::string calibration_stereo;       ///< lcv stereo layout (lcv/capture/calibration.hpp)
  // Decoder.
  std::string decoder_order = "left_first";
  std::string decoder_bayer = "none";
  StereoDecoderOptions decoder;  ///< filled by finalise()
  // Features: "own" (FastOrbExtractor: allocation-free, bounded, the same on every target; the
  // default since 2026-12-18, docs/vision.md) or "opencv" (cv::ORB, the reference; use it with the
  // vocabulary of its descriptors); finalise() sets odometry.features.implementation from it.
  std::string features_extractor = "own";
  // Features and odometry: a vehicle at 10 Hz moves up to 1 m per frame (36 km/h).
  StereoOdometryOptions odometry = [] {
    StereoOdometryOptions options;
    options.max_translation = 1.0;
    return options;
  }();
  /// "parabola" or "equiangular"; finalise() sets odometry.subpixel_fit from it.
  std::string odometry_subpixel_fit = "parabola";
  // Place recognition.
  std::string vocabulary;  ///< path of a .lcvvoc file
  DatabaseOptions database;
  double stop_word_fraction = 0.1;
  std::uint32_t stop_word_min_frames = 100;
  // Verification.
  std::string verification_preset = "precision";
  PairVerifierOptions verifier;  ///< filled by finalise() from the preset and the keys
  std::uint32_t verification_ransac_iterations = 256;
  double verification_sampson_px = 0.0;  ///< 0: the preset's
  std::size_t frame_store_capacity = 4000;
  // Sampler and map.
  GuidedSamplerConfig sampler;
  GuidedSamplerOptions sampler_options;  ///< filled by finalise()
  /// Verified-matched loops (inliers >= TH) enter the main map only with at least this many
  /// inliers: TH = 8 is the sampler's decision (the paper's), the map wants stronger evidence.
  std::uint32_t map_min_inliers = 30;
  /// Metric loops: the relative pose of a loop from both frames' stereo points
  /// (lcv/verification/loop_pose.hpp) becomes a full relative-pose edge; loops whose pose cannot
  /// be estimated stay out of the map. Off: position-only "same place" edges (MainMap::add_loop).
  bool metric_loops = true;
  /// Loop poses estimated per frame at most (the strongest loops first): a fixed budget.
  std::uint32_t loop_poses_per_frame = 2;
  /// Loops the map takes per window of W frames of the query frame at most (the first that
  /// arrive; 0: no limit). With at most map.max_loops / map.max_windows a window, the loop
  /// capacity lasts as long as the frame capacity.
  std::uint32_t max_loops_per_window = 0;
  /// The loop budget's bucket (lcv/map/loop_budget.hpp): map.max_loops spread over the map's
  /// frames, at most this many banked; 0: no budget (loops enter until map.max_loops).
  std::size_t map_loop_burst = 4000;
  /// Translation sigma of a metric loop edge: metric_loop_sigma_m + metric_loop_sigma_m_per_m x
  /// the length of its estimated translation (metric_loop_sigma_m()). The loop poses' error grows
  /// with the distance between the two frames (docs/demo_comparison.md, "Loop-pose noise"): far
  /// points' depth errors move the reprojections of frame j in image i the more, the farther
  /// apart the cameras are. Until 2026-12-18 a fixed 0.3 m.
  double metric_loop_sigma_m = 0.1;
  double metric_loop_sigma_m_per_m = 2.0;
  double metric_loop_sigma_rad = 0.03;
  LoopPoseOptions loop_pose;
  MainMapOptions map = [] {
    MainMapOptions options;
    options.solve_stages = 10;  // an offline solve() replays the loops' arrival (main_map.hpp)
    return options;
  }();
  /// The online map (lcv/map/online_map.hpp); its `map` and `mode` are filled by the pipeline.
  OnlineMapOptions online_map;
  /// The overload ladder (live mode only; degrade_ladder.hpp).
  DegradeLadderOptions degrade;
  // Budgets per stage, milliseconds (0 = none), in PipelineStage order; the last is the frame.
  std::array<double, 9> budget_ms = {2.0, 2.0, 12.0, 3.0, 1.0, 5.0, 2.0, 2.0, 25.0};
  /// memory.limit_mb: the configured capacities must fit in this (MB); sized for a 2 GB board,
  /// leaving 512 MB to the kernel, OpenCV's and CHOLMOD's work space and the other processes.
  std::size_t memory_limit_mb = 1536;

  /// Parses the enumerations and derives the stage options; an error names the key.
  [[nodiscard]] Status finalise();
};

/// The translation sigma (m) of a metric loop whose pose puts the match frame at `match_in_query`
/// (the planar pose of the match in the query frame): the same for a live loop and for one
/// restored from a checkpoint, which stores the pose.
[[nodiscard]] double metric_loop_sigma_m(const PipelineConfig& config,
                                         const SE2& match_in_query) noexcept;

/// Declares every key of the configuration on `schema`, targeting `config`.
void declare_pipeline_config(ConfigSchema* schema, PipelineConfig* config);

/// Defaults, then `path` (empty: defaults only), then finalise(). Errors name the file and key.
[[nodiscard]] Status load_pipeline_config(const std::string& path, PipelineConfig* config);

}  // namespace lcv

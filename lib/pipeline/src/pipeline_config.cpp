#include "lcv/pipeline/pipeline_config.hpp"

#include "lcv/features/fast_orb.hpp"

namespace lcv {

namespace {

// Focal length per image width: a horizontal field of view of 157 down to 5.7 degrees.
constexpr double kMinFocalPerWidth = 0.1;
constexpr double kMaxFocalPerWidth = 10.0;
// A stereo baseline from 1 cm (depth is noise below) to 2 m (no robot rig is wider).
constexpr double kMinBaselineM = 0.01;
constexpr double kMaxBaselineM = 2.0;

constexpr const char* kStageKeys[9] = {"budget.decode_ms",     "budget.rectify_ms",
                                       "budget.odometry_ms",   "budget.place_recognition_ms",
                                       "budget.sampling_ms",   "budget.verification_ms",
                                       "budget.hypotheses_ms", "budget.map_ms",
                                       "budget.frame_ms"};

}  // namespace

double metric_loop_sigma_m(const PipelineConfig& config, const SE2& match_in_query) noexcept {
  return config.metric_loop_sigma_m +
         config.metric_loop_sigma_m_per_m * match_in_query.translation().norm();
}

void declare_pipeline_config(ConfigSchema* schema, PipelineConfig* config) {
  const PipelineConfig d;
  PipelineConfig& c = *config;
  // Camera.
  schema->add_integer<std::uint32_t>("camera.width", &c.camera.width, d.camera.width, 64, 8192,
                                     "image width (pixels) of each camera");
  schema->add_integer<std::uint32_t>("camera.height", &c.camera.height, d.camera.height, 64, 8192,
                                     "image height (pixels)");
  schema->add_real("camera.focal", &c.camera.focal, d.camera.focal, 1.0, 1e5,
                   "rectified focal length (pixels), without calibration files");
  schema->add_real("camera.center_x", &c.camera.center_x, d.camera.center_x, 0.0, 1e5,
                   "rectified principal point x (pixels)");
  schema->add_real("camera.center_y", &c.camera.center_y, d.camera.center_y, 0.0, 1e5,
                   "rectified principal point y (pixels)");
  schema->add_real("camera.baseline", &c.camera.baseline, d.camera.baseline, 1e-4, 100.0,
                   "stereo baseline (m)");
  schema->add_string("calibration.euroc_left", &c.calibration_euroc_left, "",
                     "EuRoC sensor.yaml of the left camera (with euroc_right): rectify");
  schema->add_string("calibration.euroc_right", &c.calibration_euroc_right, "",
                     "EuRoC sensor.yaml of the right camera");
  schema->add_string("calibration.stereo", &c.calibration_stereo, "",
                     "lcv stereo calibration file (left, right, extrinsics): rectify");
  // Decoder.
  schema->add_string("decoder.order", &c.decoder_order, d.decoder_order,
                     "which byte of a 16-bit Bumblebee pixel is the left image",
                     {"left_first", "right_first"});
  schema->add_string("decoder.bayer", &c.decoder_bayer, d.decoder_bayer,
                     "Bayer pattern of the raw images (none: grey)",
                     {"none", "rggb", "grbg", "gbrg", "bggr"});
  // Features.
  OrbOptions& orb = c.odometry.features;
  const OrbOptions& od = d.odometry.features;
  schema->add_string("features.extractor", &c.features_extractor, d.features_extractor,
                     "ORB implementation: own (allocation-free, bounded work, bit-identical on "
                     "every target) or opencv (cv::ORB, the reference)",
                     {"own", "opencv"});
  schema->add_integer<std::uint32_t>("features.max_features", &orb.max_features, od.max_features,
                                     16, 10000, "ORB features kept per image");
  schema->add_integer<std::uint32_t>("features.candidate_features", &orb.candidate_features,
                                     od.candidate_features, 16, 100000,
                                     "ORB candidates before grid bucketing");
  schema->add_integer<std::uint32_t>("features.grid_columns", &orb.grid_columns, od.grid_columns, 1,
                                     64, "bucketing grid columns");
  schema->add_integer<std::uint32_t>("features.grid_rows", &orb.grid_rows, od.grid_rows, 1, 64,
                                     "bucketing grid rows");
  schema->add_integer<std::uint32_t>("features.pyramid_levels", &orb.pyramid_levels,
                                     od.pyramid_levels, 1, 16, "ORB pyramid levels");
  schema->add_real("features.scale_factor", &orb.scale_factor, od.scale_factor, 1.01F, 2.0F,
                   "ORB pyramid scale ratio");
  schema->add_integer<std::uint32_t>("features.fast_threshold", &orb.fast_threshold,
                                     od.fast_threshold, 1, 255, "FAST threshold (grey levels)");
  schema->add_integer<std::uint32_t>("features.angle_bins", &orb.angle_bins, od.angle_bins, 1, 360,
                                     "own ORB: pattern rotations (a divisor of 360)");
  // Odometry.
  StereoOdometryOptions& vo = c.odometry;
  schema->add_real("odometry.max_disparity", &vo.max_disparity, d.odometry.max_disparity, 1.0F,
                   1000.0F, "largest stereo disparity (pixels)");
  schema->add_integer<std::uint32_t>("odometry.ransac_iterations", &vo.ransac_iterations,
                                     d.odometry.ransac_iterations, 1, 100000,
                                     "motion RANSAC samples per frame");
  schema->add_real("odometry.inlier_threshold_px", &vo.inlier_threshold,
                   d.odometry.inlier_threshold, 0.1, 100.0, "reprojection inlier threshold");
  schema->add_integer<std::uint32_t>("odometry.min_inliers", &vo.min_inliers,
                                     d.odometry.min_inliers, 3, 100000,
                                     "fewest inliers of a valid motion");
  schema->add_real("odometry.max_translation_m", &vo.max_translation, d.odometry.max_translation,
                   1e-3, 100.0, "largest plausible translation per frame (m)");
  schema->add_real("odometry.max_rotation_rad", &vo.max_rotation, d.odometry.max_rotation, 1e-3,
                   3.2, "largest plausible rotation per frame (rad)");
  schema->add_real("odometry.max_displacement_px", &vo.max_displacement,
                   d.odometry.max_displacement, 1.0F, 10000.0F,
                   "largest image motion of a feature between frames");
  schema->add_integer<std::uint32_t>("odometry.subpixel_radius", &vo.subpixel_radius,
                                     d.odometry.subpixel_radius, 0, 16,
                                     "sub-pixel disparity: SAD patch radius (0 = off)");
  schema->add_integer<std::uint32_t>("odometry.subpixel_search", &vo.subpixel_search,
                                     d.odometry.subpixel_search, 1, 16,
                                     "sub-pixel disparity: search +- px around the keypoints'");
  schema->add_string("odometry.subpixel_fit", &c.odometry_subpixel_fit, d.odometry_subpixel_fit,
                     "sub-pixel disparity: parabola or equiangular (docs/vision.md)",
                     {"parabola", "equiangular"});
  schema->add_real("odometry.min_disparity_px", &vo.min_disparity, d.odometry.min_disparity, 1e-3F,
                   100.0F, "smallest stereo disparity kept (px; it bounds the depth)");
  // Place recognition.
  schema->add_string("place_recognition.vocabulary", &c.vocabulary, "",
                     "vocabulary tree file (.lcvvoc, lcv_train_vocabulary)");
  schema->add_integer<std::uint32_t>("place_recognition.max_frames", &c.database.max_frames,
                                     d.database.max_frames, 1, 100000000,
                                     "frames the database holds (the oldest leave first)");
  schema->add_real("place_recognition.stop_word_fraction", &c.stop_word_fraction,
                   d.stop_word_fraction, 0.0, 1.0,
                   "skip query words held by more than this fraction of the frames");
  schema->add_integer<std::uint32_t>("place_recognition.stop_word_min_frames",
                                     &c.stop_word_min_frames, d.stop_word_min_frames, 0, 100000000,
                                     "... but never words held by this few frames");
  // Verification.
  schema->add_string("verification.preset", &c.verification_preset, d.verification_preset,
                     "precision: ratio 0.8, 80 bits, Sampson 1.4 px; recall: mutual check only, "
                     "128 bits, Sampson 2.5 px",
                     {"precision", "recall"});
  schema->add_integer<std::uint32_t>("verification.max_features", &c.verifier.max_features,
                                     d.verifier.max_features, 8, 10000,
                                     "features per frame the verifier matches");
  schema->add_integer<std::uint32_t>(
      "verification.ransac_iterations", &c.verification_ransac_iterations,
      d.verification_ransac_iterations, 1, 100000, "fundamental-matrix RANSAC hypotheses (fixed)");
  schema->add_real("verification.sampson_px", &c.verification_sampson_px, d.verification_sampson_px,
                   0.0, 100.0, "Sampson inlier threshold (px); 0: the preset's");
  schema->add_integer<std::size_t>(
      "memory.limit_mb", &c.memory_limit_mb, d.memory_limit_mb, 16, 1048576,
      "memory the configured capacities may take (MB; checked at init)");
  schema->add_integer<std::size_t>("frame_store.capacity", &c.frame_store_capacity,
                                   d.frame_store_capacity, 2, 100000000,
                                   "frames whose features are kept for verification");
  // Sampler.
  declare_guided_sampler_config(schema, &c.sampler);
  // Map.
  schema->add_integer<std::size_t>("map.max_windows", &c.map.max_windows, d.map.max_windows, 2,
                                   100000000, "main map nodes (one per window of W frames)");
  schema->add_integer<std::size_t>("map.max_loops", &c.map.max_loops, d.map.max_loops, 1, 100000000,
                                   "main map loop edges");
  schema->add_real("map.loop_sigma_m", &c.map.loop_sigma_m, d.map.loop_sigma_m, 1e-3, 1e4,
                   "'same place' position sigma of a verified loop (m)");
  schema->add_real("map.loop_heading_sigma", &c.map.loop_heading_sigma, d.map.loop_heading_sigma,
                   0.0, 10.0, "heading uncertainty (rad) of a loop's node-to-node rotation");
  schema->add_real("map.kernel_width", &c.map.kernel_width, d.map.kernel_width, 1e-6, 1e6,
                   "DCS Phi of the loop edges");
  schema->add_integer<std::uint32_t>("map.min_inliers", &c.map_min_inliers, d.map_min_inliers, 0,
                                     100000, "inliers a verified loop needs to enter the map");
  schema->add_bool("map.metric_loops", &c.metric_loops, d.metric_loops,
                   "loops as metric relative poses from the stereo points (else position-only)");
  schema->add_integer<std::uint32_t>("map.loop_poses_per_frame", &c.loop_poses_per_frame,
                                     d.loop_poses_per_frame, 0, 1000,
                                     "loop poses estimated per frame at most");
  schema->add_integer<std::uint32_t>("map.max_loops_per_window", &c.max_loops_per_window,
                                     d.max_loops_per_window, 0, 255,
                                     "loops the map takes per query window at most (0: no limit)");
  schema->add_integer<std::size_t>(
      "map.loop_burst", &c.map_loop_burst, d.map_loop_burst, 0, 100000000,
      "loops banked by the loop budget (map.max_loops over the map's frames; 0: no budget)");
  schema->add_real("map.metric_loop_sigma_m", &c.metric_loop_sigma_m, d.metric_loop_sigma_m, 1e-3,
                   100.0, "translation sigma of a metric loop at 0 m (m)");
  schema->add_real("map.metric_loop_sigma_m_per_m", &c.metric_loop_sigma_m_per_m,
                   d.metric_loop_sigma_m_per_m, 0.0, 100.0,
                   "growth of that sigma per metre of the loop's estimated translation");
  schema->add_real("map.metric_loop_sigma_rad", &c.metric_loop_sigma_rad, d.metric_loop_sigma_rad,
                   1e-4, 3.0, "rotation sigma of a metric loop (rad)");
  schema->add_integer<std::uint32_t>("map.loop_pose_min_inliers", &c.loop_pose.min_inliers,
                                     d.loop_pose.min_inliers, 3, 10000,
                                     "3D inliers a loop pose needs");
  schema->add_integer<std::uint32_t>("map.loop_pose_iterations", &c.loop_pose.iterations,
                                     d.loop_pose.iterations, 1, 100000,
                                     "RANSAC samples of a loop pose (fixed)");
  schema->add_integer<std::size_t>("map.solve_stages", &c.map.solve_stages, d.map.solve_stages, 1,
                                   10000, "stages in which a map solve brings the loops in");
  schema->add_integer("map.max_iterations", &c.map.max_iterations, d.map.max_iterations, 1, 1000,
                      "Gauss-Newton iterations of a map solve");
  schema->add_integer<std::size_t>("map.reserve_windows", &c.map.reserve_windows,
                                   d.map.reserve_windows, 0, 1000000,
                                   "windows beyond the map in the online solver's analysis");
  schema->add_integer("map.reserve_loop_band", &c.map.reserve_loop_band, d.map.reserve_loop_band, 0,
                      pose_graph::Options::kMaxReserveLoopBand,
                      "half-width (windows) of the revisit lines in the online solver's analysis");
  schema->add_integer<std::size_t>("map.reserve_loop_length", &c.map.reserve_loop_length,
                                   d.map.reserve_loop_length, 0, 1000000,
                                   "windows each loop's revisit line is continued in the analysis");
  schema->add_real("map.fallback_sigma_scale", &c.map.fallback_sigma_scale,
                   d.map.fallback_sigma_scale, 1.0, 1e6,
                   "sigma multiplier of an odometry edge over a fallback frame or a camera gap");
  schema->add_integer("map.iterations_per_solve", &c.online_map.iterations_per_solve,
                      d.online_map.iterations_per_solve, 1, 1000,
                      "Gauss-Newton iterations of one online map slice");
  schema->add_integer("map.final_iterations", &c.online_map.final_iterations,
                      d.online_map.final_iterations, 1, 1000,
                      "Gauss-Newton iterations of the last solve at the end of a run");
  schema->add_integer<std::uint32_t>("map.adopt_lag_frames", &c.online_map.adopt_lag_frames,
                                     d.online_map.adopt_lag_frames, 0, 100000,
                                     "deterministic mode: frames from a solve request to its use");
  schema->add_integer<std::size_t>(
      "map.queue_capacity", &c.online_map.queue_capacity, d.online_map.queue_capacity, 16, 10000000,
      "map inputs (frames, loops, requests) waiting for the map thread");
  schema->add_real("map.max_correction_step_m", &c.online_map.max_correction_step_m,
                   d.online_map.max_correction_step_m, 0.0, 1e6,
                   "most the pose correction moves per frame (m); 0: it jumps when a loop lands");
  schema->add_real("map.max_correction_step_rad", &c.online_map.max_correction_step_rad,
                   d.online_map.max_correction_step_rad, 0.0, 10.0,
                   "most the correction turns per frame (rad); 0: no limit");
  declare_degrade_ladder_config(schema, &c.degrade, d.degrade);
  for (std::size_t s = 0; s < c.budget_ms.size(); ++s) {
    schema->add_real(kStageKeys[s], &c.budget_ms[s], d.budget_ms[s], 0.0, 1e6,
                     "stage budget (ms, 0 = none); overruns are counted");
  }
}

Status PipelineConfig::finalise() {
  if (!parse_interleave_order(decoder_order.c_str(), &decoder.order)) {
    return Status::error(StatusCode::kInvalidArgument, "key 'decoder.order': unknown value '%s'",
                         decoder_order.c_str());
  }
  if (!parse_bayer_pattern(decoder_bayer.c_str(), &decoder.bayer)) {
    return Status::error(StatusCode::kInvalidArgument, "key 'decoder.bayer': unknown value '%s'",
                         decoder_bayer.c_str());
  }
  decoder.width = camera.width;
  decoder.height = camera.height;
  // Plausibility (the reason in the message): the same ranges as the calibration files'
  // (lcv/capture/calibration.hpp).
  const double width = static_cast<double>(camera.width);
  if (camera.focal < kMinFocalPerWidth * width || camera.focal > kMaxFocalPerWidth * width) {
    return Status::error(StatusCode::kOutOfRange,
                         "key 'camera.focal': %g px is implausible for camera.width %u (expected "
                         "%g to %g px: a horizontal field of view between 5.7 and 157 degrees)",
                         camera.focal, camera.width, kMinFocalPerWidth * width,
                         kMaxFocalPerWidth * width);
  }
  if (camera.baseline < kMinBaselineM || camera.baseline > kMaxBaselineM) {
    return Status::error(StatusCode::kOutOfRange,
                         "key 'camera.baseline': %g m is implausible (expected %g to %g m; a "
                         "baseline in mm?)",
                         camera.baseline, kMinBaselineM, kMaxBaselineM);
  }
  if (camera.center_x > width || camera.center_y > static_cast<double>(camera.height)) {
    return Status::error(StatusCode::kOutOfRange,
                         "keys 'camera.center_x/center_y': (%g, %g) lies outside the %ux%u image",
                         camera.center_x, camera.center_y, camera.width, camera.height);
  }
  if (features_extractor != "own" && features_extractor != "opencv") {
    return Status::error(StatusCode::kInvalidArgument,
                         "key 'features.extractor': unknown value '%s' (own or opencv)",
                         features_extractor.c_str());
  }
  odometry.features.implementation =
      features_extractor == "own" ? OrbImplementation::kOwn : OrbImplementation::kOpenCv;
  if (odometry.features.angle_bins == 0 ||
      FastOrbExtractor::kMaxAngleBins % odometry.features.angle_bins != 0) {
    return Status::error(StatusCode::kOutOfRange,
                         "key 'features.angle_bins': %u does not divide 360",
                         odometry.features.angle_bins);
  }
  if (odometry_subpixel_fit != "parabola" && odometry_subpixel_fit != "equiangular") {
    return Status::error(
        StatusCode::kInvalidArgument,
        "key 'odometry.subpixel_fit': unknown value '%s' (parabola or equiangular)",
        odometry_subpixel_fit.c_str());
  }
  odometry.subpixel_fit =
      odometry_subpixel_fit == "equiangular" ? SubpixelFit::kEquiangular : SubpixelFit::kParabola;
  if (calibration_euroc_left.empty() != calibration_euroc_right.empty()) {
    return Status::error(StatusCode::kInvalidArgument,
                         "keys 'calibration.euroc_left' and 'calibration.euroc_right' go together");
  }
  if (!calibration_stereo.empty() && !calibration_euroc_left.empty()) {
    return Status::error(StatusCode::kInvalidArgument,
                         "give either 'calibration.stereo' or the 'calibration.euroc_*' pair");
  }
  if (vocabulary.empty()) {
    return Status::error(StatusCode::kInvalidArgument,
                         "key 'place_recognition.vocabulary': a vocabulary file is required");
  }
  const std::uint32_t verifier_features = verifier.max_features;
  verifier = verification_preset == "recall" ? PairVerifierOptions{}
                                             : PairVerifierOptions::precision_oriented();
  verifier.max_features = verifier_features;
  verifier.ransac.iterations = verification_ransac_iterations;
  if (verification_sampson_px > 0.0) {
    verifier.ransac.sampson_threshold = static_cast<float>(verification_sampson_px);
  }
  Result<GuidedSamplerOptions> parsed = sampler.options();
  if (!parsed.ok()) {
    return parsed.status();
  }
  sampler_options = *parsed;
  // The sampler's horizon is the frame store's: a pair with a frame the store no longer holds
  // leaves the draw pool instead of spending a verification (guided_sampler.hpp, the horizon).
  sampler_options.verifier_horizon = frame_store_capacity;
  database.max_entries_per_frame = odometry.features.max_features;
  loop_pose.max_features = odometry.features.max_features;
  map.window = sampler_options.window;
  const HypothesisOptions& noise = sampler_options.hypotheses;
  map.noise = OdometryNoise{noise.translation_sigma_per_metre, noise.rotation_sigma_per_metre,
                            noise.minimum_translation_sigma, noise.minimum_rotation_sigma};
  LCV_RETURN_IF_ERROR(degrade.check(sampler_options.pairs_per_frame));
  return Status();
}

Status load_pipeline_config(const std::string& path, PipelineConfig* config) {
  ConfigSchema schema;
  declare_pipeline_config(&schema, config);
  apply_config_defaults(schema);
  if (!path.empty()) {
    LCV_RETURN_IF_ERROR(load_config_file(path, schema));
  }
  const Status finalised = config->finalise();
  return path.empty() || finalised.ok() ? finalised : finalised.with_prefix(path.c_str());
}

}  // namespace lcv

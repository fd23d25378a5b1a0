// End to end on the simulated campus: the SimCamera (port/sim) renders a small campus with
// look-alike facades along a route that closes loops, packed as Bumblebee2 raw frames; the
// pipeline decodes, runs stereo VO, retrieval, guided sampling with K real verifications and the
// main map. Asserts what the onboard system promises: loops found and verified, the map keeps
// correct ones, the corrected trajectory is closer to the truth than the odometry, and nothing
// allocates outside OpenCV's ORB.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/evaluation/metrics.hpp"
#include "lcv/pipeline/pipeline.hpp"
#include "lcv/port/sim_camera.hpp"
#include "sim_config.hpp"

namespace lcv {
namespace {

std::uint64_t tick_clock(void* context) {
  return ++*static_cast<std::uint64_t*>(context);
}

std::uint64_t count_allocations(void* /*context*/) {
  const test::AllocationCounts counts = test::allocation_counts_now();
  return counts.allocations + counts.reallocations;
}

TEST(PipelineSim, LoopsAreFoundVerifiedAndCorrectTheTrajectory) {
  // One 60 m block driven round 1.2 times (the route cannot turn back): every frame after the first
  // lap has a true revisit; a quarter of the facades copy one of four look-alike textures.
  port::SimOptions sim;
  sim.route.blocks_x = 1;
  sim.route.blocks_y = 1;
  sim.route.block_metres = 60.0;
  sim.route.corner_radius_m = 8.0;
  sim.route.metres_per_frame = 0.4;
#if defined(LCV_SHORT_SIMULATION)
  constexpr bool kWholeDrive = false;  // sanitizer or emulated build: tests/pipeline/CMakeLists.txt
  sim.route.frames = 30;
#else
  constexpr bool kWholeDrive = true;
  sim.route.frames = 700;
#endif
  sim.bayer = BayerPattern::kNone;
  port::SimCamera camera(sim);
  port::CameraOptions camera_options;
  ASSERT_TRUE(camera.open(camera_options).ok());

  PipelineOptions options;
  PipelineConfig& config = options.config;
  test::sim_camera_config(camera, &config);
  config.vocabulary = LCV_DEFAULT_VOCABULARY;
  config.frame_store_capacity = 1000;
  config.database.max_frames = 1000;
  config.sampler.values.constraint_capacity = 30000;
  config.sampler.values.verified_history = 20000;
  config.sampler.values.frame_capacity = 1000;
  config.sampler.values.hypotheses.capacity = 100;
  config.sampler.values.matched_log_capacity = 2048;
  config.map.max_windows = 100;
  config.map.max_loops = 3000;
  // Measurement hooks (docs/vision.md, "The own ORB"): the extractor and the vocabulary can be
  // swapped without a rebuild, e.g. LCV_SIM_FEATURES_EXTRACTOR=own. Unset: the shipped defaults.
  if (const char* extractor = std::getenv("LCV_SIM_FEATURES_EXTRACTOR")) {
    config.features_extractor = extractor;
  }
  if (const char* vocabulary = std::getenv("LCV_SIM_VOCABULARY")) {
    config.vocabulary = vocabulary;
  }
  ASSERT_TRUE(config.finalise().ok());
  std::uint64_t ticks = 0;
  options.clock = ClockView{tick_clock, &ticks};
  options.allocations = AllocationCounter{count_allocations, nullptr};
  Pipeline pipeline;
  const Status initialised = pipeline.init(options);
  ASSERT_TRUE(initialised.ok()) << initialised.message();

  std::vector<Eigen::Vector2d> truth;
  std::vector<GroundTruthPose> poses;
  const std::size_t k = config.sampler_options.pairs_per_frame;
  std::size_t frames_with_k = 0;
  std::size_t frames_short_with_pool = 0;  // fewer than K while unverified pairs were left
  while (true) {
    port::CameraFrame frame;
    const Status acquired = camera.acquire(&frame, 100);
    if (acquired.code() == StatusCode::kNotFound) {
      break;
    }
    ASSERT_TRUE(acquired.ok()) << acquired.message();
    FrameResult result;
    const Status processed = pipeline.process(frame.raw, &result);
    ASSERT_TRUE(processed.ok()) << processed.message();
    ASSERT_TRUE(frame.raw.ground_truth.valid);
    poses.push_back(frame.raw.ground_truth);
    frames_with_k += result.verifications == k ? 1U : 0U;
    // Every frame: exactly K verifications (the ladder's limit when it lowers them), fewer only
    // when no unverified pair is left to draw.
    ASSERT_LE(result.verifications, pipeline.sampler().pairs_this_frame());
    if (result.verifications < pipeline.sampler().pairs_this_frame() &&
        pipeline.sampler().constraints().unverified_count() > 0) {
      ++frames_short_with_pool;
    }
    ASSERT_TRUE(camera.release(frame).ok());
  }
  ASSERT_EQ(pipeline.frame_count(), sim.route.frames);
  EXPECT_EQ(frames_short_with_pool, 0U);
  // Every verification was a real one: both frames in the frame store.
  EXPECT_EQ(pipeline.sampler().statistics().unavailable_draws, 0U);
  ASSERT_TRUE(pipeline.solve_map(nullptr).ok());

  // The odometry works on the rendered images: few fallbacks, speed within 5 %.
  EXPECT_LE(pipeline.statistics().odometry_failures, 5U);
  const double travelled = pipeline.travelled(pipeline.frame_count() - 1);
  const double true_travel = 0.4 * static_cast<double>(sim.route.frames - 1);
  EXPECT_NEAR(travelled, true_travel, 0.05 * true_travel);

  // Nothing but the odometry stage (OpenCV's ORB) allocated.
  const StageTimingTable& timing = pipeline.timing();
  for (std::size_t s = 0; s < timing.stage_count(); ++s) {
    const auto stage = static_cast<PipelineStage>(s);
    if (stage != PipelineStage::kOdometry && stage != PipelineStage::kFrame) {
      EXPECT_EQ(timing.allocations(s), 0U) << timing.name(s);
    }
  }
  if (!kWholeDrive) {
    return;  // no revisit yet in the first 30 frames
  }
  // K verifications on every frame once the first lap has given retrieval something to propose
  // (checked on every frame above; this says the drive got there).
  EXPECT_GE(frames_with_k, 100U);

  // Loops verified; the map keeps them and they are correct (true positions within 10 m).
  const auto distance = [&](std::uint32_t a, std::uint32_t b) {
    return std::hypot(poses[a].x - poses[b].x, poses[a].y - poses[b].y);
  };
  std::size_t in_map = 0, kept = 0, kept_correct = 0, verified_correct = 0;
  for (std::size_t l = 0; l < pipeline.loop_count(); ++l) {
    const LoopRecord& loop = pipeline.loop(l);
    const bool correct = distance(loop.query, loop.match) < 10.0;
    verified_correct += correct ? 1U : 0U;
    in_map += pipeline.loop_in_map(l) ? 1U : 0U;
    if (pipeline.loop_kept(l)) {
      ++kept;
      kept_correct += correct ? 1U : 0U;
    }
  }
  EXPECT_GE(verified_correct, 50U);
  EXPECT_GE(kept, 15U);
  EXPECT_GE(static_cast<double>(kept_correct), 0.95 * static_cast<double>(kept));
  std::printf("loops verified %zu (%zu correct), in the map %zu, kept %zu (%zu correct)\n",
              pipeline.loop_count(), verified_correct, in_map, kept, kept_correct);

  // The corrected trajectory is closer to the truth than the odometry (ATE after alignment).
  const SE2 origin_inverse = SE2(poses[0].x, poses[0].y, poses[0].yaw).inverse();
  std::vector<Eigen::Vector2d> odometry, corrected;
  for (std::uint32_t f = 0; f < pipeline.frame_count(); ++f) {
    truth.push_back(
        origin_inverse.compose(SE2(poses[f].x, poses[f].y, poses[f].yaw)).translation());
    odometry.push_back(pipeline.odometry_pose(f).translation());
    corrected.push_back(pipeline.corrected_pose(f).translation());
  }
  const double ate_odometry = trajectory_rms_error(truth, odometry, true);
  const double ate_corrected = trajectory_rms_error(truth, corrected, true);
  std::printf("ATE odometry %.3f m, corrected %.3f m\n", ate_odometry, ate_corrected);
  EXPECT_LT(ate_corrected, ate_odometry);
}

TEST(PipelineSim, ADriveLongerThanTheTrajectoryRingKeepsEveryFramesOdometry) {
  // The trajectory ring holds the last 40 frames; the map holds the first 1000. After the run
  // every frame's odometry pose must be its own (the map's copy once the ring has moved on), as
  // the pose output gave it at frame time: until 2026-12-18 odometry_pose() returned the newer
  // frame sharing the ring slot, and a long run's outputs and ATE mixed frames.
  port::SimOptions sim = test::small_block_drive(100);
  sim.focal = 250.0;
  port::SimCamera camera(sim);
  port::CameraOptions camera_options;
  camera_options.width = 320;
  camera_options.height = 240;
  ASSERT_TRUE(camera.open(camera_options).ok());
  PipelineOptions options;
  PipelineConfig& config = options.config;
  test::sim_camera_config(camera, &config);
  config.vocabulary = LCV_DEFAULT_VOCABULARY;
  config.odometry.features.max_features = 300;
  config.frame_store_capacity = 40;
  config.database.max_frames = 40;
  config.sampler.values.constraint_capacity = 4000;
  config.sampler.values.verified_history = 4000;
  config.sampler.values.frame_capacity = 40;
  config.sampler.values.hypotheses.capacity = 16;
  config.sampler.values.matched_log_capacity = 256;
  config.map.max_windows = 100;
  config.map.max_loops = 500;
  ASSERT_TRUE(config.finalise().ok());
  Pipeline pipeline;
  const Status initialised = pipeline.init(options);
  ASSERT_TRUE(initialised.ok()) << initialised.message();
  std::vector<SE2> at_frame_time;
  while (true) {
    port::CameraFrame frame;
    const Status acquired = camera.acquire(&frame, 100);
    if (acquired.code() == StatusCode::kNotFound) {
      break;
    }
    ASSERT_TRUE(acquired.ok()) << acquired.message();
    FrameResult result;
    ASSERT_TRUE(pipeline.process(frame.raw, &result).ok());
    at_frame_time.push_back(pipeline.pose_output().odometry);
    ASSERT_TRUE(camera.release(frame).ok());
  }
  ASSERT_EQ(at_frame_time.size(), 100U);
  EXPECT_FALSE(pipeline.holds_odometry_pose(10));  // the ring has moved on, the map not finished
  ASSERT_TRUE(pipeline.finish_map(nullptr).ok());
  for (std::uint32_t f = 0; f < 100; ++f) {
    ASSERT_TRUE(pipeline.holds_odometry_pose(f)) << f;
    const SE2 pose = pipeline.odometry_pose(f);
    ASSERT_EQ(pose.translation(), at_frame_time[f].translation()) << f;
    ASSERT_EQ(pose.angle(), at_frame_time[f].angle()) << f;
  }
  EXPECT_GT(at_frame_time[99].translation().norm(), 1.0);  // the drive moved
  EXPECT_FALSE(pipeline.holds_odometry_pose(100));
}

}  // namespace
}  // namespace lcv

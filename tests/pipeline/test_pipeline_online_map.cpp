// The pipeline with its map online: the same simulated drive processed with the map solved
// inline (no thread) and by a map thread in deterministic mode gives bit-identical decisions and
// per-frame poses (a digest of every frame's result and pose output); in flight, the pose output
// is loop-corrected before the run ends.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "lcv/pipeline/pipeline.hpp"
#include "lcv/port/sim_camera.hpp"
#include "sim_config.hpp"

namespace lcv {
namespace {

// FNV-1a over raw bytes: the digest of a run's decisions.
struct Digest {
  std::uint64_t value = 1469598103934665603ULL;
  void add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      value = (value ^ bytes[i]) * 1099511628211ULL;
    }
  }
  void add_pose(const SE2& pose) {
    const double v[3] = {pose.translation().x(), pose.translation().y(), pose.angle()};
    add(v, sizeof v);
  }
  template <typename T>
  void add_value(T v) {
    add(&v, sizeof v);
  }
};

struct DriveResult {
  std::uint64_t digest = 0;
  std::uint32_t frames = 0;
  std::uint64_t last_version = 0;
  std::size_t loops = 0;
  double online_error_last_quarter = 0.0;  // pose output vs truth (aligned at frame 0)
  double odometry_error_last_quarter = 0.0;
};

DriveResult drive(OnlineMapMode mode) {
#if defined(LCV_SHORT_SIMULATION)
  constexpr std::uint32_t kFrames =
      40;  // sanitizers and qemu: decisions and poses, before any loop
#else
  constexpr std::uint32_t kFrames = 320;
#endif
  const port::SimOptions sim = test::small_block_drive(kFrames);
  port::SimCamera camera(sim);
  port::CameraOptions camera_options;
  camera_options.width = 320;  // a quarter of the pixels: the test runs twice, also under qemu
  camera_options.height = 240;
  EXPECT_TRUE(camera.open(camera_options).ok());

  PipelineOptions options;
  PipelineConfig& config = options.config;
  test::sim_camera_config(camera, &config);
  config.odometry.features.max_features = 300;
  config.sampler.values.minimum_travel_m = 60.0;
  config.odometry.features.candidate_features = 900;
  config.vocabulary = LCV_DEFAULT_VOCABULARY;
  config.frame_store_capacity = 500;
  config.database.max_frames = 500;
  config.sampler.values.constraint_capacity = 20000;
  config.sampler.values.verified_history = 10000;
  config.sampler.values.frame_capacity = 500;
  config.sampler.values.hypotheses.capacity = 60;
  config.sampler.values.matched_log_capacity = 1024;
  config.map.max_windows = 60;
  config.map.max_loops = 2000;
  config.online_map.adopt_lag_frames = 4;
  EXPECT_TRUE(config.finalise().ok());
  options.map_mode = mode;
  Pipeline pipeline;
  const Status initialised = pipeline.init(options);
  EXPECT_TRUE(initialised.ok()) << initialised.message();

  std::atomic<bool> stop{false};
  std::thread worker;
  if (mode != OnlineMapMode::kInline) {
    pipeline.online_map().attach_worker();
    worker = std::thread([&] {
      while (!stop.load()) {
        if (!pipeline.online_map().work()) {
          std::this_thread::yield();
        }
      }
    });
  }
  DriveResult out;
  Digest digest;
  GroundTruthPose first_truth;
  std::vector<double> online_errors;
  std::vector<double> odometry_errors;
  while (true) {
    port::CameraFrame frame;
    const Status acquired = camera.acquire(&frame, 100);
    if (acquired.code() == StatusCode::kNotFound) {
      break;
    }
    EXPECT_TRUE(acquired.ok());
    FrameResult result;
    EXPECT_TRUE(pipeline.process(frame.raw, &result).ok());
    const PoseOutput& pose = pipeline.pose_output();
    digest.add_value(result.frame);
    digest.add_value(result.verifications);
    digest.add_value(result.matched);
    digest.add_value(result.candidates);
    digest.add_pose(result.motion);
    const StepReport& step = pipeline.last_step();
    for (std::size_t n = 0; n < step.verification_count; ++n) {
      digest.add_value(step.verifications[n].query);
      digest.add_value(step.verifications[n].match);
      digest.add_value(step.verifications[n].inliers);
    }
    digest.add_pose(pose.corrected);
    digest.add_value(pose.map_version);
    out.last_version = pose.map_version;
    if (result.frame == 0) {
      first_truth = frame.raw.ground_truth;
    }
    const SE2 truth = SE2(first_truth.x, first_truth.y, first_truth.yaw)
                          .inverse()
                          .compose(SE2(frame.raw.ground_truth.x, frame.raw.ground_truth.y,
                                       frame.raw.ground_truth.yaw));
    online_errors.push_back((pose.corrected.translation() - truth.translation()).norm());
    odometry_errors.push_back((pose.odometry.translation() - truth.translation()).norm());
    EXPECT_TRUE(camera.release(frame).ok());
  }
  EXPECT_TRUE(pipeline.finish_map(nullptr).ok());
  if (worker.joinable()) {
    stop.store(true);
    worker.join();
    pipeline.online_map().detach_worker();
  }
  for (std::size_t l = 0; l < pipeline.loop_count(); ++l) {
    digest.add_value(pipeline.loop(l).map_index);
    digest.add_value(pipeline.loop_kept(l));
  }
  for (std::uint32_t f = 0; f < pipeline.frame_count(); ++f) {
    digest.add_pose(pipeline.corrected_pose(f));
  }
  out.digest = digest.value;
  out.frames = pipeline.frame_count();
  out.loops = pipeline.loop_count();
  const std::size_t from = online_errors.size() * 3 / 4;
  for (std::size_t f = from; f < online_errors.size(); ++f) {
    out.online_error_last_quarter +=
        online_errors[f] / static_cast<double>(online_errors.size() - from);
    out.odometry_error_last_quarter +=
        odometry_errors[f] / static_cast<double>(online_errors.size() - from);
  }
  return out;
}

TEST(PipelineOnlineMap, DeterministicMapThreadGivesTheInlineRunsDigest) {
  const DriveResult reference = drive(OnlineMapMode::kInline);
  const DriveResult threaded = drive(OnlineMapMode::kDeterministic);
  EXPECT_EQ(reference.frames, threaded.frames);
  EXPECT_EQ(reference.loops, threaded.loops);
  EXPECT_EQ(reference.digest, threaded.digest);
  EXPECT_EQ(reference.last_version, threaded.last_version);
#if !defined(LCV_SHORT_SIMULATION)
  // In flight: loops verified during the drive corrected the poses given out.
  EXPECT_GT(reference.loops, 10U);
  EXPECT_GT(reference.last_version, 0U);
  std::printf("pose output error over the last quarter: %.2f m (odometry %.2f m)\n",
              reference.online_error_last_quarter, reference.odometry_error_last_quarter);
#endif
}

}  // namespace
}  // namespace lcv

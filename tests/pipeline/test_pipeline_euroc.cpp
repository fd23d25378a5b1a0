// The whole per-frame loop on real images: the 95 EuRoC stereo frames of
// ../shared/data/images/euroc_micro (752x480, not rectified: the pipeline rectifies them with the
// cameras' sensor.yaml).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/capture/pgm.hpp"
#include "lcv/pipeline/pipeline.hpp"
#include "test_data.hpp"

namespace lcv {
namespace {

struct EurocFrames {
  std::uint32_t width = 0, height = 0;
  std::vector<std::vector<std::uint8_t>> planar;  // left rows then right rows
};

// Reads the frames listed in cam0/data.csv (cam1 has the same names).
bool load_euroc(const std::string& root, EurocFrames* frames) {
  std::FILE* csv = std::fopen((root + "/cam0/data.csv").c_str(), "r");
  if (csv == nullptr) {
    return false;
  }
  char line[256];
  while (std::fgets(line, sizeof line, csv) != nullptr) {
    if (line[0] == '#') {
      continue;
    }
    const std::string text(line);
    const std::size_t comma = text.find(',');
    if (comma == std::string::npos) {
      continue;
    }
    std::string name = text.substr(comma + 1);
    while (!name.empty() && (name.back() == '\n' || name.back() == '\r')) {
      name.pop_back();
    }
    cv::Mat left, right;
    if (!read_pgm((root + "/cam0/data/" + name).c_str(), &left).ok() ||
        !read_pgm((root + "/cam1/data/" + name).c_str(), &right).ok()) {
      std::fclose(csv);
      return false;
    }
    frames->width = static_cast<std::uint32_t>(left.cols);
    frames->height = static_cast<std::uint32_t>(left.rows);
    std::vector<std::uint8_t> bytes(left.total() * 2);
    std::copy(left.datastart, left.dataend, bytes.begin());
    std::copy(right.datastart, right.dataend,
              bytes.begin() + static_cast<std::ptrdiff_t>(left.total()));
    frames->planar.push_back(std::move(bytes));
  }
  std::fclose(csv);
  return !frames->planar.empty();
}

RawFrame planar_frame(const EurocFrames& frames, std::size_t index) {
  RawFrame raw;
  raw.data = frames.planar[index].data();
  raw.bytes = frames.planar[index].size();
  raw.width = frames.width;
  raw.height = frames.height;
  raw.stride = frames.width;
  raw.format = PixelFormat::kStereoPlanar8;
  raw.sequence = index;
  raw.timestamp_us = index * 50000U;
  return raw;
}

std::uint64_t tick_clock(void* context) {
  return ++*static_cast<std::uint64_t*>(context);
}

std::uint64_t count_allocations(void* /*context*/) {
  const test::AllocationCounts counts = test::allocation_counts_now();
  return counts.allocations + counts.reallocations;
}

PipelineOptions euroc_options(const std::string& root, std::uint64_t* ticks,
                              double minimum_travel_m = 0.02) {
  PipelineOptions options;
  PipelineConfig& config = options.config;
  ConfigSchema schema;
  declare_pipeline_config(&schema, &config);
  apply_config_defaults(schema);
  config.camera.width = 752;
  config.camera.height = 480;
  config.calibration_euroc_left = root + "/cam0/sensor.yaml";
  config.calibration_euroc_right = root + "/cam1/sensor.yaml";
  config.vocabulary = LCV_DEFAULT_VOCABULARY;
  config.frame_store_capacity = 200;
  config.database.max_frames = 200;
  // A 5 s indoor excerpt (about 6 cm of planar travel, the camera moves mostly along its own
  // y axis): "trivial" pairs are those less than 2 cm of travel apart, so that
  // retrieval has earlier frames to propose and the sampler verifies K per frame.
  config.sampler.values.minimum_travel_m = minimum_travel_m;
  config.sampler.values.constraint_capacity = 20000;
  config.sampler.values.verified_history = 20000;
  config.sampler.values.frame_capacity = 1000;
  config.sampler.values.hypotheses.capacity = 50;
  config.sampler.values.matched_log_capacity = 1024;
  config.map.max_windows = 100;
  config.map.max_loops = 2000;
  EXPECT_TRUE(config.finalise().ok());
  options.clock = ClockView{tick_clock, ticks};
  options.allocations = AllocationCounter{count_allocations, nullptr};
  return options;
}

class PipelineEuroc : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = test::data_path("images/euroc_micro");
    LCV_SKIP_IF_NO_DATA(root_ + "/cam0/data.csv");
    ASSERT_TRUE(load_euroc(root_, &frames_));
  }
  // How much of the excerpt a test drives. Host: every frame, pairs under 2 cm of travel trivial.
  // Under the sanitizers and qemu-aarch64 (LCV_SHORT_SIMULATION, tests/pipeline/CMakeLists.txt;
  // most of a frame there is emulated verification and OpenCV's ORB): the first `short_frames`,
  // with pairs 5 mm apart already non-trivial so that these frames verify too.
  struct Drive {
    std::size_t frames = 0;
    double minimum_travel_m = 0.0;
  };
  [[nodiscard]] Drive drive(std::size_t short_frames) const {
#if defined(LCV_SHORT_SIMULATION)
    return {std::min(frames_.planar.size(), short_frames), 0.005};
#else
    static_cast<void>(short_frames);
    return {frames_.planar.size(), 0.02};
#endif
  }
  std::string root_;
  EurocFrames frames_;
};

TEST_F(PipelineEuroc, RunsEndToEndWithKVerificationsAndNoAllocationsOutsideOrb) {
  // Short: 32 frames (the whole 95 took 179 s under qemu).
  const auto [frames, minimum_travel_m] = drive(32);
  std::uint64_t ticks = 0;
  Pipeline pipeline;
  const Status initialised = pipeline.init(euroc_options(root_, &ticks, minimum_travel_m));
  ASSERT_TRUE(initialised.ok()) << initialised.message();
  const std::size_t k = pipeline.config().sampler_options.pairs_per_frame;
  std::uint64_t verifications = 0;
  std::size_t frames_with_k = 0;
  std::size_t frames_short_with_pool = 0;  // fewer than K while unverified pairs were left
  std::size_t valid_odometry = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    FrameResult result;
    const Status status = pipeline.process(planar_frame(frames_, f), &result);
    ASSERT_TRUE(status.ok()) << status.message();
    ASSERT_TRUE(result.processed);
    EXPECT_EQ(result.frame, f);
    EXPECT_LE(result.verifications, k);
    EXPECT_EQ(result.verifications, pipeline.last_step().verification_count);
    verifications += result.verifications;
    frames_with_k += result.verifications == k ? 1U : 0U;
    if (result.verifications < pipeline.sampler().pairs_this_frame() &&
        pipeline.sampler().constraints().unverified_count() > 0) {
      ++frames_short_with_pool;  // every frame: exactly K unless nothing is left to draw
    }
    valid_odometry += result.odometry == OdometryStatus::kValid ? 1U : 0U;
    EXPECT_GE(result.features, 300U) << f;
  }
  EXPECT_EQ(pipeline.frame_count(), frames);
  EXPECT_EQ(pipeline.statistics().corrupt_frames, 0U);
  EXPECT_GE(valid_odometry, frames - 5);  // the first frame has no motion
  EXPECT_EQ(verifications, pipeline.sampler().statistics().verifications);
  EXPECT_EQ(frames_short_with_pool, 0U);
  EXPECT_EQ(pipeline.sampler().statistics().unavailable_draws, 0U);
  // Once the camera has moved minimum_travel_m, every frame has unverified constraints: exactly K.
  EXPECT_GE(frames_with_k, frames / 3);
  EXPECT_EQ(pipeline.last_step().verification_count, k);
  EXPECT_GT(pipeline.travelled(pipeline.frame_count() - 1), 1.5 * minimum_travel_m);
  EXPECT_LT(pipeline.travelled(pipeline.frame_count() - 1), 10.0);

  // Every stage ran and was timed; only the odometry stage (OpenCV's ORB) allocates.
  const StageTimingTable& timing = pipeline.timing();
  for (PipelineStage stage :
       {PipelineStage::kDecode, PipelineStage::kRectify, PipelineStage::kOdometry,
        PipelineStage::kPlaceRecognition, PipelineStage::kSampling, PipelineStage::kMap,
        PipelineStage::kFrame}) {
    const auto s = static_cast<std::size_t>(stage);
    EXPECT_EQ(timing.count(s), frames) << pipeline_stage_name(stage);
    if (stage != PipelineStage::kOdometry && stage != PipelineStage::kFrame) {
      EXPECT_EQ(timing.allocations(s), 0U) << pipeline_stage_name(stage);
    }
  }
  EXPECT_EQ(timing.allocations(static_cast<std::size_t>(PipelineStage::kFrame)),
            timing.allocations(static_cast<std::size_t>(PipelineStage::kOdometry)));
  EXPECT_GT(timing.count(static_cast<std::size_t>(PipelineStage::kVerification)), 0U);

  // The map solves on demand.
  pose_graph::Summary summary;
  const Status solved = pipeline.solve_map(&summary);
  EXPECT_TRUE(solved.ok()) << solved.message();
}

TEST_F(PipelineEuroc, CorruptFrameIsCountedAndSkipped) {
  std::uint64_t ticks = 0;
  Pipeline pipeline;
  ASSERT_TRUE(pipeline.init(euroc_options(root_, &ticks)).ok());
  FrameResult result;
  ASSERT_TRUE(pipeline.process(planar_frame(frames_, 0), &result).ok());
  RawFrame truncated = planar_frame(frames_, 1);
  truncated.bytes /= 2;
  const Status status = pipeline.process(truncated, &result);
  EXPECT_FALSE(status.ok());
  EXPECT_FALSE(result.processed);
  RawFrame wrong_size = planar_frame(frames_, 1);
  wrong_size.width = 640;
  EXPECT_FALSE(pipeline.process(wrong_size, &result).ok());
  EXPECT_EQ(pipeline.statistics().corrupt_frames, 2U);
  EXPECT_EQ(pipeline.frame_count(), 1U);
  ASSERT_TRUE(pipeline.process(planar_frame(frames_, 1), &result).ok());
  EXPECT_EQ(result.frame, 1U);
  EXPECT_EQ(result.odometry, OdometryStatus::kValid);
}

TEST_F(PipelineEuroc, SameFramesSameDecisions) {
  std::vector<std::uint32_t> inliers[2];
  std::vector<double> x[2];
  // Short: 24 frames (two runs of 50 took 350 s under qemu).
  const auto [frames, minimum_travel_m] = drive(24);
  for (int run = 0; run < 2; ++run) {
    std::uint64_t ticks = 0;
    Pipeline pipeline;
    ASSERT_TRUE(pipeline.init(euroc_options(root_, &ticks, minimum_travel_m)).ok());
    for (std::size_t f = 0; f < frames; ++f) {
      FrameResult result;
      ASSERT_TRUE(pipeline.process(planar_frame(frames_, f), &result).ok());
      const StepReport& step = pipeline.last_step();
      for (std::size_t n = 0; n < step.verification_count; ++n) {
        inliers[run].push_back(step.verifications[n].query * 100000U +
                               step.verifications[n].match * 100U + step.verifications[n].inliers);
      }
      x[run].push_back(result.odometry_pose.translation().x());
    }
  }
  EXPECT_EQ(inliers[0], inliers[1]);
  EXPECT_EQ(x[0], x[1]);
  EXPECT_FALSE(inliers[0].empty());
}

TEST(Pipeline, ProcessBeforeInitFails) {
  Pipeline pipeline;
  FrameResult result;
  const Status status = pipeline.process(RawFrame{}, &result);
  EXPECT_EQ(status.code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace lcv

// Cross-target determinism of the whole pipeline (docs/determinism.md): 300 frames of the
// simulated campus (a 120 m lap, revisits from frame ~200) through decoding, rectification, ORB,
// stereo odometry, retrieval, guided verification, hypotheses and the main map; a DecisionDigest
// of every decision -- the rectified image, the features (keypoints and descriptors, extracted
// again from the pipeline's rectified left image with the pipeline's ORB settings), the odometry,
// the candidates and verifications, the hypotheses, the pose output and the map's loops -- must
// equal tests/golden/pipeline_campus300.txt on every target. The features are the own ORB's
// (integer: the same on every target); the map solve's outputs enter rounded to 1 um (BLAS, below).
// Every canonical line is also written to <build>/tests/pipeline/pipeline_campus300.lines, so that
// `diff` of the host's and the aarch64 build's files shows the first decision where they part.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "golden.hpp"
#include "lcv/core/decision_digest.hpp"
#include "lcv/core/record_file.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/pipeline/pipeline.hpp"
#include "lcv/port/sim_camera.hpp"
#include "sim_config.hpp"

namespace lcv {
namespace {

std::uint64_t hash_bytes(const void* data, std::size_t size,
                         std::uint64_t hash = kFnv1a64OffsetBasis) {
  return fnv1a_64(data, size, hash);
}

std::uint64_t hash_image(const cv::Mat& image) {
  std::uint64_t hash = kFnv1a64OffsetBasis;
  for (int row = 0; row < image.rows; ++row) {
    hash =
        hash_bytes(image.ptr(row), static_cast<std::size_t>(image.cols) * image.elemSize(), hash);
  }
  return hash;
}

TEST(GoldenPipeline, CampusDigestMatchesTheGoldenFile) {
  const port::SimOptions sim = test::small_block_drive(300);
  port::SimCamera camera(sim);
  port::CameraOptions camera_options;
  camera_options.width = 320;
  camera_options.height = 240;
  ASSERT_TRUE(camera.open(camera_options).ok());

  PipelineOptions options;
  PipelineConfig& config = options.config;
  test::sim_camera_config(camera, &config);
  // The own ORB: integer arithmetic, the same features on every target (cv::ORB is not:
  // docs/determinism.md).
  config.features_extractor = "own";
  config.odometry.features.max_features = 300;
  config.odometry.features.candidate_features = 900;
  config.sampler.values.minimum_travel_m = 60.0;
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
  ASSERT_TRUE(config.finalise().ok());
  options.map_mode = OnlineMapMode::kInline;
  Pipeline pipeline;
  const Status initialised = pipeline.init(options);
  ASSERT_TRUE(initialised.ok()) << initialised.message();

  OrbExtractor extractor;
  ASSERT_TRUE(extractor.init(config.odometry.features).ok());
  FeatureSet features;
  ASSERT_TRUE(features.init(config.odometry.features.candidate_features).ok());

  DecisionDigest digest;
  const std::string lines_path = std::string(LCV_GOLDEN_OUTPUT_DIR) + "/pipeline_campus300.lines";
  const test::DigestLineFile lines_file(&digest, lines_path);
  std::uint64_t verifications = 0;
  std::uint64_t matched = 0;
  std::uint64_t hypotheses = 0;
  while (true) {
    port::CameraFrame frame;
    const Status acquired = camera.acquire(&frame, 100);
    if (acquired.code() == StatusCode::kNotFound) {
      break;
    }
    ASSERT_TRUE(acquired.ok()) << acquired.message();
    FrameResult result;
    ASSERT_TRUE(pipeline.process(frame.raw, &result).ok());
    const std::uint32_t f = result.frame;
    // Stage by stage, so that the first differing line names the stage.
    digest.add("image %u 0x%016llx", f,
               static_cast<unsigned long long>(hash_image(pipeline.left_image())));
    ASSERT_TRUE(extractor.extract(pipeline.left_image(), &features).ok());
    const std::uint64_t keypoint_hash =
        hash_bytes(features.keypoints(), features.count() * sizeof(Keypoint));
    const std::uint64_t descriptor_hash =
        hash_bytes(features.descriptors(), features.count() * sizeof(Descriptor256));
    digest.add("features %u %u %u 0x%016llx 0x%016llx", f, result.features, features.count(),
               static_cast<unsigned long long>(keypoint_hash),
               static_cast<unsigned long long>(descriptor_hash));
    digest.add("odometry %u %d %d %u %a %a %a", f, static_cast<int>(result.odometry),
               result.odometry_fallback ? 1 : 0, result.odometry_inliers,
               result.motion.translation().x(), result.motion.translation().y(),
               result.motion.angle());
    digest.add("candidates %u %u", f, result.candidates);
    const StepReport& step = pipeline.last_step();
    for (std::size_t n = 0; n < step.verification_count; ++n) {
      const VerificationRecord& v = step.verifications[n];
      digest.add("verify %u %u %u %u %d %d %u", f, v.query, v.match, v.inliers, v.matched ? 1 : 0,
                 static_cast<int>(v.rule), v.hypothesis);
    }
    digest.add("hypothesis %u %d %u", f, result.hypothesis_built ? 1 : 0, step.hypothesis_slot);
    const PoseOutput& pose = pipeline.pose_output();
    // The pose output and the corrected poses come out of the map's solve, whose supernodal
    // factorisation calls BLAS (dsyrk, dgemm, dtrsm, dpotrf): its kernels differ by target and by
    // x86-64 CPU, and so do the last bits (measured host against aarch64: at most 6e-14 m, from
    // frame 233 on; every decision equal). These values go into the digest rounded to 1 um and
    // 1 urad (docs/determinism.md, "Open risk: BLAS"); everything else is exact (%a).
    digest.add("pose %u %llu %.6f %.6f %.6f", f, static_cast<unsigned long long>(pose.map_version),
               pose.corrected.translation().x(), pose.corrected.translation().y(),
               pose.corrected.angle());
    verifications += result.verifications;
    matched += result.matched;
    hypotheses += result.hypothesis_built ? 1U : 0U;
    ASSERT_TRUE(camera.release(frame).ok());
  }
  ASSERT_TRUE(pipeline.finish_map(nullptr).ok());
  for (std::size_t l = 0; l < pipeline.loop_count(); ++l) {
    const LoopRecord& loop = pipeline.loop(l);
    digest.add("loop %zu %u %u %u %u %u %d %u %a %a %a %d", l, loop.frame, loop.query, loop.match,
               loop.inliers, loop.map_index, loop.has_pose ? 1 : 0, loop.pose_inliers,
               loop.match_in_query.translation().x(), loop.match_in_query.translation().y(),
               loop.match_in_query.angle(), pipeline.loop_kept(l) ? 1 : 0);
  }
  for (std::uint32_t f = 0; f < pipeline.frame_count(); ++f) {
    const SE2 corrected = pipeline.corrected_pose(f);
    digest.add("corrected %u %.6f %.6f %.6f", f, corrected.translation().x(),
               corrected.translation().y(), corrected.angle());
  }
  char hex[19];
  digest.hex(hex);
  const std::vector<std::string> produced = {
      std::string("digest ") + hex,
      "lines " + std::to_string(digest.lines()),
      "frames " + std::to_string(pipeline.frame_count()),
      "verifications " + std::to_string(verifications),
      "matched " + std::to_string(matched),
      "hypotheses " + std::to_string(hypotheses),
      "loops " + std::to_string(pipeline.loop_count()),
      "kept_loops " + std::to_string(pipeline.kept_loop_count())};
  for (const std::string& line : produced) {
    std::printf("%s\n", line.c_str());
  }
  EXPECT_GT(matched, 0U);  // the drive revisits: the digest covers loop decisions
  const char* golden = "tests/golden/pipeline_campus300.txt";
  if (std::getenv("LCV_WRITE_GOLDEN") != nullptr) {  // toolchains/regenerate_golden.sh
    ASSERT_TRUE(test::write_golden(produced, golden,
                                   "# Whole-pipeline decision digest: 300 frames of the simulated "
                                   "campus (tests/pipeline/test_golden_pipeline.cpp).\n"
                                   "# Regenerate: toolchains/regenerate_golden.sh\n"));
  }
  const std::string difference = test::compare_golden(produced, golden);
  EXPECT_TRUE(difference.empty()) << difference << " (every line: " << lines_path << ")";
}

}  // namespace
}  // namespace lcv

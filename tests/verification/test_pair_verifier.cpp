// PairVerifier: the lcv::Verifier contract (availability, determinism, zero allocations per call)
// on real EuRoC features when present, on synthetic descriptors otherwise.
#include <gtest/gtest.h>

#include <string>

#include "allocation_guard.hpp"
#include "lcv/features/frame_store.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/verification/pair_verifier.hpp"
#include "real_images.hpp"

namespace lcv {
namespace {

// A store with frames 0..3 of euroc_loop_pairs (real ORB features).
bool fill_store_from_euroc(FrameStore* store) {
  const std::string folder = test::data_path("images/euroc_loop_pairs/");
  if (!test::file_exists(folder + "left_img_0.pgm")) {
    return false;
  }
  OrbExtractor extractor;
  FeatureSet features;
  EXPECT_TRUE(extractor.init(OrbOptions{}).ok());
  EXPECT_TRUE(features.init(500).ok());
  for (int frame = 0; frame < 4; ++frame) {
    const cv::Mat image = test::load_grey(folder + "left_img_" + std::to_string(frame) + ".pgm");
    EXPECT_TRUE(extractor.extract(image, &features).ok());
    EXPECT_TRUE(store->store(static_cast<FrameIndex>(frame), features.view()).ok());
  }
  return true;
}

TEST(PairVerifier, ZeroAllocationsPerVerifyAfterInit) {
  FrameStore store;
  ASSERT_TRUE(store.init(4, 500).ok());
  if (!fill_store_from_euroc(&store)) {
    GTEST_SKIP() << "euroc_loop_pairs not found under " << LCV_DATA_DIR;
  }
  PairVerifier verifier;
  ASSERT_TRUE(verifier.init(&store, PairVerifierOptions{}).ok());
  ASSERT_TRUE(test::allocation_counting_active());
  const test::AllocationGuard guard;
  std::uint32_t total_inliers = 0;
  for (FrameIndex query = 0; query < 4; ++query) {
    for (FrameIndex match = 0; match < 4; ++match) {
      total_inliers += verifier.verify(query, match).inliers;
    }
  }
  total_inliers += verifier.verify(0, 99).inliers;  // unavailable frame: no allocation either
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_GT(total_inliers, 0U);
}

TEST(PairVerifier, SameResultWheneverAPairIsVerified) {
  FrameStore store;
  ASSERT_TRUE(store.init(4, 500).ok());
  if (!fill_store_from_euroc(&store)) {
    GTEST_SKIP() << "euroc_loop_pairs not found under " << LCV_DATA_DIR;
  }
  PairVerifier verifier;
  ASSERT_TRUE(verifier.init(&store, PairVerifierOptions{}).ok());
  const VerificationResult first = verifier.verify(0, 1);
  (void)verifier.verify(2, 3);
  (void)verifier.verify(1, 3);
  const VerificationResult again = verifier.verify(0, 1);
  EXPECT_TRUE(first.available);
  EXPECT_EQ(first.inliers, again.inliers);
  EXPECT_EQ(first.matches, again.matches);
  // A second verifier with the same options agrees.
  PairVerifier other;
  ASSERT_TRUE(other.init(&store, PairVerifierOptions{}).ok());
  EXPECT_EQ(other.verify(0, 1).inliers, first.inliers);
}

TEST(PairVerifier, FramesNotHeldAreUnavailable) {
  FrameStore store;
  ASSERT_TRUE(store.init(2, 16).ok());
  FeatureSet features;
  ASSERT_TRUE(features.init(16).ok());
  features.set_count(16);
  Pcg32 generator(3, 3);
  for (std::uint32_t i = 0; i < 16; ++i) {
    features.keypoints()[i] = Keypoint{static_cast<float>((i * 37U) % 160U),
                                       static_cast<float>((i * 53U) % 120U), 1, 0, 0};
    for (auto& word : features.descriptors()[i].words) {
      word = generator.next_u64();
    }
  }
  ASSERT_TRUE(store.store(0, features.view()).ok());
  ASSERT_TRUE(store.store(1, features.view()).ok());
  ASSERT_TRUE(store.store(2, features.view()).ok());  // overwrites frame 0 (slot 0)
  PairVerifierOptions options;
  options.max_features = 16;
  PairVerifier verifier;
  ASSERT_TRUE(verifier.init(&store, options).ok());
  EXPECT_FALSE(verifier.verify(0, 1).available);
  EXPECT_FALSE(verifier.verify(1, 7).available);
  const VerificationResult held = verifier.verify(1, 2);
  EXPECT_TRUE(held.available);
  // Identical frames: every descriptor matches itself. The correspondences x -> x are degenerate
  // for a fundamental matrix (every skew-symmetric F fits them), so no model is reported.
  EXPECT_EQ(held.matches, 16U);
  EXPECT_EQ(held.inliers, 0U);
  EXPECT_EQ(verifier.last_verification().model.termination, FundamentalTermination::kAllDegenerate);
  PairVerifier uninitialised_store;
  ASSERT_TRUE(uninitialised_store.init(nullptr, options).ok());
  EXPECT_FALSE(uninitialised_store.verify(1, 2).available);
}

TEST(PairVerifier, RejectsBadOptions) {
  PairVerifier verifier;
  PairVerifierOptions options;
  options.max_features = 4;
  EXPECT_FALSE(verifier.init(nullptr, options).ok());
  options = PairVerifierOptions{};
  options.matching.ratio = 1.5F;
  EXPECT_FALSE(verifier.init(nullptr, options).ok());
  options = PairVerifierOptions{};
  options.max_ransac_points = 3;
  EXPECT_FALSE(verifier.init(nullptr, options).ok());
}

}  // namespace
}  // namespace lcv

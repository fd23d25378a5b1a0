// The pair verifier on the 84 real images of rtabmap_samples: every ground-truth loop pair and as
// many non-loop pairs (seeded draw, real_images.hpp), precision and recall over TH = 8..16.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "lcv/features/frame_store.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/verification/pair_verifier.hpp"
#include "real_images.hpp"

namespace lcv {
namespace {

constexpr int kImageCount = 84;
constexpr std::uint64_t kNonLoopSeed = 2024;

struct Curve {
  double precision[17] = {};
  double recall[17] = {};
};

class RtabmapSamples : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string folder = test::data_path("images/rtabmap_samples/");
    if (!test::file_exists(folder + "loops_groundtruth.csv")) {
      GTEST_SKIP() << "real images not found in " << folder << " (../shared/data is not present)";
    }
    loops_ = test::load_rtabmap_loops(folder + "loops_groundtruth.csv");
    ASSERT_EQ(loops_.size(), 228U);
    non_loops_ = test::draw_rtabmap_non_loops(loops_, kImageCount, kNonLoopSeed);
    ASSERT_EQ(non_loops_.size(), loops_.size());
    OrbExtractor extractor;
    ASSERT_TRUE(extractor.init(OrbOptions{}).ok());
    ASSERT_TRUE(store_.init(kImageCount + 1, 500).ok());
    FeatureSet features;
    ASSERT_TRUE(features.init(500).ok());
    for (int image = 1; image <= kImageCount; ++image) {
      const cv::Mat grey = test::load_grey(folder + std::to_string(image) + ".pgm");
      ASSERT_FALSE(grey.empty());
      ASSERT_TRUE(extractor.extract(grey, &features).ok());
      ASSERT_TRUE(store_.store(static_cast<FrameIndex>(image), features.view()).ok());
    }
  }

  Curve evaluate(const PairVerifierOptions& options, bool print) {
    PairVerifier verifier;
    EXPECT_TRUE(verifier.init(&store_, options).ok());
    std::vector<std::uint32_t> loop_inliers;
    std::vector<std::uint32_t> non_loop_inliers;
    for (const auto& [query, match] : loops_) {
      const VerificationResult r =
          verifier.verify(static_cast<FrameIndex>(query), static_cast<FrameIndex>(match));
      EXPECT_TRUE(r.available);
      loop_inliers.push_back(r.inliers);
    }
    for (const auto& [query, match] : non_loops_) {
      const VerificationResult r =
          verifier.verify(static_cast<FrameIndex>(query), static_cast<FrameIndex>(match));
      EXPECT_TRUE(r.available);
      non_loop_inliers.push_back(r.inliers);
    }
    Curve curve;
    for (std::uint32_t threshold = 8; threshold <= 16; ++threshold) {
      std::size_t true_positives = 0;
      std::size_t false_positives = 0;
      for (const std::uint32_t inliers : loop_inliers) {
        true_positives += inliers >= threshold ? 1U : 0U;
      }
      for (const std::uint32_t inliers : non_loop_inliers) {
        false_positives += inliers >= threshold ? 1U : 0U;
      }
      const std::size_t accepted = true_positives + false_positives;
      curve.precision[threshold] =
          accepted == 0 ? 1.0 : static_cast<double>(true_positives) / static_cast<double>(accepted);
      curve.recall[threshold] =
          static_cast<double>(true_positives) / static_cast<double>(loop_inliers.size());
      if (print) {
        std::printf(
            "TH %2u: precision %.3f recall %.3f (TP %zu FP %zu of %zu loops, %zu non-loops)\n",
            threshold, curve.precision[threshold], curve.recall[threshold], true_positives,
            false_positives, loop_inliers.size(), non_loop_inliers.size());
      }
    }
    return curve;
  }

  std::vector<std::pair<int, int>> loops_;
  std::vector<std::pair<int, int>> non_loops_;
  FrameStore store_;
};

// Floors measured on x86-64 with the default options (OrbOptions{}, PairVerifierOptions{}: no
// ratio test, Sampson 2.5 px, chosen so that at TH = 8 precision and recall are each at least
// OpenCV RANSAC's minus 0.02 in lcv_bench_verify, docs/vision.md): precision 0.500 (TH 8) to
// 0.542 (TH 16), recall 0.925 (TH 8) falling to 0.873 (TH 16). Like OpenCV's path (precision
// 0.50, recall 0.94 at TH 8) the defaults accept most different-place pairs; the floors guard
// the recall (and precision against falling below chance). They leave about 0.05 for ORB
// differences between OpenCV's SSE and NEON code paths (aarch64 under qemu).
constexpr double kPrecisionFloor = 0.45;
constexpr double kRecallFloor = 0.82;
constexpr double kRecallFloorAtEight = 0.87;

TEST_F(RtabmapSamples, PrecisionRecallOverThresholds) {
  const Curve curve = evaluate(PairVerifierOptions{}, true);
  for (std::uint32_t threshold = 8; threshold <= 16; ++threshold) {
    EXPECT_GE(curve.precision[threshold], kPrecisionFloor) << "TH " << threshold;
    EXPECT_GE(curve.recall[threshold], kRecallFloor) << "TH " << threshold;
  }
  EXPECT_GE(curve.recall[8], kRecallFloorAtEight);
  // A higher threshold can only accept fewer pairs.
  for (std::uint32_t threshold = 9; threshold <= 16; ++threshold) {
    EXPECT_LE(curve.recall[threshold], curve.recall[threshold - 1]);
  }
}

// The precision-oriented preset (ratio 0.8, Sampson 1.4 px; the default before the sweep),
// measured on x86-64: precision 0.804 (TH 8) rising to 1.000 (TH 15, 16); recall 0.789 (TH 8)
// falling to 0.711 (TH 16). Floors with the same room for ORB differences.
constexpr double kPresetPrecisionFloor = 0.75;
constexpr double kPresetRecallFloor = 0.66;
constexpr double kPresetPrecisionFloorAtSixteen = 0.95;

TEST_F(RtabmapSamples, PrecisionOrientedPresetOverThresholds) {
  const Curve curve = evaluate(PairVerifierOptions::precision_oriented(), true);
  for (std::uint32_t threshold = 8; threshold <= 16; ++threshold) {
    EXPECT_GE(curve.precision[threshold], kPresetPrecisionFloor) << "TH " << threshold;
    EXPECT_GE(curve.recall[threshold], kPresetRecallFloor) << "TH " << threshold;
  }
  EXPECT_GE(curve.precision[16], kPresetPrecisionFloorAtSixteen);
  for (std::uint32_t threshold = 9; threshold <= 16; ++threshold) {
    EXPECT_LE(curve.recall[threshold], curve.recall[threshold - 1]);
  }
}

// A small sweep over TH = 8..16 (run with --gtest_also_run_disabled_tests); the full sweep at
// TH = 8 behind the defaults is `lcv_bench_verify --sweep`. The ratio test trades recall for
// precision; without it (ratio 1.0, the cross-check alone, as OpenCV's path) recall reaches
// 0.92-0.94 at precision 0.50-0.51.
TEST_F(RtabmapSamples, DISABLED_Sweep) {
  for (float ratio : {0.7F, 0.8F, 0.9F, 1.0F}) {
    for (float threshold : {1.4F, 2.0F}) {
      PairVerifierOptions options;
      options.matching.ratio = ratio;
      options.matching.max_distance = ratio < 1.0F ? 80U : 256U;
      options.ransac.sampson_threshold = threshold;
      const Curve c = evaluate(options, false);
      std::printf(
          "ratio %.2f Sampson %.1f px: TH8 P %.3f R %.3f | TH12 P %.3f R %.3f | TH16 P %.3f R "
          "%.3f\n",
          static_cast<double>(ratio), static_cast<double>(threshold), c.precision[8], c.recall[8],
          c.precision[12], c.recall[12], c.precision[16], c.recall[16]);
    }
  }
}

// The different-place inliers of every non-loop pair (rtabmap_non_loop_pool), with each verifier
// preset, as percentiles: the constraint simulator's different-place model draws from this table
// (SimulatorOptions::false_inliers_quantiles, docs/simulator_realism.md). Run with
// `build/host/bin/lcv_test_verification --gtest_also_run_disabled_tests
//  --gtest_filter='*DifferentPlaceInlierQuantiles'`.
TEST_F(RtabmapSamples, DISABLED_DifferentPlaceInlierQuantiles) {
  PairVerifier verifier;
  const auto report = [&](const char* name, const std::vector<std::pair<int, int>>& pairs) {
    std::vector<std::uint32_t> inliers;
    double sum = 0.0;
    for (const auto& [query, match] : pairs) {
      const VerificationResult r =
          verifier.verify(static_cast<FrameIndex>(query), static_cast<FrameIndex>(match));
      ASSERT_TRUE(r.available);
      inliers.push_back(r.inliers);
      sum += r.inliers;
    }
    std::sort(inliers.begin(), inliers.end());
    std::size_t at_least_8 = 0;
    for (const std::uint32_t n : inliers) {
      at_least_8 += n >= 8 ? 1U : 0U;
    }
    std::printf("%s: %zu pairs, mean %.2f, >= 8: %.3f; percentiles 0, 1, ..., 100:", name,
                inliers.size(), sum / static_cast<double>(inliers.size()),
                static_cast<double>(at_least_8) / static_cast<double>(inliers.size()));
    for (std::size_t q = 0; q <= 100; ++q) {
      const std::size_t index = std::min(inliers.size() - 1, (inliers.size() - 1) * q / 100);
      std::printf("%s%u", q == 0 ? " " : ", ", inliers[index]);
    }
    std::printf("\n");
  };
  for (const bool precision : {true, false}) {
    std::printf("verification.preset %s\n", precision ? "precision" : "recall");
    ASSERT_TRUE(verifier
                    .init(&store_, precision ? PairVerifierOptions::precision_oriented()
                                             : PairVerifierOptions{})
                    .ok());
    report("different places", test::rtabmap_non_loop_pool(loops_, kImageCount));
    report("loops", loops_);
  }
}

}  // namespace
}  // namespace lcv

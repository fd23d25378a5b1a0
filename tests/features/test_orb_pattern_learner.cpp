// Tests of the own ORB pattern learner (tests/features/orb_pattern_learner.hpp) and of the
// committed table it produced (lib/features/src/orb_pattern_table.cpp):
//   - the oriented patches give exactly the extractor's descriptor bits (the learner optimises
//     what the extractor computes);
//   - the learner's defining property on a small fixed patch set: every pairwise |correlation| of
//     the chosen tests (recomputed here in double) is below the final threshold, that threshold is
//     the first of the sequence that keeps them all, the tests come by increasing |mean - 1/2|,
//     and the result is deterministic;
//   - the committed table on held-out images (euroc_loop_pairs, not part of the training set):
//     less correlated and less biased tests than the random G II pattern it replaced.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "lcv/capture/pgm.hpp"
#include "lcv/core/random.hpp"
#include "lcv/features/fast_orb.hpp"
#include "orb_pattern_learner.hpp"

namespace lcv {
namespace {

// Smooth blobs and rectangles on a gradient with seeded noise (integer-only: the same everywhere).
cv::Mat scene(int width, int height, std::uint64_t seed) {
  cv::Mat image(height, width, CV_8UC1);
  Pcg32 random(seed, 3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(50 + (2 * x + y) % 80);
    }
  }
  for (int shape = 0; shape < 200; ++shape) {
    const int cx = static_cast<int>(random.uniform_below(static_cast<std::uint32_t>(width)));
    const int cy = static_cast<int>(random.uniform_below(static_cast<std::uint32_t>(height)));
    const int half = 3 + static_cast<int>(random.uniform_below(16));
    const auto value = static_cast<std::uint8_t>(random.uniform_below(256));
    const bool disc = random.uniform_below(2) == 0;
    for (int y = std::max(0, cy - half); y < std::min(height, cy + half); ++y) {
      for (int x = std::max(0, cx - half); x < std::min(width, cx + half); ++x) {
        if (!disc || (x - cx) * (x - cx) + (y - cy) * (y - cy) <= half * half) {
          image.at<std::uint8_t>(y, x) = value;
        }
      }
    }
  }
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int noisy =
          image.at<std::uint8_t>(y, x) + static_cast<int>(random.uniform_below(5)) - 2;
      image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::clamp(noisy, 0, 255));
    }
  }
  return image;
}

OrbOptions own_options() {
  OrbOptions options;
  options.implementation = OrbImplementation::kOwn;
  options.max_image_width = 752;
  options.max_image_height = 480;
  return options;
}

// Adds every feature of `image` to `patches`; returns how many.
std::uint32_t add_image(const cv::Mat& image, FastOrbExtractor* extractor, FeatureSet* features,
                        OrbPatchSet* patches) {
  EXPECT_TRUE(extractor->extract(image, features).ok());
  std::uint32_t added = 0;
  for (std::uint32_t i = 0; i < features->count(); ++i) {
    added += patches->add_feature(*extractor, i) ? 1U : 0U;
  }
  return added;
}

// Bits of `count` tests on every patch (one bit vector per test) and their pairwise statistics.
struct TestStatistics {
  double mean_abs_correlation = 0.0;
  double max_abs_correlation = 0.0;
  double mean_bias = 0.0;  // mean of |mean - 1/2|
};

TestStatistics statistics(const OrbPatchSet& patches, const OrbPatternPair* pairs,
                          std::size_t count) {
  const std::uint32_t n = patches.patch_count();
  const std::size_t words = (n + 63U) / 64U;
  std::vector<std::uint64_t> bits(count * words, 0U);
  std::vector<double> mean(count, 0.0);
  for (std::size_t t = 0; t < count; ++t) {
    std::uint32_t ones = 0;
    for (std::uint32_t k = 0; k < n; ++k) {
      if (patches.bit(pairs[t], k)) {
        bits[t * words + k / 64U] |= std::uint64_t{1} << (k % 64U);
        ++ones;
      }
    }
    mean[t] = static_cast<double>(ones) / n;
  }
  TestStatistics result;
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    result.mean_bias += std::fabs(mean[i] - 0.5) / static_cast<double>(count);
    for (std::size_t j = 0; j < i; ++j) {
      std::uint32_t both = 0;
      for (std::size_t w = 0; w < words; ++w) {
        both += static_cast<std::uint32_t>(
            __builtin_popcountll(bits[i * words + w] & bits[j * words + w]));
      }
      const double covariance = static_cast<double>(both) / n - mean[i] * mean[j];
      const double deviation = std::sqrt(mean[i] * (1.0 - mean[i]) * mean[j] * (1.0 - mean[j]));
      const double correlation = deviation > 0.0 ? std::fabs(covariance) / deviation : 1.0;
      sum += correlation;
      result.max_abs_correlation = std::max(result.max_abs_correlation, correlation);
    }
  }
  const auto tests = static_cast<double>(count);
  result.mean_abs_correlation = sum / (tests * (tests - 1.0) / 2.0);
  return result;
}

TEST(OrbPatternLearner, PatchesGiveExactlyTheExtractorsDescriptorBits) {
  FastOrbExtractor extractor;
  ASSERT_TRUE(extractor.init(own_options()).ok());
  FeatureSet features;
  ASSERT_TRUE(features.init(500).ok());
  OrbPatchSet patches;
  const std::uint32_t added = add_image(scene(640, 480, 21), &extractor, &features, &patches);
  ASSERT_EQ(added, features.count());  // the border keeps every patch inside the level
  ASSERT_GE(added, 400U);
  std::uint32_t ones = 0;
  for (std::uint32_t i = 0; i < features.count(); ++i) {
    const std::uint8_t* const bytes =
        reinterpret_cast<const std::uint8_t*>(features.descriptors()[i].words);
    for (std::uint32_t t = 0; t < FastOrbExtractor::kDescriptorPairs; ++t) {
      const bool expected = ((static_cast<std::uint32_t>(bytes[t / 8U]) >> (t % 8U)) & 1U) != 0;
      ASSERT_EQ(patches.bit(learned_orb_pattern()[t], i), expected) << i << " " << t;
      ones += expected ? 1U : 0U;
    }
  }
  EXPECT_GT(ones, 0U);  // not a degenerate image
}

TEST(OrbPatternLearner, ChosenTestsAreBelowTheFirstThresholdThatKeepsThemAll) {
  FastOrbExtractor extractor;
  ASSERT_TRUE(extractor.init(own_options()).ok());
  FeatureSet features;
  ASSERT_TRUE(features.init(500).ok());
  OrbPatchSet patches;
  add_image(scene(640, 480, 5), &extractor, &features, &patches);
  ASSERT_GE(patches.patch_count(), 400U);
  OrbPatternLearnerOptions options;
  options.candidate_tests = 3000;  // a seeded subset: small and quick
  options.tests = 96;
  options.first_threshold_permille = 50;
  options.threshold_step_permille = 25;
  OrbPatternLearned learned;
  const Status status = learn_orb_pattern(patches, options, &learned);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(learned.pairs.size(), 96U);
  ASSERT_EQ(learned.candidates, 3000U);
  EXPECT_EQ(
      learned.threshold_permille,
      options.first_threshold_permille + (learned.passes - 1U) * options.threshold_step_permille);
  std::printf("%u patches, %u passes, threshold %u per mille\n", learned.patches, learned.passes,
              learned.threshold_permille);
  const double threshold = learned.threshold_permille / 1000.0;
  const TestStatistics chosen = statistics(patches, learned.pairs.data(), learned.pairs.size());
  EXPECT_LT(chosen.max_abs_correlation, threshold + 1e-12);
  // Kept in the order of increasing |mean - 1/2| (ties in candidate order), counts as reported,
  // every pair a candidate: inside the disc, Chebyshev distance >= 5, no repeats.
  const std::uint32_t n = patches.patch_count();
  for (std::size_t t = 0; t < learned.pairs.size(); ++t) {
    const OrbPatternPair& pair = learned.pairs[t];
    std::uint32_t ones = 0;
    for (std::uint32_t k = 0; k < n; ++k) {
      ones += patches.bit(pair, k) ? 1U : 0U;
    }
    EXPECT_EQ(ones, learned.ones[t]);
    if (t > 0) {
      EXPECT_LE(std::abs(2 * static_cast<int>(learned.ones[t - 1]) - static_cast<int>(n)),
                std::abs(2 * static_cast<int>(learned.ones[t]) - static_cast<int>(n)));
    }
    EXPECT_LE(pair.px * pair.px + pair.py * pair.py, 225);
    EXPECT_LE(pair.qx * pair.qx + pair.qy * pair.qy, 225);
    EXPECT_GE(std::max(std::abs(pair.px - pair.qx), std::abs(pair.py - pair.qy)), 5);
    for (std::size_t u = 0; u < t; ++u) {
      EXPECT_NE(std::memcmp(&learned.pairs[u], &pair, sizeof(pair)), 0);
    }
  }
  // The threshold before the final one does not keep 96 tests.
  if (learned.passes > 1) {
    OrbPatternLearnerOptions lower = options;
    lower.max_threshold_permille = learned.threshold_permille - options.threshold_step_permille;
    OrbPatternLearned fewer;
    EXPECT_EQ(learn_orb_pattern(patches, lower, &fewer).code(), StatusCode::kNotFound);
  }
  // Deterministic.
  OrbPatternLearned again;
  ASSERT_TRUE(learn_orb_pattern(patches, options, &again).ok());
  ASSERT_EQ(again.pairs.size(), learned.pairs.size());
  EXPECT_EQ(std::memcmp(again.pairs.data(), learned.pairs.data(),
                        learned.pairs.size() * sizeof(OrbPatternPair)),
            0);
  // Bad options are errors, not crashes.
  OrbPatternLearnerOptions bad = options;
  bad.radius = 10;
  EXPECT_FALSE(learn_orb_pattern(patches, bad, &again).ok());
  EXPECT_FALSE(learn_orb_pattern(OrbPatchSet(), options, &again).ok());
}

TEST(OrbPatternLearner, CommittedTableIsLessCorrelatedThanTheRandomPatternOnHeldOutImages) {
  FastOrbExtractor extractor;
  ASSERT_TRUE(extractor.init(own_options()).ok());
  FeatureSet features;
  ASSERT_TRUE(features.init(500).ok());
  OrbPatchSet patches;
  for (const char* name : {"left_img_0.pgm", "left_img_2.pgm"}) {  // two different places
    const std::string path = std::string(LCV_DATA_DIR) + "/images/euroc_loop_pairs/" + name;
    cv::Mat image;
    if (!std::ifstream(path).good() || !read_pgm(path.c_str(), &image).ok()) {
      GTEST_SKIP() << "euroc_loop_pairs not found under " << LCV_DATA_DIR;
    }
    add_image(image, &extractor, &features, &patches);
  }
  ASSERT_GE(patches.patch_count(), 800U);
  std::vector<OrbPatternPair> random(FastOrbExtractor::kDescriptorPairs);
  random_orb_pattern(31, random.data());
  const TestStatistics learned =
      statistics(patches, learned_orb_pattern(), FastOrbExtractor::kDescriptorPairs);
  const TestStatistics baseline =
      statistics(patches, random.data(), FastOrbExtractor::kDescriptorPairs);
  std::printf(
      "%u held-out patches: learned mean |corr| %.4f max %.4f bias %.4f; random %.4f "
      "max %.4f bias %.4f\n",
      patches.patch_count(), learned.mean_abs_correlation, learned.max_abs_correlation,
      learned.mean_bias, baseline.mean_abs_correlation, baseline.max_abs_correlation,
      baseline.mean_bias);
  EXPECT_LT(learned.mean_abs_correlation, 0.85 * baseline.mean_abs_correlation);
  EXPECT_LT(learned.max_abs_correlation, baseline.max_abs_correlation);
  EXPECT_LT(learned.mean_bias, baseline.mean_bias);
}

}  // namespace
}  // namespace lcv

// Tests of lcv::FastOrbExtractor, the own ORB: determinism (and a golden digest shared by every
// target: the same features bit for bit on x86-64 and aarch64), the per-cell budget, no
// allocation per call, the work bound on noise against a flat image, the own atan2 and pattern,
// rotation invariance of the descriptors, and quality against cv::ORB on a real EuRoC loop pair.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "allocation_guard.hpp"
#include "lcv/capture/pgm.hpp"
#include "lcv/core/random.hpp"
#include "lcv/features/fast_orb.hpp"
#include "lcv/features/hamming_matcher.hpp"
#include "lcv/features/orb_extractor.hpp"

namespace lcv {
namespace {

std::string euroc_loop_image(const char* name) {
  return std::string(LCV_DATA_DIR) + "/images/euroc_loop_pairs/" + name;
}

bool read_image(const std::string& path, cv::Mat* image) {
  return std::ifstream(path).good() && read_pgm(path.c_str(), image).ok();
}

// A synthetic textured scene without data files: smooth blobs and rectangles of several sizes on
// a gradient, with mild seeded noise. Integer-only, so identical on every target.
cv::Mat synthetic_scene(int width, int height, std::uint64_t seed) {
  cv::Mat image(height, width, CV_8UC1);
  Pcg32 random(seed, 7);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(60 + (x + 2 * y) % 64);
    }
  }
  for (int shape = 0; shape < 260; ++shape) {
    const int cx = static_cast<int>(random.uniform_below(static_cast<std::uint32_t>(width)));
    const int cy = static_cast<int>(random.uniform_below(static_cast<std::uint32_t>(height)));
    const int half_w = 3 + static_cast<int>(random.uniform_below(18));
    const int half_h = 3 + static_cast<int>(random.uniform_below(18));
    const auto value = static_cast<std::uint8_t>(random.uniform_below(256));
    const bool disc = random.uniform_below(2) == 0;
    for (int y = std::max(0, cy - half_h); y < std::min(height, cy + half_h); ++y) {
      for (int x = std::max(0, cx - half_w); x < std::min(width, cx + half_w); ++x) {
        const int dx = x - cx;
        const int dy = y - cy;
        if (!disc || dx * dx * half_h * half_h + dy * dy * half_w * half_w <=
                         half_w * half_w * half_h * half_h) {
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

cv::Mat noise_image(int width, int height) {
  cv::Mat image(height, width, CV_8UC1);
  Pcg32 random(99, 1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(random.uniform_below(256));
    }
  }
  return image;
}

// FNV-1a over the bytes of every keypoint and descriptor.
std::uint64_t digest(const FeatureSet& features) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  auto add = [&hash](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      hash = (hash ^ p[i]) * 0x100000001b3ULL;
    }
  };
  const std::uint32_t count = features.count();
  add(&count, sizeof(count));
  add(features.keypoints(), sizeof(Keypoint) * count);
  add(features.descriptors(), sizeof(Descriptor256) * count);
  return hash;
}

bool same_features(const FeatureSet& a, const FeatureSet& b) {
  return a.count() == b.count() &&
         std::memcmp(a.keypoints(), b.keypoints(), sizeof(Keypoint) * a.count()) == 0 &&
         std::memcmp(a.descriptors(), b.descriptors(), sizeof(Descriptor256) * a.count()) == 0;
}

OrbOptions own_options(int width = 752, int height = 480) {
  OrbOptions options;
  options.implementation = OrbImplementation::kOwn;
  options.max_image_width = static_cast<std::uint32_t>(width);
  options.max_image_height = static_cast<std::uint32_t>(height);
  return options;
}

TEST(FastOrb, BinaryAngleAtan2AgreesWithTheLibraryWithinOneUnit) {
  Pcg32 random(5, 5);
  int worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::int64_t x = static_cast<std::int64_t>(random.uniform_below(2000001)) - 1000000;
    const std::int64_t y = static_cast<std::int64_t>(random.uniform_below(2000001)) - 1000000;
    double reference = std::atan2(static_cast<double>(y), static_cast<double>(x)) /
                       (2.0 * 3.14159265358979323846) * 65536.0;
    if (reference < 0.0) {
      reference += 65536.0;
    }
    const double ours = binary_angle_atan2(y, x);
    double difference = std::fabs(ours - reference);
    difference = std::min(difference, 65536.0 - difference);
    worst = std::max(worst, static_cast<int>(std::ceil(difference)));
    ASSERT_LE(difference, 1.0) << x << " " << y;
  }
  EXPECT_EQ(binary_angle_atan2(0, 0), 0U);
  EXPECT_EQ(binary_angle_atan2(0, 5), 0U);
  EXPECT_EQ(binary_angle_atan2(5, 0), 16384U);
  EXPECT_EQ(binary_angle_atan2(0, -5), 32768U);
  EXPECT_EQ(binary_angle_atan2(-5, 0), 49152U);
  EXPECT_EQ(binary_angle_atan2(7, 7), 8192U);
}

TEST(FastOrb, LearnedPatternIsInsideTheDiscWithoutRepeatsAndScalesToSmallerPatches) {
  std::vector<OrbPatternPair> a(FastOrbExtractor::kDescriptorPairs);
  orb_pattern(31, a.data());
  ASSERT_EQ(std::memcmp(a.data(), learned_orb_pattern(), a.size() * sizeof(OrbPatternPair)), 0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const OrbPatternPair& pair = a[i];
    EXPECT_LE(pair.px * pair.px + pair.py * pair.py, 225);
    EXPECT_LE(pair.qx * pair.qx + pair.qy * pair.qy, 225);
    // The learner's candidates: points at Chebyshev distance >= 5 (non-overlapping 5x5 windows).
    EXPECT_GE(std::max(std::abs(pair.px - pair.qx), std::abs(pair.py - pair.qy)), 5) << i;
    for (std::size_t j = 0; j < i; ++j) {
      const OrbPatternPair& other = a[j];
      EXPECT_FALSE(std::memcmp(&other, &pair, sizeof(pair)) == 0) << i << " " << j;
      EXPECT_FALSE(other.px == pair.qx && other.py == pair.qy && other.qx == pair.px &&
                   other.qy == pair.py)
          << i << " " << j;
    }
  }
  // Golden: the pattern is part of the descriptor format (the vocabulary depends on it). The
  // value is in the header of lib/features/src/orb_pattern_table.cpp (lcv_learn_orb_pattern).
  std::uint32_t hash = 2166136261U;
  for (const OrbPatternPair& pair : a) {
    for (const std::int8_t v : {pair.px, pair.py, pair.qx, pair.qy}) {
      hash = (hash ^ static_cast<std::uint8_t>(v)) * 16777619U;
    }
  }
  std::printf("pattern digest %08x\n", hash);
  EXPECT_EQ(hash, 0x584a1eb5U);
  // A smaller patch: every coordinate scaled by patch_size / 31, rounded half away from zero.
  std::vector<OrbPatternPair> small(FastOrbExtractor::kDescriptorPairs);
  orb_pattern(16, small.data());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto scaled = [](int v) { return v >= 0 ? (v * 16 + 15) / 31 : -((-v * 16 + 15) / 31); };
    EXPECT_EQ(small[i].px, scaled(a[i].px));
    EXPECT_EQ(small[i].py, scaled(a[i].py));
    EXPECT_EQ(small[i].qx, scaled(a[i].qx));
    EXPECT_EQ(small[i].qy, scaled(a[i].qy));
    EXPECT_LE(small[i].px * small[i].px + small[i].py * small[i].py,
              81);  // radius 15 * 16 / 31 + 1
    EXPECT_LE(small[i].qx * small[i].qx + small[i].qy * small[i].qy, 81);
  }
}

TEST(FastOrb, RotatedPointsAreTheQ14RotationRounded) {
  for (std::uint32_t bin = 0; bin < FastOrbExtractor::kMaxAngleBins; ++bin) {
    const double radians = bin * 3.14159265358979323846 / 180.0;
    for (int y = -15; y <= 15; ++y) {
      for (int x = -15; x <= 15; ++x) {
        std::int32_t rx = 0;
        std::int32_t ry = 0;
        rotate_orb_point(FastOrbExtractor::kMaxAngleBins, bin, x, y, &rx, &ry);
        if (bin % 12 == 0) {  // bin / 12 of 30 bins (the former default) is the same rotation
          std::int32_t coarse_x = 0;
          std::int32_t coarse_y = 0;
          rotate_orb_point(30, bin / 12, x, y, &coarse_x, &coarse_y);
          ASSERT_EQ(coarse_x, rx);
          ASSERT_EQ(coarse_y, ry);
        }
        if (bin == 0) {
          ASSERT_EQ(rx, x);
          ASSERT_EQ(ry, y);
        }
        // Within a rounding (+ the Q14 error, < 0.002 px) of the exact rotation.
        EXPECT_LE(std::fabs(rx - (std::cos(radians) * x - std::sin(radians) * y)), 0.502);
        EXPECT_LE(std::fabs(ry - (std::sin(radians) * x + std::cos(radians) * y)), 0.502);
      }
    }
  }
}

TEST(FastOrb, SameImageGivesIdenticalFeaturesAndTheGoldenDigest) {
  const cv::Mat image = synthetic_scene(640, 480, 3);
  FastOrbExtractor first;
  FastOrbExtractor second;
  ASSERT_TRUE(first.init(own_options()).ok());
  ASSERT_TRUE(second.init(own_options()).ok());
  FeatureSet a;
  FeatureSet b;
  FeatureSet c;
  ASSERT_TRUE(a.init(500).ok());
  ASSERT_TRUE(b.init(500).ok());
  ASSERT_TRUE(c.init(500).ok());
  ASSERT_TRUE(first.extract(image, &a).ok());
  ASSERT_TRUE(second.extract(image, &b).ok());
  ASSERT_TRUE(first.extract(image, &c).ok());
  EXPECT_EQ(a.count(), 500U);
  EXPECT_TRUE(same_features(a, b));
  EXPECT_TRUE(same_features(a, c));
  // A copy with another stride gives the same features.
  cv::Mat wide(480, 700, CV_8UC1, cv::Scalar(0));
  image.copyTo(wide(cv::Rect(0, 0, 640, 480)));
  FeatureSet d;
  ASSERT_TRUE(d.init(500).ok());
  ASSERT_TRUE(first.extract(wide.ptr<std::uint8_t>(0), 640, 480, wide.step[0], &d).ok());
  EXPECT_TRUE(same_features(a, d));
  for (std::uint32_t i = 1; i < a.count(); ++i) {
    ASSERT_GE(a.keypoints()[i - 1].response, a.keypoints()[i].response);
  }
  // One digest for every target (x86-64 Release and ASan, aarch64 under qemu): integer arithmetic
  // and exactly specified float conversions only. It changes with the pattern table
  // (lib/features/src/orb_pattern_table.cpp): after regenerating the table, run this test and
  // commit the printed digest (0xd273995cfe658370 with the former random G II pattern,
  // 0x915f5975bb996974 with the pattern learned on the per-level selection's features, before
  // 2026-12-18; 0x02c4d9a8b889c473 with 30 angle bins, before the default became 120).
  const std::uint64_t hash = digest(a);
  std::printf("features %u, digest %016llx\n", a.count(), static_cast<unsigned long long>(hash));
  EXPECT_EQ(hash, 0x8859cdaf09c122b7ULL);
}

// The column tables (resize, grid) are built for an image size and rebuilt when it changes:
// alternating sizes on one extractor gives each image what a fresh extractor gives it.
TEST(FastOrb, ChangingImageSizeGivesWhatAFreshExtractorGives) {
  const cv::Mat large = synthetic_scene(640, 480, 3);
  const cv::Mat small = noise_image(301, 227);
  FastOrbExtractor reused;
  FastOrbExtractor fresh_large;
  FastOrbExtractor fresh_small;
  for (FastOrbExtractor* extractor : {&reused, &fresh_large, &fresh_small}) {
    ASSERT_TRUE(extractor->init(own_options(640, 480)).ok());
  }
  FeatureSet expected_large;
  FeatureSet expected_small;
  FeatureSet got;
  ASSERT_TRUE(expected_large.init(500).ok());
  ASSERT_TRUE(expected_small.init(500).ok());
  ASSERT_TRUE(got.init(500).ok());
  ASSERT_TRUE(fresh_large.extract(large, &expected_large).ok());
  ASSERT_TRUE(fresh_small.extract(small, &expected_small).ok());
  ASSERT_GT(expected_small.count(), 0U);
  for (int round = 0; round < 2; ++round) {
    ASSERT_TRUE(reused.extract(large, &got).ok());
    EXPECT_TRUE(same_features(got, expected_large)) << "round " << round;
    ASSERT_TRUE(reused.extract(small, &got).ok());
    EXPECT_TRUE(same_features(got, expected_small)) << "round " << round;
  }
}

// FAST-9 by its definition, one pixel at a time (the reference of the extractor's vectorised
// detection): the SAD score over the polarity of an arc of 9 contiguous circle pixels brighter than
// c + t or darker than c - t, 0 without one; compass survivors counted as the extractor counts its
// full tests; 3x3 non-maximum suppression with the extractor's tie rule.
struct ReferenceFast {
  std::uint64_t compass = 0;
  std::uint64_t corners = 0;
};

ReferenceFast reference_fast(const cv::Mat& image, int border, int threshold) {
  static constexpr int kCircle[16][2] = {{0, 3},  {1, 3},  {2, 2},  {3, 1},   {3, 0},   {3, -1},
                                         {2, -2}, {1, -3}, {0, -3}, {-1, -3}, {-2, -2}, {-3, -1},
                                         {-3, 0}, {-3, 1}, {-2, 2}, {-1, 3}};
  ReferenceFast result;
  cv::Mat scores(image.rows, image.cols, CV_32SC1, cv::Scalar(0));
  for (int y = border; y < image.rows - border; ++y) {
    for (int x = border; x < image.cols - border; ++x) {
      const int c = image.at<std::uint8_t>(y, x);
      int v[16];
      for (int i = 0; i < 16; ++i) {
        v[i] = image.at<std::uint8_t>(y + kCircle[i][1], x + kCircle[i][0]);
      }
      const bool compass_bright = (v[0] > c + threshold || v[8] > c + threshold) &&
                                  (v[4] > c + threshold || v[12] > c + threshold);
      const bool compass_dark = (v[0] < c - threshold || v[8] < c - threshold) &&
                                (v[4] < c - threshold || v[12] < c - threshold);
      result.compass += compass_bright || compass_dark ? 1U : 0U;
      for (const int polarity : {1, -1}) {
        bool arc = false;
        for (int start = 0; start < 16 && !arc; ++start) {
          int run = 0;
          while (run < 9 && polarity * (v[(start + run) % 16] - c) > threshold) {
            ++run;
          }
          arc = run == 9;
        }
        if (arc) {
          int sum = 0;
          for (int i = 0; i < 16; ++i) {
            sum += std::max(0, polarity * (v[i] - c) - threshold);
          }
          scores.at<std::int32_t>(y, x) = sum;
          break;
        }
      }
    }
  }
  for (int y = border; y < image.rows - border; ++y) {
    for (int x = border; x < image.cols - border; ++x) {
      const int s = scores.at<std::int32_t>(y, x);
      auto at = [&scores](int row, int column) { return scores.at<std::int32_t>(row, column); };
      if (s > 0 && s > at(y, x - 1) && s >= at(y, x + 1) && s > at(y - 1, x - 1) &&
          s > at(y - 1, x) && s > at(y - 1, x + 1) && s >= at(y + 1, x - 1) && s >= at(y + 1, x) &&
          s >= at(y + 1, x + 1)) {
        ++result.corners;
      }
    }
  }
  return result;
}

TEST(FastOrb, DetectionEqualsTheScalarDefinitionOnDenseAndSparseImages) {
  // Noise puts a compass survivor in nearly every block and suppresses every row 16 columns at a
  // time; the synthetic scene has few per block and sparse rows (the scalar suppression); the row
  // tails take a 16-pixel window overlapping the pixels already tested; a detection row narrower
  // than 16 pixels (75 - 2 * 31 = 13) is tested one pixel at a time. All must give FAST-9 by its
  // definition.
  OrbOptions options = own_options(640, 480);
  options.pyramid_levels = 1;
  FastOrbExtractor extractor;
  ASSERT_TRUE(extractor.init(options).ok());
  FeatureSet features;
  ASSERT_TRUE(features.init(500).ok());
  const int border = static_cast<int>(std::max(options.edge_threshold, 21U));
  for (const cv::Mat& image :
       {noise_image(640, 480), synthetic_scene(640, 480, 3), noise_image(75, 70)}) {
    ASSERT_TRUE(extractor.extract(image, &features).ok());
    const ReferenceFast reference =
        reference_fast(image, border, static_cast<int>(options.fast_threshold));
    EXPECT_EQ(extractor.last_work().full_tests, reference.compass);
    EXPECT_EQ(extractor.last_work().corners, reference.corners);
    std::printf("compass survivors %llu, corners %llu\n",
                static_cast<unsigned long long>(reference.compass),
                static_cast<unsigned long long>(reference.corners));
  }
  // The features of noise on the full pyramid (every block dense: the vectorised full test and
  // suppression throughout). The vectorised detection gave the scalar-only code's digest
  // (0x919a6c689442c8e9, per-level selection) bit for bit; this value is the cross-level
  // selection's with 120 angle bins (2026-12-18; 0x36f859faf69d3f65 with 30), the same on every
  // target.
  FastOrbExtractor full;
  ASSERT_TRUE(full.init(own_options(640, 480)).ok());
  ASSERT_TRUE(full.extract(noise_image(640, 480), &features).ok());
  const std::uint64_t hash = digest(features);
  std::printf("noise: features %u, digest %016llx\n", features.count(),
              static_cast<unsigned long long>(hash));
  EXPECT_EQ(hash, 0xb154c5e91d3deba2ULL);
}

// The pyramid, the orientations, the smoothed patches and the descriptors by their definitions,
// one pixel at a time (the references of the vectorised resize, moments and smoothing): bilinear
// with 11-bit weights rounded once, the intensity centroid on the disc dx^2 + dy^2 <= 15^2 + 15,
// the 9x9 binomial (vertical sum >> 8, then the horizontal sum), the rotated pattern's tests.
// Sizes with and without whole vector blocks.
TEST(FastOrb, PyramidOrientationSmoothingAndDescriptorsEqualTheirDefinitions) {
  struct Case {
    cv::Mat image;
    const char* name;
  };
  const Case cases[] = {{synthetic_scene(640, 480, 5), "scene 640x480"},
                        {noise_image(753, 481), "noise 753x481"},
                        {noise_image(97, 83), "noise 97x83"}};
  for (const Case& test : cases) {
    SCOPED_TRACE(test.name);
    FastOrbExtractor extractor;
    ASSERT_TRUE(extractor.init(own_options(test.image.cols, test.image.rows)).ok());
    FeatureSet features;
    ASSERT_TRUE(features.init(500).ok());
    ASSERT_TRUE(extractor.extract(test.image, &features).ok());
    OrbPatternPair pattern[FastOrbExtractor::kDescriptorPairs];
    orb_pattern(31, pattern);
    std::uint64_t pixels = 0;
    for (std::uint32_t level = 0;; ++level) {
      std::uint32_t w = 0;
      std::uint32_t h = 0;
      std::size_t stride = 0;
      const std::uint8_t* const out = extractor.last_level(level, &w, &h, &stride);
      if (out == nullptr) {
        ASSERT_GE(level, 1U);
        break;
      }
      if (level > 0) {
        std::uint32_t sw = 0;
        std::uint32_t sh = 0;
        std::size_t source_stride = 0;
        const std::uint8_t* const source =
            extractor.last_level(level - 1U, &sw, &sh, &source_stride);
        ASSERT_NE(source, nullptr);
        for (std::uint32_t y = 0; y < h; ++y) {
          const auto fy = static_cast<std::uint32_t>(((std::int64_t{2} * y + 1) * sh - h) * 65536 /
                                                     (std::int64_t{2} * h));
          const std::uint32_t y0 = fy >> 16U;
          const std::uint32_t y1 = std::min(y0 + 1U, sh - 1U);
          const std::uint64_t wy = (fy >> 5U) & 2047U;
          for (std::uint32_t x = 0; x < w; ++x) {
            const auto fx = static_cast<std::uint32_t>(((std::int64_t{2} * x + 1) * sw - w) *
                                                       65536 / (std::int64_t{2} * w));
            const std::uint32_t x0 = fx >> 16U;
            const std::uint32_t x1 = std::min(x0 + 1U, sw - 1U);
            const std::uint64_t wx = (fx >> 5U) & 2047U;
            auto at = [&](std::uint32_t row, std::uint32_t column) -> std::uint64_t {
              return source[row * source_stride + column];
            };
            const std::uint64_t sum = at(y0, x0) * (2048 - wx) * (2048 - wy) +
                                      at(y0, x1) * wx * (2048 - wy) +
                                      at(y1, x0) * (2048 - wx) * wy + at(y1, x1) * wx * wy;
            ASSERT_EQ(out[y * stride + x], (sum + (1U << 21U)) >> 22U)
                << "level " << level << " x " << x << " y " << y;
          }
        }
      }
      pixels += std::uint64_t{w} * h;
    }
    ASSERT_GT(features.count(), 0U);
    for (std::uint32_t i = 0; i < features.count(); ++i) {
      FastOrbFeatureOrigin origin;
      ASSERT_TRUE(extractor.last_feature_origin(i, &origin));
      std::uint32_t w = 0;
      std::uint32_t h = 0;
      std::size_t stride = 0;
      const std::uint8_t* const level = extractor.last_level(origin.level, &w, &h, &stride);
      ASSERT_NE(level, nullptr);
      std::int64_t m10 = 0;
      std::int64_t m01 = 0;
      for (std::int64_t dy = -15; dy <= 15; ++dy) {
        for (std::int64_t dx = -15; dx <= 15; ++dx) {
          if (dx * dx + dy * dy <= 15 * 15 + 15) {
            const std::int64_t v = level[static_cast<std::ptrdiff_t>(origin.y + dy) *
                                             static_cast<std::ptrdiff_t>(stride) +
                                         static_cast<std::ptrdiff_t>(origin.x + dx)];
            m10 += dx * v;
            m01 += dy * v;
          }
        }
      }
      const std::uint32_t angle = binary_angle_atan2(m01, m10);
      ASSERT_EQ(features.keypoints()[i].angle, static_cast<float>(angle) * (360.0F / 65536.0F))
          << "feature " << i;
      // The smoothed patch and the descriptor: the 9x9 binomial at each point (vertical sum >> 8,
      // then horizontal), the pattern rotated to the feature's bin, bit = p < q.
      static constexpr std::int64_t kBinomial[9] = {1, 8, 28, 56, 70, 56, 28, 8, 1};
      auto smoothed_at = [&](std::int64_t px, std::int64_t py) {
        std::int64_t sum = 0;
        for (std::int64_t column = 0; column < 9; ++column) {
          std::int64_t vertical = 0;
          for (std::int64_t row = 0; row < 9; ++row) {
            vertical += kBinomial[row] * level[static_cast<std::ptrdiff_t>(py + row - 4) *
                                                   static_cast<std::ptrdiff_t>(stride) +
                                               static_cast<std::ptrdiff_t>(px + column - 4)];
          }
          sum += kBinomial[column] * (vertical >> 8);
        }
        return sum;
      };
      std::uint16_t patch[FastOrbExtractor::kPatchSide * FastOrbExtractor::kPatchSide];
      ASSERT_TRUE(extractor.last_smoothed_patch(i, patch));
      for (std::int64_t dy = -15; dy <= 15; ++dy) {
        for (std::int64_t dx = -15; dx <= 15; ++dx) {
          ASSERT_EQ(patch[(dy + 15) * 31 + dx + 15], smoothed_at(origin.x + dx, origin.y + dy))
              << "feature " << i << " dx " << dx << " dy " << dy;
        }
      }
      std::uint8_t expected[32] = {};
      for (std::uint32_t k = 0; k < FastOrbExtractor::kDescriptorPairs; ++k) {
        std::int32_t px = 0;
        std::int32_t py = 0;
        std::int32_t qx = 0;
        std::int32_t qy = 0;
        rotate_orb_point(origin.angle_bins, origin.angle_bin, pattern[k].px, pattern[k].py, &px,
                         &py);
        rotate_orb_point(origin.angle_bins, origin.angle_bin, pattern[k].qx, pattern[k].qy, &qx,
                         &qy);
        const bool bit = smoothed_at(std::int64_t{origin.x} + px, std::int64_t{origin.y} + py) <
                         smoothed_at(std::int64_t{origin.x} + qx, std::int64_t{origin.y} + qy);
        expected[k / 8] = static_cast<std::uint8_t>(expected[k / 8] | (bit ? 1U << (k % 8) : 0U));
      }
      ASSERT_EQ(std::memcmp(expected, features.descriptors()[i].words, sizeof(expected)), 0)
          << "feature " << i;
    }
    std::printf("%s: %llu pyramid pixels, %u orientations, patches and descriptors as defined\n",
                test.name, static_cast<unsigned long long>(pixels), features.count());
  }
}

TEST(FastOrb, NoAllocationPerCallOnARealImage) {
  cv::Mat image;
  if (!read_image(euroc_loop_image("left_img_0.pgm"), &image)) {
    GTEST_SKIP() << "euroc_loop_pairs not found under " << LCV_DATA_DIR;
  }
  OrbExtractor extractor;  // the facade, as the pipeline uses it
  ASSERT_TRUE(extractor.init(own_options()).ok());
  FeatureSet features;
  ASSERT_TRUE(features.init(500).ok());
  const test::AllocationGuard guard;
  ASSERT_TRUE(extractor.extract(image, &features).ok());
  ASSERT_TRUE(extractor.extract(image, &features).ok());
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_EQ(features.count(), 500U);
  EXPECT_LE(extractor.last_candidate_count(), extractor.candidate_capacity());
  EXPECT_LE(extractor.candidate_capacity(), 2U * OrbOptions{}.candidate_features);
  std::printf("EuRoC 752x480: %u features of %u candidates, %u full cells, %zu bytes at init\n",
              features.count(), extractor.last_candidate_count(), extractor.last_full_cell_count(),
              extractor.own()->storage_bytes());
  // Spread over the 8x6 grid (the image has untextured walls: OpenCV's bucketing covers 30).
  EXPECT_GE(extractor.last_full_cell_count(), 1U);
}

// OrbOptions::angle_bins: any divisor of 360 (others refused at init); the bins change which
// rotation of the pattern describes a feature (the nearest of them to its orientation), nothing
// else: the same keypoints.
TEST(FastOrb, AngleBinsPickTheNearestRotationAndChangeOnlyTheDescriptors) {
  cv::Mat image;
  if (!read_image(euroc_loop_image("left_img_0.pgm"), &image)) {
    GTEST_SKIP() << "euroc_loop_pairs not found under " << LCV_DATA_DIR;
  }
  for (const std::uint32_t bad : {0U, 7U, 720U}) {
    OrbOptions options = own_options();
    options.angle_bins = bad;
    FastOrbExtractor refused;
    EXPECT_FALSE(refused.init(options).ok()) << bad;
  }
  FastOrbExtractor coarse;
  FastOrbExtractor fine;
  OrbOptions coarse_options = own_options();
  coarse_options.angle_bins = 30;
  OrbOptions fine_options = own_options();
  fine_options.angle_bins = 360;
  ASSERT_TRUE(coarse.init(coarse_options).ok());
  ASSERT_TRUE(fine.init(fine_options).ok());
  FeatureSet coarse_features;
  FeatureSet fine_features;
  ASSERT_TRUE(coarse_features.init(500).ok());
  ASSERT_TRUE(fine_features.init(500).ok());
  ASSERT_TRUE(coarse.extract(image, &coarse_features).ok());
  ASSERT_TRUE(fine.extract(image, &fine_features).ok());
  ASSERT_EQ(fine_features.count(), coarse_features.count());
  std::uint32_t different = 0;
  for (std::uint32_t i = 0; i < fine_features.count(); ++i) {
    const Keypoint& a = coarse_features.keypoints()[i];
    const Keypoint& b = fine_features.keypoints()[i];
    ASSERT_EQ(a.x, b.x);
    ASSERT_EQ(a.y, b.y);
    ASSERT_EQ(a.angle, b.angle);
    FastOrbFeatureOrigin origin;
    ASSERT_TRUE(fine.last_feature_origin(i, &origin));
    EXPECT_EQ(origin.angle_bins, 360U);
    // The nearest whole degree of the orientation (an angle within 0.5 degree of the bin).
    const double off =
        std::fabs(std::remainder(static_cast<double>(b.angle) - origin.angle_bin, 360.0));
    EXPECT_LE(off, 0.5 + 1e-3) << "feature " << i;
    FastOrbFeatureOrigin coarse_origin;
    ASSERT_TRUE(coarse.last_feature_origin(i, &coarse_origin));
    EXPECT_EQ(coarse_origin.angle_bins, 30U);
    EXPECT_LE(std::fabs(std::remainder(
                  static_cast<double>(a.angle) - 12.0 * coarse_origin.angle_bin, 360.0)),
              6.0 + 1e-3);
    different += std::memcmp(coarse_features.descriptors()[i].words,
                             fine_features.descriptors()[i].words, 32) != 0
                     ? 1U
                     : 0U;
  }
  // Most features lie off a multiple of 12 degrees by more than a degree: their descriptors move.
  EXPECT_GT(different, fine_features.count() / 2);
}

TEST(FastOrb, PerCellBudgetIsRespectedAndWorkIsBoundedOnNoise) {
  const cv::Mat noise = noise_image(640, 480);
  const cv::Mat flat(480, 640, CV_8UC1, cv::Scalar(128));
  FastOrbExtractor extractor;
  ASSERT_TRUE(extractor.init(own_options()).ok());
  FeatureSet features;
  ASSERT_TRUE(features.init(500).ok());
  ASSERT_TRUE(extractor.extract(noise, &features).ok());
  const FastOrbWork noisy = extractor.last_work();
  EXPECT_EQ(features.count(), 500U);
  const OrbOptions& options = extractor.options();
  const std::uint32_t noisy_candidates = extractor.last_candidate_count();
  std::uint32_t full_cells = 0;
  std::uint32_t full_cells_level0 = 0;
  for (std::uint32_t level = 0; level < options.pyramid_levels; ++level) {
    for (std::uint32_t row = 0; row < options.grid_rows; ++row) {
      for (std::uint32_t column = 0; column < options.grid_columns; ++column) {
        const std::uint32_t fill = extractor.last_cell_fill(level, column, row);
        ASSERT_LE(fill, extractor.cell_capacity(level));
        full_cells += fill == extractor.cell_capacity(level) ? 1U : 0U;
        full_cells_level0 += level == 0 && fill == extractor.cell_capacity(level) ? 1U : 0U;
      }
    }
  }
  // Noise has corners everywhere: every cell of level 0 is full, and nearly all of the coarser
  // levels (resizing averages the noise down: measured 345 of 384 cells full).
  EXPECT_EQ(full_cells_level0, options.grid_rows * options.grid_columns);
  EXPECT_GE(full_cells * 100U,
            options.pyramid_levels * options.grid_rows * options.grid_columns * 85U);
  EXPECT_GE(extractor.last_candidate_count() * 10U, extractor.candidate_capacity() * 9U);

  ASSERT_TRUE(extractor.extract(flat, &features).ok());
  const FastOrbWork flat_work = extractor.last_work();
  EXPECT_EQ(features.count(), 0U);
  const FastOrbWork bound = extractor.work_bound(640, 480);
  std::printf(
      "noise: %llu pixels, %llu full tests, %llu corners, %llu heap steps, %llu harris; bound "
      "%llu heap steps, %llu harris\n",
      static_cast<unsigned long long>(noisy.pixels_tested),
      static_cast<unsigned long long>(noisy.full_tests),
      static_cast<unsigned long long>(noisy.corners),
      static_cast<unsigned long long>(noisy.heap_steps),
      static_cast<unsigned long long>(noisy.harris),
      static_cast<unsigned long long>(bound.heap_steps),
      static_cast<unsigned long long>(bound.harris));
  for (const FastOrbWork* work : {&noisy, &flat_work}) {
    EXPECT_EQ(work->pixels_tested, bound.pixels_tested);  // the size decides, not the texture
    EXPECT_EQ(work->pyramid_pixels, bound.pyramid_pixels);
    EXPECT_LE(work->full_tests, bound.full_tests);
    EXPECT_LE(work->corners, bound.corners);
    EXPECT_LE(work->heap_steps, bound.heap_steps);
    EXPECT_LE(work->harris, bound.harris);
    EXPECT_LE(work->descriptors, bound.descriptors);
  }
  EXPECT_EQ(flat_work.full_tests, 0U);
  EXPECT_GT(noisy.full_tests, noisy.pixels_tested / 10U);
  EXPECT_EQ(noisy.harris, noisy_candidates);
  EXPECT_EQ(noisy.descriptors, bound.descriptors);
}

// Rotates `image` by `degrees` about its centre (bilinear, own code: no imgproc), and maps points.
struct Rotation {
  double c;
  double s;
  double cx;
  double cy;
  // Source point of destination (x, y).
  void source(double x, double y, double* sx, double* sy) const {
    *sx = c * (x - cx) + s * (y - cy) + cx;
    *sy = -s * (x - cx) + c * (y - cy) + cy;
  }
  void destination(double x, double y, double* dx, double* dy) const {
    *dx = c * (x - cx) - s * (y - cy) + cx;
    *dy = s * (x - cx) + c * (y - cy) + cy;
  }
};

cv::Mat rotate(const cv::Mat& image, const Rotation& rotation) {
  cv::Mat out(image.rows, image.cols, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      double sx = 0.0;
      double sy = 0.0;
      rotation.source(x, y, &sx, &sy);
      const int x0 = static_cast<int>(std::floor(sx));
      const int y0 = static_cast<int>(std::floor(sy));
      if (x0 < 0 || y0 < 0 || x0 + 1 >= image.cols || y0 + 1 >= image.rows) {
        continue;
      }
      const double fx = sx - x0;
      const double fy = sy - y0;
      const double v = (1 - fx) * (1 - fy) * image.at<std::uint8_t>(y0, x0) +
                       fx * (1 - fy) * image.at<std::uint8_t>(y0, x0 + 1) +
                       (1 - fx) * fy * image.at<std::uint8_t>(y0 + 1, x0) +
                       fx * fy * image.at<std::uint8_t>(y0 + 1, x0 + 1);
      out.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v + 0.5);
    }
  }
  return out;
}

TEST(FastOrb, DescriptorsAreRotationInvariant) {
  const cv::Mat image = synthetic_scene(640, 480, 11);
  FastOrbExtractor extractor;
  ASSERT_TRUE(extractor.init(own_options()).ok());
  FeatureSet reference;
  FeatureSet rotated;
  ASSERT_TRUE(reference.init(500).ok());
  ASSERT_TRUE(rotated.init(500).ok());
  ASSERT_TRUE(extractor.extract(image, &reference).ok());
  HammingMatcher matcher;
  ASSERT_TRUE(matcher.init(500, HammingMatchOptions{}).ok());
  std::vector<DescriptorMatch> matches(500);
  for (const double degrees : {30.0, 90.0, 200.0}) {
    const double radians = degrees * 3.14159265358979323846 / 180.0;
    const Rotation rotation{std::cos(radians), std::sin(radians), 319.5, 239.5};
    const cv::Mat turned = rotate(image, rotation);
    ASSERT_TRUE(extractor.extract(turned, &rotated).ok());
    const std::uint32_t count =
        matcher.match(reference.descriptors(), reference.count(), rotated.descriptors(),
                      rotated.count(), matches.data());
    // Reference features whose rotated position stays well inside the image.
    std::uint32_t visible = 0;
    for (std::uint32_t i = 0; i < reference.count(); ++i) {
      double x = 0.0;
      double y = 0.0;
      rotation.destination(static_cast<double>(reference.keypoints()[i].x),
                           static_cast<double>(reference.keypoints()[i].y), &x, &y);
      visible += (x > 40 && y > 40 && x < 600 && y < 440) ? 1U : 0U;
    }
    std::uint32_t correct = 0;
    for (std::uint32_t m = 0; m < count; ++m) {
      const Keypoint& a = reference.keypoints()[matches[m].first];
      const Keypoint& b = rotated.keypoints()[matches[m].second];
      double x = 0.0;
      double y = 0.0;
      rotation.destination(static_cast<double>(a.x), static_cast<double>(a.y), &x, &y);
      const double tolerance = 3.0 * std::max(1.0, std::pow(1.2, a.octave));
      correct += std::hypot(x - static_cast<double>(b.x), y - static_cast<double>(b.y)) < tolerance
                     ? 1U
                     : 0U;
    }
    std::printf("rotation %.0f deg: %u visible features, %u matches, %u correct\n", degrees,
                visible, count, correct);
    // Measured 174 / 201 / 189 correct of 432 / 381 / 444 visible (30, 90, 200 degrees), 98 %
    // of the matches correct (the random G II pattern: 142 / 179 / 159); without steering a
    // 90-degree turn leaves almost no match.
    EXPECT_GE(correct * 4U, visible) << degrees;
    EXPECT_GE(correct * 10U, count * 9U) << degrees;
  }
}

// Matches (mutual, ratio 0.8, 80 bits) and RANSAC fundamental-matrix inliers of two feature sets.
void match_and_verify(const FeatureSet& a, const FeatureSet& b, std::uint32_t* matches,
                      std::uint32_t* inliers) {
  HammingMatcher matcher;
  ASSERT_TRUE(matcher.init(std::max(a.count(), b.count()), HammingMatchOptions{}).ok());
  std::vector<DescriptorMatch> found(a.count());
  *matches = matcher.match(a.descriptors(), a.count(), b.descriptors(), b.count(), found.data());
  *inliers = 0;
  if (*matches < 8) {
    return;
  }
  std::vector<cv::Point2f> pa;
  std::vector<cv::Point2f> pb;
  for (std::uint32_t m = 0; m < *matches; ++m) {
    pa.emplace_back(a.keypoints()[found[m].first].x, a.keypoints()[found[m].first].y);
    pb.emplace_back(b.keypoints()[found[m].second].x, b.keypoints()[found[m].second].y);
  }
  cv::setRNGSeed(1);
  std::vector<std::uint8_t> mask;
  cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, 2.0, 0.999, 2000, mask);
  *inliers = static_cast<std::uint32_t>(std::count(mask.begin(), mask.end(), 1));
}

TEST(FastOrb, QualityOnARealLoopPairNoWorseThanOpenCv) {
  cv::Mat images[4];
  for (int i = 0; i < 2; ++i) {
    const std::string name = "left_img_" + std::to_string(i) + ".pgm";
    if (!read_image(euroc_loop_image(name.c_str()), &images[i])) {
      GTEST_SKIP() << "euroc_loop_pairs not found under " << LCV_DATA_DIR;
    }
  }
  if (!read_image(euroc_loop_image("right_img_0.pgm"), &images[2]) ||
      !read_image(euroc_loop_image("left_img_2.pgm"), &images[3])) {
    GTEST_SKIP() << "euroc_loop_pairs incomplete";
  }
  std::uint32_t results[2][3][2] = {};  // implementation, pair, (matches, inliers)
  for (int implementation = 0; implementation < 2; ++implementation) {
    OrbOptions options = own_options();
    options.implementation =
        implementation == 0 ? OrbImplementation::kOwn : OrbImplementation::kOpenCv;
    OrbExtractor extractor;
    ASSERT_TRUE(extractor.init(options).ok());
    FeatureSet features[4];
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(features[i].init(500).ok());
      ASSERT_TRUE(extractor.extract(images[i], &features[i]).ok());
    }
    const int pairs[3][2] = {{0, 1}, {0, 2}, {0, 3}};  // loop pair, stereo pair, different place
    for (int p = 0; p < 3; ++p) {
      match_and_verify(features[pairs[p][0]], features[pairs[p][1]], &results[implementation][p][0],
                       &results[implementation][p][1]);
    }
    std::printf("%s: loop pair %u matches %u inliers; stereo %u / %u; different place %u / %u\n",
                implementation == 0 ? "own   " : "OpenCV", results[implementation][0][0],
                results[implementation][0][1], results[implementation][1][0],
                results[implementation][1][1], results[implementation][2][0],
                results[implementation][2][1]);
  }
  // Inliers of the true pairs against OpenCV's: the stereo pair within 10 %, the loop pair (a
  // viewpoint change of about 30 degrees) within 25 %. Measured (docs/vision.md): the pattern
  // learned on the cross-level selection's features (2026-12-18) 58 vs 74 on the loop pair, 243
  // vs 218 stereo, 0 vs 7 on the different place; the pattern before it 64 / 230 (63 with the
  // cross-level selection), the random G II pattern 54 / 202. One pair is noisy: over the 234 true
  // pairs of lcv_bench_verify the verification recall is 0.922 (OpenCV 0.944, lcv_bench_features).
  EXPECT_GE(results[0][0][1] * 100U, results[1][0][1] * 75U);
  EXPECT_GE(results[0][1][1] * 10U, results[1][1][1] * 9U);
  // The different place stays far below the loop pair.
  EXPECT_LT(results[0][2][1] * 3U, results[0][0][1]);
}

}  // namespace
}  // namespace lcv

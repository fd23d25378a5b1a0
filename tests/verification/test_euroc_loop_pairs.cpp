// The pair verifier on the real EuRoC V1_01 loop pairs (../shared/data/images/euroc_loop_pairs):
// frames (0,1) and (2,3) are the same places, the other four pairs different places. OpenCV's
// BFMatcher cross-check + findFundamentalMat(FM_RANSAC, 2 px) on the same features is the
// reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include "lcv/features/frame_store.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/verification/pair_verifier.hpp"
#include "real_images.hpp"

namespace lcv {
namespace {

struct PairCase {
  int query;
  int match;
  bool same_place;
};
constexpr std::uint32_t kSamePlaceFloor = 40;
constexpr std::uint32_t kDifferentPlaceCeiling = 10;  // precision-oriented preset
// The defaults (no ratio test) on different places: measured at most 29, bound 40 (still below
// kSamePlaceFloor).
constexpr std::uint32_t kDifferentPlaceCeilingDefaults = 40;
constexpr double kAgreementBound = 1.0;  // pixels, median Sampson distance

const PairCase kPairs[] = {{0, 1, true},  {2, 3, true},  {0, 2, false},
                           {0, 3, false}, {1, 2, false}, {1, 3, false}};

// OpenCV's reference path on our features: cross-checked brute-force matches, then RANSAC.
struct OpenCvReference {
  std::vector<cv::Point2f> first, second;
  cv::Mat fundamental;
  std::vector<unsigned char> mask;
  int inliers = 0;
};

cv::Mat descriptor_matrix(const FrameFeatures& features) {
  cv::Mat matrix(static_cast<int>(features.count), Descriptor256::kBytes, CV_8UC1);
  for (std::uint32_t i = 0; i < features.count; ++i) {
    std::memcpy(matrix.ptr(static_cast<int>(i)), features.descriptors[i].words,
                Descriptor256::kBytes);
  }
  return matrix;
}

OpenCvReference opencv_reference(const FrameFeatures& query, const FrameFeatures& match) {
  OpenCvReference reference;
  cv::BFMatcher matcher(cv::NORM_HAMMING, true);
  std::vector<cv::DMatch> matches;
  matcher.match(descriptor_matrix(query), descriptor_matrix(match), matches);
  for (const cv::DMatch& m : matches) {
    const Keypoint& a = query.keypoints[m.queryIdx];
    const Keypoint& b = match.keypoints[m.trainIdx];
    reference.first.emplace_back(a.x, a.y);
    reference.second.emplace_back(b.x, b.y);
  }
  if (reference.first.size() >= 8) {
    cv::setRNGSeed(1);
    reference.fundamental = cv::findFundamentalMat(reference.first, reference.second, cv::FM_RANSAC,
                                                   2.0, 0.99, reference.mask);
    reference.inliers = cv::countNonZero(reference.mask);
  }
  return reference;
}

double median(std::vector<double> values) {
  if (values.empty()) {
    return 0.0;
  }
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2),
                   values.end());
  return values[values.size() / 2];
}

Eigen::Matrix3d to_eigen(const cv::Mat& matrix) {
  Eigen::Matrix3d result;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      result(r, c) = matrix.at<double>(r, c);
    }
  }
  return result;
}

class EurocLoopPairs : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string folder = test::data_path("images/euroc_loop_pairs/");
    if (!test::file_exists(folder + "left_img_0.pgm")) {
      GTEST_SKIP() << "real images not found in " << folder << " (../shared/data is not present)";
    }
    ASSERT_TRUE(extractor_.init(OrbOptions{}).ok());
    ASSERT_TRUE(store_.init(8, 500).ok());
    FeatureSet features;
    ASSERT_TRUE(features.init(500).ok());
    for (int frame = 0; frame < 4; ++frame) {
      const cv::Mat image = test::load_grey(folder + "left_img_" + std::to_string(frame) + ".pgm");
      ASSERT_FALSE(image.empty());
      ASSERT_TRUE(extractor_.extract(image, &features).ok());
      ASSERT_EQ(features.count(), 500U) << "frame " << frame;
      ASSERT_TRUE(store_.store(static_cast<FrameIndex>(frame), features.view()).ok());
    }
    ASSERT_TRUE(verifier_.init(&store_, PairVerifierOptions{}).ok());
    ASSERT_TRUE(precise_.init(&store_, PairVerifierOptions::precision_oriented()).ok());
  }

  OrbExtractor extractor_;
  FrameStore store_;
  PairVerifier verifier_;  // the defaults (recall-oriented, no ratio test)
  PairVerifier precise_;   // PairVerifierOptions::precision_oriented()
};

TEST_F(EurocLoopPairs, SamePlacesManyInliersDifferentPlacesFew) {
  for (const PairCase& pair : kPairs) {
    const auto query = static_cast<FrameIndex>(pair.query);
    const auto match = static_cast<FrameIndex>(pair.match);
    const VerificationResult ours = verifier_.verify(query, match);
    const VerificationResult precise = precise_.verify(query, match);
    const OpenCvReference reference = opencv_reference(store_.find(query), store_.find(match));
    std::printf(
        "pair (%d,%d) %s: ours %u matches %u inliers | precision-oriented %u matches %u inliers | "
        "OpenCV %zu matches %d inliers\n",
        pair.query, pair.match, pair.same_place ? "same place     " : "different place",
        ours.matches, ours.inliers, precise.matches, precise.inliers, reference.first.size(),
        reference.inliers);
    ASSERT_TRUE(ours.available);
    ASSERT_TRUE(precise.available);
    // Measured (x86-64) with the defaults (no ratio test, Sampson 2.5 px): same places 103 and 87
    // inliers (OpenCV 116 and 102), different places 29, 19, 29, 16 (OpenCV 13 to 14: like
    // OpenCV, and a little more so, the defaults find a spurious F with more than TH = 8 inliers
    // between different places). With the precision-oriented preset (ratio 0.8, Sampson 1.4 px):
    // same places 80 and 57, different places 7, 0, 0, 0. Bounds with room for ORB differences
    // between architectures.
    if (pair.same_place) {
      EXPECT_GE(ours.inliers, kSamePlaceFloor);
      EXPECT_GE(precise.inliers, kSamePlaceFloor);
      // Our counts track OpenCV's: of the same order (measured ratio 0.89 and 0.85 for the
      // defaults, 0.69 and 0.56 for the preset, whose ratio test removes ambiguous matches).
      EXPECT_GE(static_cast<double>(ours.inliers), 0.6 * reference.inliers);
      EXPECT_LE(static_cast<double>(ours.inliers), 1.2 * reference.inliers);
      EXPECT_GE(static_cast<double>(precise.inliers), 0.4 * reference.inliers);
      EXPECT_LE(static_cast<double>(precise.inliers), 1.2 * reference.inliers);
    } else {
      // The defaults: far below the same places (>= 87) though above TH; the preset: few.
      EXPECT_LE(ours.inliers, kDifferentPlaceCeilingDefaults);
      EXPECT_LE(precise.inliers, kDifferentPlaceCeiling);
      EXPECT_LT(static_cast<int>(precise.inliers), reference.inliers);
    }
  }
}

TEST_F(EurocLoopPairs, FundamentalMatrixAgreesWithOpenCv) {
  for (const PairCase& pair : kPairs) {
    if (!pair.same_place) {
      continue;
    }
    const FrameFeatures query = store_.find(static_cast<FrameIndex>(pair.query));
    const FrameFeatures match = store_.find(static_cast<FrameIndex>(pair.match));
    const PairVerification ours =
        verifier_.verify_features(query, match,
                                  verifier_.pair_seed(static_cast<FrameIndex>(pair.query),
                                                      static_cast<FrameIndex>(pair.match)));
    ASSERT_TRUE(ours.model.valid());
    const OpenCvReference reference = opencv_reference(query, match);
    ASSERT_FALSE(reference.fundamental.empty());
    const Eigen::Matrix3d theirs = to_eigen(reference.fundamental);
    // OpenCV's inliers under our F, our inliers under OpenCV's F (Sampson distance, pixels).
    std::vector<double> opencv_inliers_under_ours;
    for (std::size_t k = 0; k < reference.first.size(); ++k) {
      if (reference.mask[k] != 0) {
        const PointCorrespondence c{reference.first[k].x, reference.first[k].y,
                                    reference.second[k].x, reference.second[k].y};
        opencv_inliers_under_ours.push_back(
            FundamentalRansac::sampson_distance(ours.model.fundamental, c));
      }
    }
    std::vector<double> our_inliers_under_opencv;
    for (std::uint32_t k = 0; k < ours.ransac_points; ++k) {
      if (verifier_.last_inlier_mask()[k] != 0) {
        our_inliers_under_opencv.push_back(
            FundamentalRansac::sampson_distance(theirs, verifier_.last_correspondences()[k]));
      }
    }
    const double theirs_under_ours = median(opencv_inliers_under_ours);
    const double ours_under_theirs = median(our_inliers_under_opencv);
    std::printf(
        "pair (%d,%d): median Sampson distance of OpenCV's inliers under our F %.3f px, "
        "of ours under OpenCV's F %.3f px\n",
        pair.query, pair.match, theirs_under_ours, ours_under_theirs);
    // Measured 0.39 and 0.39 px (theirs under ours), 0.44 and 0.52 px (ours under theirs): both
    // models explain the other's inliers within the inlier threshold.
    EXPECT_LT(theirs_under_ours, kAgreementBound);
    EXPECT_LT(ours_under_theirs, kAgreementBound);
  }
}

}  // namespace
}  // namespace lcv

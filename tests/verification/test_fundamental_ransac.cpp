// FundamentalRansac on synthetic correspondences with a known epipolar geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "allocation_guard.hpp"
#include "lcv/core/random.hpp"
#include "lcv/verification/fundamental_ransac.hpp"

namespace lcv {
namespace {

struct SyntheticScene {
  std::vector<PointCorrespondence> correspondences;
  std::vector<bool> is_inlier;
  Eigen::Matrix3d fundamental;
};

// Two pinhole cameras (f = 450 px, 752x480) looking at random points 2..8 m away; `outliers` of
// the correspondences are replaced by random pairs; inliers get Gaussian noise of `noise` px.
SyntheticScene make_scene(int inliers, int outliers, double noise, std::uint64_t seed) {
  Pcg32 generator(seed, 7);
  Eigen::Matrix3d camera;
  camera << 450, 0, 376, 0, 450, 240, 0, 0, 1;
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.15, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d translation(0.6, 0.05, 0.2);
  Eigen::Matrix3d skew;
  skew << 0, -translation.z(), translation.y(), translation.z(), 0, -translation.x(),
      -translation.y(), translation.x(), 0;
  SyntheticScene scene;
  scene.fundamental = camera.inverse().transpose() * skew * rotation * camera.inverse();
  scene.fundamental /= scene.fundamental.norm();
  while (static_cast<int>(scene.correspondences.size()) < inliers) {
    const Eigen::Vector3d point(generator.uniform_real(-3, 3), generator.uniform_real(-2, 2),
                                generator.uniform_real(2, 8));
    const Eigen::Vector3d first = camera * point;
    const Eigen::Vector3d second = camera * (rotation * point + translation);
    if (second.z() <= 0) {
      continue;
    }
    const double x1 = first.x() / first.z() + noise * generator.normal();
    const double y1 = first.y() / first.z() + noise * generator.normal();
    const double x2 = second.x() / second.z() + noise * generator.normal();
    const double y2 = second.y() / second.z() + noise * generator.normal();
    if (x1 < 0 || x1 > 752 || y1 < 0 || y1 > 480 || x2 < 0 || x2 > 752 || y2 < 0 || y2 > 480) {
      continue;
    }
    scene.correspondences.push_back({static_cast<float>(x1), static_cast<float>(y1),
                                     static_cast<float>(x2), static_cast<float>(y2)});
    scene.is_inlier.push_back(true);
  }
  for (int k = 0; k < outliers; ++k) {
    scene.correspondences.push_back({static_cast<float>(generator.uniform_real(0, 752)),
                                     static_cast<float>(generator.uniform_real(0, 480)),
                                     static_cast<float>(generator.uniform_real(0, 752)),
                                     static_cast<float>(generator.uniform_real(0, 480))});
    scene.is_inlier.push_back(false);
  }
  // Shuffle so that inliers are not all first.
  for (std::size_t i = scene.correspondences.size(); i > 1; --i) {
    const auto j = generator.uniform_below(static_cast<std::uint32_t>(i));
    std::swap(scene.correspondences[i - 1], scene.correspondences[j]);
    const bool swap_flag = scene.is_inlier[i - 1];
    scene.is_inlier[i - 1] = scene.is_inlier[j];
    scene.is_inlier[j] = swap_flag;
  }
  return scene;
}

TEST(FundamentalRansac, RecoversTheEpipolarGeometryWithFortyPercentOutliers) {
  const SyntheticScene scene = make_scene(120, 80, 0.5, 11);
  FundamentalRansac ransac;
  ASSERT_TRUE(ransac.init(256, FundamentalRansacOptions{}).ok());
  Pcg32 generator(5, 5);
  std::vector<std::uint8_t> mask(scene.correspondences.size());
  const FundamentalSummary summary = ransac.estimate(
      scene.correspondences.data(), static_cast<std::uint32_t>(scene.correspondences.size()),
      generator, mask.data());
  ASSERT_TRUE(summary.valid());
  EXPECT_TRUE(summary.rank_two);
  EXPECT_NEAR(summary.fundamental.norm(), 1.0, 1e-9);
  EXPECT_LT(std::fabs(summary.fundamental.determinant()), 1e-9);
  // True inliers with 0.5 px noise: nearly all found (Sampson 1.4 px is 2.8 sigma of the
  // Sampson distance); random outliers fall within 1.4 px of some epipolar line rarely.
  int true_found = 0;
  int false_found = 0;
  for (std::size_t k = 0; k < mask.size(); ++k) {
    true_found += (mask[k] != 0 && scene.is_inlier[k]) ? 1 : 0;
    false_found += (mask[k] != 0 && !scene.is_inlier[k]) ? 1 : 0;
  }
  EXPECT_GE(true_found, 112);
  EXPECT_LE(false_found, 8);
  EXPECT_EQ(static_cast<int>(summary.inliers), true_found + false_found);
  // The estimate explains the noise-free geometry: true inliers under the estimated F.
  double sum = 0;
  int counted = 0;
  for (std::size_t k = 0; k < mask.size(); ++k) {
    if (scene.is_inlier[k]) {
      sum += FundamentalRansac::sampson_distance(summary.fundamental, scene.correspondences[k]);
      ++counted;
    }
  }
  EXPECT_LT(sum / counted, 0.8);
}

TEST(FundamentalRansac, IsDeterministicForTheSameSeedAndAllocationFree) {
  const SyntheticScene scene = make_scene(60, 60, 0.5, 12);
  FundamentalRansac ransac;
  ASSERT_TRUE(ransac.init(128, FundamentalRansacOptions{}).ok());
  Pcg32 first_generator(9, 9);
  Pcg32 second_generator(9, 9);
  const auto count = static_cast<std::uint32_t>(scene.correspondences.size());
  const test::AllocationGuard guard;
  const FundamentalSummary first =
      ransac.estimate(scene.correspondences.data(), count, first_generator, nullptr);
  const FundamentalSummary second =
      ransac.estimate(scene.correspondences.data(), count, second_generator, nullptr);
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_TRUE(test::allocation_counting_active());
  EXPECT_EQ(first.inliers, second.inliers);
  EXPECT_TRUE(first.fundamental == second.fundamental);
}

TEST(FundamentalRansac, ReportsTooFewAndDegenerateInputs) {
  FundamentalRansac ransac;
  ASSERT_TRUE(ransac.init(64, FundamentalRansacOptions{}).ok());
  Pcg32 generator(1, 1);
  std::vector<PointCorrespondence> few(7, PointCorrespondence{1, 2, 3, 4});
  EXPECT_EQ(ransac.estimate(few.data(), 7, generator, nullptr).termination,
            FundamentalTermination::kTooFewPoints);
  // Every point identical: every 8x9 system has rank 1.
  std::vector<PointCorrespondence> same(20, PointCorrespondence{10, 20, 30, 40});
  const FundamentalSummary summary = ransac.estimate(same.data(), 20, generator, nullptr);
  EXPECT_EQ(summary.termination, FundamentalTermination::kAllDegenerate);
  EXPECT_EQ(summary.inliers, 0U);
  EXPECT_EQ(summary.degenerate_samples, FundamentalRansacOptions{}.iterations);
}

TEST(FundamentalRansac, RejectsBadOptions) {
  FundamentalRansac ransac;
  EXPECT_FALSE(ransac.init(7, FundamentalRansacOptions{}).ok());
  FundamentalRansacOptions options;
  options.iterations = 0;
  EXPECT_FALSE(ransac.init(100, options).ok());
  options = FundamentalRansacOptions{};
  options.sampson_threshold = 0.0F;
  EXPECT_FALSE(ransac.init(100, options).ok());
}

}  // namespace
}  // namespace lcv

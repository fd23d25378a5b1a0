// LoopPoseEstimator on synthetic correspondences with a known relative pose: stereo points of
// frame j, the same scene seen from frame i, descriptor matches made identical by construction,
// plus outliers and features without stereo points.
#include "lcv/verification/loop_pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "allocation_guard.hpp"
#include "lcv/core/random.hpp"

namespace lcv {
namespace {

struct SyntheticPair {
  FeatureSet query, match;
  std::vector<Eigen::Vector3f> query_points, match_points;
};

Descriptor256 random_descriptor(Pcg32* random) {
  Descriptor256 d;
  for (auto& word : d.words) {
    word = (std::uint64_t{random->next_u32()} << 32U) | random->next_u32();
  }
  return d;
}

// Pose of camera j in camera i: rotation about the vertical (camera y) axis and a translation.
SyntheticPair make_pair(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation,
                        std::uint32_t count, std::uint32_t outliers) {
  constexpr double kFocal = 500.0, kCx = 319.5, kCy = 239.5;
  SyntheticPair pair;
  EXPECT_TRUE(pair.query.init(count).ok());
  EXPECT_TRUE(pair.match.init(count).ok());
  Pcg32 random(7, 11);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::uint32_t n = 0;
  while (n < count) {
    // A point in front of camera j, 3..25 m away.
    const Eigen::Vector3d pj(random.uniform_real(-8.0, 8.0), random.uniform_real(-3.0, 1.5),
                             random.uniform_real(3.0, 25.0));
    const Eigen::Vector3d pi = rotation * pj + translation;
    if (pi.z() < 1.0) {
      continue;
    }
    const double u = kFocal * pi.x() / pi.z() + kCx;
    const double v = kFocal * pi.y() / pi.z() + kCy;
    if (u < 0 || u >= 640 || v < 0 || v >= 480) {
      continue;
    }
    const Descriptor256 d = random_descriptor(&random);
    pair.query.descriptors()[n] = d;
    pair.match.descriptors()[n] = d;
    Keypoint k;
    k.x = static_cast<float>(u);
    k.y = static_cast<float>(v);
    pair.query.keypoints()[n] = k;
    pair.match.keypoints()[n] = k;
    // Stereo points: depth noise growing with the square of the depth (0.25 px of disparity).
    const double noise = 0.25 * pi.z() * pi.z() / (kFocal * 0.12) * random.uniform_real(-1.0, 1.0);
    pair.query_points.push_back((pi * (1.0 + noise / pi.z())).cast<float>());
    pair.match_points.push_back(pj.cast<float>());
    if (n < outliers) {  // wrong 3D point in frame j: an outlier
      pair.match_points.back() += Eigen::Vector3f(3.0F, -1.0F, 4.0F);
    }
    if (n % 10 == 9) {  // no stereo match in frame i
      pair.query_points.back() = Eigen::Vector3f(nan, nan, nan);
    }
    ++n;
  }
  pair.query.set_count(count);
  pair.match.set_count(count);
  return pair;
}

TEST(LoopPose, RecoversAKnownRelativePose) {
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d translation(0.8, 0.02, -2.5);
  SyntheticPair pair = make_pair(rotation, translation, 300, 60);
  LoopPoseEstimator estimator;
  LoopPoseOptions options;
  options.max_features = 300;
  ASSERT_TRUE(estimator.init(options).ok());
  test::AllocationGuard guard;
  const LoopPose pose = estimator.estimate(pair.query.view(), pair.query_points.data(),
                                           pair.match.view(), pair.match_points.data(), 1);
  EXPECT_EQ(guard.allocations(), 0U);
  ASSERT_TRUE(pose.valid);
  EXPECT_EQ(pose.matches, 270U);  // every tenth feature has no stereo point in frame i
  EXPECT_GE(pose.inliers, 180U);
  EXPECT_LE(pose.inliers, 216U);  // the 54 usable outliers are rejected
  EXPECT_LT((pose.translation - translation).norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(pose.rotation.transpose() * rotation).angle(), 0.002);
  EXPECT_LT(pose.rms_error_px, 0.5);
  // Deterministic.
  const LoopPose again = estimator.estimate(pair.query.view(), pair.query_points.data(),
                                            pair.match.view(), pair.match_points.data(), 1);
  EXPECT_EQ(again.translation, pose.translation);
}

TEST(LoopPose, TooFewPointsIsInvalid) {
  SyntheticPair pair =
      make_pair(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, -1.0), 20, 15);
  LoopPoseEstimator estimator;
  LoopPoseOptions options;
  options.max_features = 20;
  ASSERT_TRUE(estimator.init(options).ok());
  const LoopPose pose = estimator.estimate(pair.query.view(), pair.query_points.data(),
                                           pair.match.view(), pair.match_points.data(), 1);
  EXPECT_FALSE(pose.valid);
  EXPECT_LT(pose.inliers, options.min_inliers);
  LoopPoseOptions bad;
  bad.min_inliers = 2;
  EXPECT_FALSE(estimator.init(bad).ok());
}

}  // namespace
}  // namespace lcv

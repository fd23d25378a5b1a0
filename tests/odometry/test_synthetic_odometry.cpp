// Stereo VO against known poses: a textured box room rendered by ray casting from a moving stereo
// camera inside the test (no data files needed).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <Eigen/Geometry>

#include "lcv/odometry/stereo_odometry.hpp"

namespace lcv {
namespace {

constexpr int kWidth = 480;
constexpr int kHeight = 360;
constexpr double kFocal = 300.0;
constexpr double kBaseline = 0.12;

// Grey level of a random-block texture at in-plane coordinates (a, b) metres: blocks of 0.3 m and
// 0.12 m with hashed grey levels, so that block corners make distinctive FAST corners.
std::uint8_t texture(double a, double b, int plane) {
  auto hash = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL ^
                      static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4FULL ^
                      static_cast<std::uint64_t>(k) * 0x165667B19E3779F9ULL;
    h ^= h >> 29U;
    h *= 0xBF58476D1CE4E5B9ULL;
    h ^= h >> 32U;
    return static_cast<int>(h & 0xFFU);
  };
  const int coarse = hash(static_cast<std::int64_t>(std::floor(a / 0.3)),
                          static_cast<std::int64_t>(std::floor(b / 0.3)), plane);
  const int fine = hash(static_cast<std::int64_t>(std::floor(a / 0.12)) + 1000,
                        static_cast<std::int64_t>(std::floor(b / 0.12)) + 1000, plane + 7);
  return static_cast<std::uint8_t>((coarse * 5 + fine * 3) / 8);
}

// The room: walls x = -3, x = 3, floor y = 1.5, ceiling y = -2, front wall z = 10 (camera frame
// of the first pose: x right, y down, z forward).
void render(const Eigen::Isometry3d& world_from_camera, cv::Mat* image) {
  const Eigen::Matrix3d rotation = world_from_camera.linear();
  const Eigen::Vector3d origin = world_from_camera.translation();
  for (int v = 0; v < kHeight; ++v) {
    auto* row = image->ptr<std::uint8_t>(v);
    for (int u = 0; u < kWidth; ++u) {
      const Eigen::Vector3d direction =
          rotation *
          Eigen::Vector3d((u - kWidth / 2.0) / kFocal, (v - kHeight / 2.0) / kFocal, 1.0);
      double best = 1e9;
      std::uint8_t value = 0;
      const struct {
        int axis;
        double position;
      } planes[] = {{0, -3.0}, {0, 3.0}, {1, 1.5}, {1, -2.0}, {2, 10.0}};
      for (int p = 0; p < 5; ++p) {
        const int axis = planes[p].axis;
        if (std::fabs(direction(axis)) < 1e-9) {
          continue;
        }
        const double t = (planes[p].position - origin(axis)) / direction(axis);
        if (t <= 0 || t >= best) {
          continue;
        }
        best = t;
        const Eigen::Vector3d hit = origin + t * direction;
        const int a = (axis + 1) % 3;
        const int b = (axis + 2) % 3;
        value = texture(hit(a), hit(b), p);
      }
      row[u] = value;
    }
  }
}

Eigen::Isometry3d pose_at(int frame) {
  // Forward 8 cm per frame, turning 0.8 degrees per frame, a slight vertical bob.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.014 * frame, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.02 * frame, 0.01 * std::sin(frame), 0.08 * frame);
  return pose;
}

TEST(StereoOdometrySynthetic, RecoversKnownMotionOfARenderedScene) {
  StereoCameraModel camera{kWidth, kHeight, kFocal, kWidth / 2.0, kHeight / 2.0, kBaseline};
  StereoOdometry odometry;
  ASSERT_TRUE(odometry.init(camera, StereoOdometryOptions{}).ok());
  cv::Mat left(kHeight, kWidth, CV_8UC1);
  cv::Mat right(kHeight, kWidth, CV_8UC1);
  constexpr int kFrames = 6;
  double worst_translation = 0;
  double worst_rotation = 0;
  for (int frame = 0; frame < kFrames; ++frame) {
    const Eigen::Isometry3d left_pose = pose_at(frame);
    Eigen::Isometry3d right_pose = left_pose;
    right_pose.translation() += left_pose.linear() * Eigen::Vector3d(kBaseline, 0, 0);
    render(left_pose, &left);
    render(right_pose, &right);
    const OdometryResult result = odometry.process(left, right);
    if (frame == 0) {
      EXPECT_EQ(result.status, OdometryStatus::kFirstFrame);
      EXPECT_GT(result.stereo_matches, 150U);
      continue;
    }
    ASSERT_TRUE(result.valid) << "frame " << frame << ": " << odometry_status_name(result.status);
    const Eigen::Isometry3d truth = pose_at(frame - 1).inverse() * left_pose;
    const double translation_error = (result.motion.translation - truth.translation()).norm();
    const double rotation_error =
        Eigen::AngleAxisd(result.motion.rotation.transpose() * truth.linear()).angle();
    worst_translation = std::max(worst_translation, translation_error);
    worst_rotation = std::max(worst_rotation, rotation_error);
    std::printf(
        "frame %d: %u stereo, %u temporal, %u inliers, rms %.2f px, error %.4f m %.4f deg\n", frame,
        result.stereo_matches, result.temporal_matches, result.inliers, result.inlier_rms_error,
        translation_error, rotation_error * 180.0 / M_PI);
  }
  // Measured on x86-64: worst errors 1.8 cm and 0.12 degree for steps of 8 cm and 0.8 degree
  // (the blocky texture aliases at a distance, which limits keypoint accuracy).
  EXPECT_LT(worst_translation, 0.03);
  EXPECT_LT(worst_rotation, 0.3 * M_PI / 180.0);
}

TEST(StereoOdometrySynthetic, ReportsFailureAndFallsBackToConstantVelocity) {
  StereoCameraModel camera{kWidth, kHeight, kFocal, kWidth / 2.0, kHeight / 2.0, kBaseline};
  StereoOdometry odometry;
  ASSERT_TRUE(odometry.init(camera, StereoOdometryOptions{}).ok());
  cv::Mat left(kHeight, kWidth, CV_8UC1);
  cv::Mat right(kHeight, kWidth, CV_8UC1);
  OdometryResult last_valid;
  for (int frame = 0; frame < 2; ++frame) {
    Eigen::Isometry3d right_pose = pose_at(frame);
    right_pose.translation() += pose_at(frame).linear() * Eigen::Vector3d(kBaseline, 0, 0);
    render(pose_at(frame), &left);
    render(right_pose, &right);
    last_valid = odometry.process(left, right);
  }
  ASSERT_TRUE(last_valid.valid);
  // A blank frame: no features.
  const cv::Mat blank(kHeight, kWidth, CV_8UC1, cv::Scalar(128));
  const OdometryResult failed = odometry.process(blank, blank);
  EXPECT_FALSE(failed.valid);
  EXPECT_TRUE(failed.fallback_used);
  EXPECT_NE(failed.status, OdometryStatus::kValid);
  const Eigen::Isometry3d truth = pose_at(0).inverse() * pose_at(1);
  EXPECT_LT((failed.motion.translation - truth.translation()).norm(), 0.03);
  // Constant velocity: exactly the last valid motion.
  EXPECT_EQ(failed.motion.translation, last_valid.motion.translation);
  EXPECT_EQ(failed.motion.rotation, last_valid.motion.rotation);
  // Wrong image size.
  const cv::Mat small(100, 100, CV_8UC1, cv::Scalar(0));
  const OdometryResult wrong = odometry.process(small, small);
  EXPECT_EQ(wrong.status, OdometryStatus::kInvalidImage);
  EXPECT_TRUE(wrong.fallback_used);
}

}  // namespace
}  // namespace lcv

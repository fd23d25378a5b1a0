// LoopPoseEstimator: the metric relative pose of a verified loop (i, j) from the stereo points of
// both frames, so that the main map receives "frame j is here, seen from frame i" instead of
// "i and j are at about the same place". Two frames of one place a few metres apart are a loop
// (MISSION.md: ground truth < 10 m); a position-only "same place" edge then carries metres of
// error, which the metric pose does not.
//
// Method
//   1. Descriptor matching of the two frames' left features (HammingMatcher: ratio, distance,
//      mutual check), keeping the pairs whose features both have a stereo point (triangulated by
//      the odometry: X = (u - c_x) Z / f, Y = (v - c_y) Z / f, Z = f b / d).
//   2. RANSAC over `iterations` minimal samples of 3 pairs (a seeded Pcg32): the rigid motion
//      p_i = R p_j + t by the SVD of the cross-covariance (W. Kabsch, Acta Cryst. 1976; K. S.
//      Arun, T. S. Huang, S. D. Blostein, IEEE PAMI 1987); a pair is an inlier iff the point of
//      frame j, moved into frame i, projects within reprojection_px of the feature in image i
//      (stereo depth is poor far away — sigma_Z = Z^2 sigma_d / (f b) — the image position is
//      not, so the image decides).
//   3. Gauss-Newton on the reprojection error of the inliers (refinement_iterations steps,
//      left-multiplied so(3) x R^3 increments, 6x6 normal equations), inliers recounted.
//      Valid iff at least min_inliers inliers.
//
// Contract: init() allocates (matcher, match and point arrays for max_features); estimate()
// never allocates and has a fixed worst case: max_features^2 Hamming distances + iterations x
// (a 3x3 SVD + max_features residuals) + one refinement. Deterministic: the generator is seeded
// by `seed` and the pair. T = (rotation, translation) maps points of frame j into frame i, i.e.
// it is the pose of camera j in camera i (camera frame: x right, y down, z forward).
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "lcv/core/status.hpp"
#include "lcv/features/feature_set.hpp"
#include "lcv/features/hamming_matcher.hpp"

namespace lcv {

struct LoopPoseOptions {
  std::uint32_t max_features = 500;
  HammingMatchOptions matching{0.8F, 64, true};
  std::uint32_t iterations = 64;
  double reprojection_px = 2.5;
  std::uint32_t refinement_iterations = 6;
  std::uint32_t min_inliers = 12;
  /// The rectified left camera (pixels), e.g. the odometry's StereoCameraModel.
  double focal = 500.0;
  double center_x = 319.5;
  double center_y = 239.5;
  std::uint64_t seed = 0x6c63762d6c6f6f70ULL;
};

struct LoopPose {
  bool valid = false;
  std::uint32_t matches = 0;  ///< descriptor matches with a stereo point in both frames
  std::uint32_t inliers = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< p_i = rotation p_j + translation
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double rms_error_px = 0.0;  ///< reprojection error of the inliers
};

class LoopPoseEstimator {
 public:
  LoopPoseEstimator() noexcept = default;
  LoopPoseEstimator(const LoopPoseEstimator&) = delete;
  LoopPoseEstimator& operator=(const LoopPoseEstimator&) = delete;

  [[nodiscard]] Status init(const LoopPoseOptions& options);

  /// `points_*[k]` is the stereo point of feature k (NaN x when the feature has none).
  [[nodiscard]] LoopPose estimate(const FrameFeatures& query, const Eigen::Vector3f* query_points,
                                  const FrameFeatures& match, const Eigen::Vector3f* match_points,
                                  std::uint64_t pair_seed) noexcept;

  [[nodiscard]] const LoopPoseOptions& options() const noexcept { return options_; }

 private:
  LoopPoseOptions options_;
  HammingMatcher matcher_;
  std::unique_ptr<DescriptorMatch[]> matches_;
  std::unique_ptr<Eigen::Vector3d[]> query_points_;  // of the usable pairs
  std::unique_ptr<Eigen::Vector3d[]> match_points_;
  std::unique_ptr<Eigen::Vector2d[]> query_pixels_;  // image i positions of the usable pairs
  std::unique_ptr<std::uint32_t[]> inliers_;         // indices of the inlier pairs
};

}  // namespace lcv

// StereoOdometry: frame-to-frame stereo visual odometry on rectified images, in the spirit of
// libviso2 / StereoScan (A. Geiger, J. Ziegler, C. Stiller, "StereoScan: Dense 3d reconstruction
// in real-time", IV 2011, section III): features in both images, stereo matches along image rows,
// triangulation, temporal matches to the previous frame, and the motion minimising the
// reprojection error into the current left and right images (their eq. 1-2) by RANSAC over
// 3-point samples with Gauss-Newton, then Gauss-Newton refinement on all inliers.
//
// Per frame (process()):
//   1. ORB with grid bucketing in the left and the right image (OrbExtractor).
//   2. Stereo: for each left feature the right features within row_tolerance of its row and with
//      disparity in [min_disparity, max_disparity] (a row index built by counting sort); nearest
//      by Hamming distance with a ratio test; the disparity refined to sub-pixel by patch SAD and
//      a parabola or equiangular fit (subpixel_radius, subpixel_search, subpixel_fit; with
//      refinement on, keypoints 0 px apart are candidates and the refined disparity must reach
//      min_disparity). Triangulation: Z = f b / d, X = (u - c_x) Z / f, Y = (v - c_y) Z / f.
//   3. Temporal: the current left features against the previous frame's triangulated ones
//      (HammingMatcher, ratio + mutual check), image displacement <= max_displacement.
//   4. Motion: X_current = R X_previous + t. RANSAC: `ransac_iterations` samples of 3 matches from
//      a seeded Pcg32, each solved by `sample_iterations` Gauss-Newton steps from the identity
//      (left-multiplied so(3) x R^3 increments, 6x6 normal equations); inlier iff its reprojection
//      error (left 2D error, right horizontal error when the current feature has a stereo match)
//      is below inlier_threshold pixels. Then `refinement_iterations` steps on all inliers.
//   5. Validity: at least min_inliers inliers, |t| <= max_translation, rotation angle <=
//      max_rotation. Otherwise the result is invalid and says why.
//
// Output: `motion` is the pose of the current left camera in the previous left camera frame
// (T_previous_current, the inverse of (R, t) above): pose_k = pose_{k-1} * motion.
// Documented fallback: when a frame is invalid, `motion` holds the last valid motion (constant
// velocity; identity before the first valid frame) and `fallback_used` is true; the caller may use
// it or drop the frame. The next frame is always matched against the last processed frame (the
// chain restarts from an invalid frame; no older frame is kept).
//
// Contract
// - init() allocates everything: two FeatureSets and the per-feature arrays for two frames
//   (about 200 bytes per feature), the row index (4 bytes per image row + 4 per feature).
// - process() allocates only inside OpenCV's ORB (see orb_extractor.hpp: bounded by the image size
//   and candidate count, measured in tests/features); lcv's own steps never allocate.
// - Worst-case cost for F features: 2 ORB extractions + F * (candidates in 2 row_tolerance + 1
//   rows) + F^2 Hamming distances + ransac_iterations * (sample_iterations * 3-point GN + F
//   reprojections) + refinement_iterations * F. Measured by lcv_bench_verify (vo_ms_median).
// - Deterministic: the RANSAC generator is re-seeded from options.seed and the frame count.
// - Preconditions: rectified CV_8UC1 images of the camera's size (row-aligned, equal intrinsics).
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lcv/core/status.hpp"
#include "lcv/features/feature_set.hpp"
#include "lcv/features/hamming_matcher.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/geometry/se2.hpp"

namespace lcv {

/// A rigid motion: X' = rotation * X + translation.
struct RigidMotion {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  [[nodiscard]] RigidMotion inverse() const noexcept {
    RigidMotion result;
    result.rotation = rotation.transpose();
    result.translation = -(rotation.transpose() * translation);
    return result;
  }
  [[nodiscard]] RigidMotion operator*(const RigidMotion& other) const noexcept {
    RigidMotion result;
    result.rotation = rotation * other.rotation;
    result.translation = rotation * other.translation + translation;
    return result;
  }
  /// Rotation angle in radians, in [0, pi].
  [[nodiscard]] double angle() const noexcept;
};

/// The planar motion of a camera (x right, y down, z forward) moving on the ground plane, from
/// T_previous_current: forward = t_z, left = -t_x, yaw (to the left) from the current optical axis
/// (r13, r33) seen in the previous camera frame (lcv::det::atan2: the same on every target).
[[nodiscard]] SE2 planar_motion(const RigidMotion& motion) noexcept;

/// The rectified stereo camera (both images share it; the right camera sits at +baseline on x).
struct StereoCameraModel {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  double focal = 0.0;  ///< pixels
  double center_x = 0.0;
  double center_y = 0.0;
  double baseline = 0.0;  ///< metres
};

/// How the stereo match's sub-pixel offset is read from the SAD costs (subpixel_fit below).
enum class SubpixelFit : std::uint8_t { kParabola, kEquiangular };

struct StereoOdometryOptions {
  OrbOptions features;
  /// Stereo matches: |row difference| <= row_tolerance px, disparity in [min, max] px. The
  /// minimum only keeps the depth finite (f b / 0.05 px = 1200 m for the Bumblebee2): far points
  /// fix the rotation, and a cut at 1 px dropped the far points whose measured disparity was low
  /// and kept those whose was high, so far points came out too near and the speed too low
  /// (docs/vision.md, "Far points").
  float row_tolerance = 2.0F;
  float min_disparity = 0.05F;
  float max_disparity = 160.0F;
  /// Stereo matching: ratio and largest Hamming distance (a row band has few candidates, so the
  /// ratio can be loose).
  float stereo_ratio = 0.9F;
  std::uint32_t stereo_max_distance = 64;
  /// Sub-pixel disparity: SAD of a (2 r + 1)^2 patch over +-subpixel_search px of the feature
  /// match and a parabola through the minimum (subpixel_radius 0 = off: the keypoints'
  /// disparity). Keypoint positions are whole pixels of their pyramid level, and at a 12 cm
  /// baseline a far point has a few pixels of disparity: rounding alone made depth, and so the
  /// speed, biased (measured on the simulated campus: -6.4 % speed without, docs/vision.md).
  /// The search spans the keypoints' rounding: a level-l keypoint is a whole pixel of that level
  /// (1.2^l px), so two of them can be 4 px off at level 7; +-2 px left the refinement at the
  /// end of its range (no refinement) for many of them.
  /// The patch is 17x17 (radius 8): on the simulated campus the facade disparity error fell
  /// from 0.36 to 0.25 px RMS against a 7x7 patch and the drift from 0.79 % to 0.46 % (its images
  /// are point-sampled, which rewards a large patch; a real camera's optics blur, and may do as
  /// well with less: docs/vision.md "Far points").
  std::uint32_t subpixel_radius = 8;
  std::uint32_t subpixel_search = 4;  ///< [1, 16]
  /// The curve through the smallest SAD cost and its two neighbours. kParabola (the default);
  /// kEquiangular: two lines of opposite slopes (M. Shimizu, M. Okutomi, "Precise sub-pixel
  /// estimation on area-based matching", ICCV 2001: SAD grows linearly with a small shift, SSD
  /// quadratically, so the parabola on SAD pulls the estimate towards whole pixels). On the
  /// simulated campus the equiangular fit lowers the facade disparity error (0.21 -> 0.19 px RMS)
  /// and the drift, but not the final map on two of three routes: not the default
  /// (docs/vision.md "Far points", the sub-pixel fit).
  SubpixelFit subpixel_fit = SubpixelFit::kParabola;
  /// Temporal matching (HammingMatcher).
  HammingMatchOptions temporal_matching = {0.8F, 64, true};
  /// Largest image displacement of a feature between consecutive frames, pixels.
  float max_displacement = 150.0F;
  std::uint32_t ransac_iterations = 100;
  std::uint32_t sample_iterations = 8;
  std::uint32_t refinement_iterations = 10;
  /// Reprojection error of an inlier, pixels (libviso2's default is 2).
  double inlier_threshold = 2.0;
  /// Validity: fewest inliers, largest translation (m) and rotation (rad) per frame.
  std::uint32_t min_inliers = 20;
  double max_translation = 0.5;
  double max_rotation = 0.35;
  std::uint64_t seed = 0x6c63762d766f0001ULL;
};

enum class OdometryStatus : std::uint8_t {
  kValid,               ///< motion estimated and plausible
  kFirstFrame,          ///< no previous frame yet (motion = identity)
  kInvalidImage,        ///< wrong image size or type, or feature extraction failed
  kTooFewStereoPoints,  ///< previous frame had fewer than min_inliers triangulated points
  kTooFewMatches,       ///< fewer than min_inliers temporal matches
  kTooFewInliers,       ///< RANSAC found fewer than min_inliers inliers
  kImplausibleMotion,   ///< translation or rotation above the bounds
};

/// Short lower-case name of a status, e.g. "too few inliers".
const char* odometry_status_name(OdometryStatus status) noexcept;

struct OdometryResult {
  /// T_previous_current (see the header comment); the fallback when !valid.
  RigidMotion motion;
  bool valid = false;
  bool fallback_used = false;
  OdometryStatus status = OdometryStatus::kFirstFrame;
  std::uint32_t left_features = 0;
  std::uint32_t right_features = 0;
  /// Work of the feature extraction (worst-case counters, lcv/pipeline/work_counters.hpp): ORB's
  /// candidates per image (<= OrbExtractor::candidate_capacity()) and the grid cells that reached
  /// their quota (<= grid_columns * grid_rows).
  std::uint32_t left_candidates = 0;
  std::uint32_t right_candidates = 0;
  std::uint32_t left_full_cells = 0;
  std::uint32_t right_full_cells = 0;
  std::uint32_t stereo_matches = 0;
  std::uint32_t temporal_matches = 0;
  std::uint32_t inliers = 0;
  /// Root mean square reprojection error of the inliers, pixels.
  double inlier_rms_error = 0.0;
};

/// One stereo match of the current frame (for tests and tools).
struct StereoMatch {
  std::uint32_t left = 0;
  std::uint32_t right = 0;
  float left_x = 0, left_y = 0, right_x = 0, right_y = 0;
};

class StereoOdometry {
 public:
  StereoOdometry() noexcept;
  ~StereoOdometry();
  StereoOdometry(const StereoOdometry&) = delete;
  StereoOdometry& operator=(const StereoOdometry&) = delete;

  [[nodiscard]] Status init(const StereoCameraModel& camera, const StereoOdometryOptions& options);

  /// Processes the next rectified stereo frame. See the contract above.
  OdometryResult process(const cv::Mat& left, const cv::Mat& right) noexcept;

  /// Forgets the previous frame (the next one is a first frame).
  void reset() noexcept;

  /// Left-image features of the last frame whose features were extracted (place recognition and
  /// the frame store reuse them: one ORB extraction per image). Empty before the first frame, after
  /// reset() and after a frame whose images were rejected (kInvalidImage).
  [[nodiscard]] FrameFeatures left_features() const noexcept;

  /// The stereo points (left camera frame, metres) of left_features(): writes min(count,
  /// capacity) points, NaN where a feature has no stereo match. Returns the count written.
  std::uint32_t left_points(Eigen::Vector3f* points, std::uint32_t capacity) const noexcept;

  /// Stereo matches of the last processed frame.
  [[nodiscard]] const StereoMatch* stereo_matches() const noexcept;
  [[nodiscard]] std::uint32_t stereo_match_count() const noexcept;

  [[nodiscard]] const StereoOdometryOptions& options() const noexcept { return options_; }

 private:
  struct Frame;
  struct Workspace;
  void match_stereo(Frame& frame, const cv::Mat& left, const cv::Mat& right) noexcept;
  OdometryResult estimate(const Frame& previous, Frame& current) noexcept;

  StereoCameraModel camera_;
  StereoOdometryOptions options_;
  OrbExtractor extractor_;
  HammingMatcher temporal_matcher_;
  std::unique_ptr<Frame> frames_[2];
  std::unique_ptr<Workspace> workspace_;
  int current_ = 0;
  bool has_previous_ = false;
  std::uint64_t frame_count_ = 0;
  RigidMotion last_valid_motion_;
};

}  // namespace lcv

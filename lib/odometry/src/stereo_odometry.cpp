#include "lcv/odometry/stereo_odometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "lcv/core/det_math.hpp"
#include "lcv/core/random.hpp"
#include "lcv/geometry/so3.hpp"

namespace lcv {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Points closer than this (metres) are not projected (behind or at the camera).
constexpr double kMinimumDepth = 0.05;
constexpr std::uint32_t kSampleSize = 3;
constexpr float kNoRightMatch = -1.0F;
constexpr std::uint32_t kMaxSubpixelSearch = 16;

// Sub-pixel disparity of the left pixel (x, y) around the integer disparity `initial`: the sum of
// absolute differences of the (2 radius + 1)^2 patch at (x, y) in the left image against the right
// image at disparities initial - search .. initial + search, and a parabola (or two lines of
// opposite slopes: `fit`) through the smallest cost and its two neighbours (offset clamped to
// half a pixel). Returns `fallback` when a patch
// leaves an image or the minimum lies at the end of the search range.
// O((2 search + 1) (2 radius + 1)^2), no allocation.
double refine_disparity(const cv::Mat& left, const cv::Mat& right, long x, long y, long initial,
                        long radius, long search, SubpixelFit fit, double fallback) noexcept {
  const long width = left.cols;
  const long height = left.rows;
  if (y - radius < 0 || y + radius >= height || x - radius < 0 || x + radius >= width ||
      x - initial - search - radius < 0 || x - initial + search + radius >= width) {
    return fallback;
  }
  long costs[2 * kMaxSubpixelSearch + 1];
  const long side = 2 * radius + 1;
  for (long k = -search; k <= search; ++k) {
    const long shift = initial + k;
    long cost = 0;
    for (long dy = -radius; dy <= radius; ++dy) {
      const std::uint8_t* l = left.ptr<std::uint8_t>(static_cast<int>(y + dy)) + (x - radius);
      const std::uint8_t* r =
          right.ptr<std::uint8_t>(static_cast<int>(y + dy)) + (x - shift - radius);
      // Bytes to int and an int sum: the form GCC turns into psadbw / uabal.
      int row = 0;
      for (long dx = 0; dx < side; ++dx) {
        row += std::abs(static_cast<int>(l[dx]) - static_cast<int>(r[dx]));
      }
      cost += row;
    }
    costs[k + search] = cost;
  }
  long best = 0;
  for (long k = 1; k <= 2 * search; ++k) {
    if (costs[k] < costs[best]) {
      best = k;
    }
  }
  if (best == 0 || best == 2 * search) {
    return fallback;
  }
  const auto before = static_cast<double>(costs[best - 1]);
  const auto at = static_cast<double>(costs[best]);
  const auto after = static_cast<double>(costs[best + 1]);
  double offset = 0.0;
  if (fit == SubpixelFit::kEquiangular) {
    // The steeper side's slope is the slope of both lines.
    const double rise = std::max(before, after) - at;
    offset = rise > 0.0 ? 0.5 * (before - after) / rise : 0.0;
  } else {
    const double curvature = before - 2.0 * at + after;
    offset = curvature > 0.0 ? 0.5 * (before - after) / curvature : 0.0;
  }
  offset = std::clamp(offset, -0.5, 0.5);
  return static_cast<double>(initial + best - search) + offset;
}

// The exponential map of so(3) (Rodrigues' formula).
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& omega) noexcept {
  const double angle = omega.norm();
  if (angle < 1e-12) {
    return Eigen::Matrix3d::Identity();
  }
  return so3_matrix_from_axis_angle(angle, omega / angle);
}

}  // namespace

double RigidMotion::angle() const noexcept {
  const double cosine = std::clamp((rotation.trace() - 1.0) * 0.5, -1.0, 1.0);
  return det::acos(cosine);
}

SE2 planar_motion(const RigidMotion& motion) noexcept {
  const Eigen::Matrix3d& r = motion.rotation;
  return SE2(motion.translation.z(), -motion.translation.x(), det::atan2(-r(0, 2), r(2, 2)));
}

const char* odometry_status_name(OdometryStatus status) noexcept {
  switch (status) {
    case OdometryStatus::kValid:
      return "valid";
    case OdometryStatus::kFirstFrame:
      return "first frame";
    case OdometryStatus::kInvalidImage:
      return "invalid image";
    case OdometryStatus::kTooFewStereoPoints:
      return "too few stereo points";
    case OdometryStatus::kTooFewMatches:
      return "too few temporal matches";
    case OdometryStatus::kTooFewInliers:
      return "too few inliers";
    case OdometryStatus::kImplausibleMotion:
      return "implausible motion";
  }
  return "unknown";
}

// The features of one stereo frame and, for each left feature, its right match and 3D point.
struct StereoOdometry::Frame {
  FeatureSet left;
  FeatureSet right;
  std::unique_ptr<float[]> right_x;           // per left feature, kNoRightMatch when none
  std::unique_ptr<Eigen::Vector3d[]> points;  // per left feature (valid when right_x >= 0)
  // The triangulated features, compacted (for temporal matching).
  std::unique_ptr<Descriptor256[]> landmark_descriptors;
  std::unique_ptr<std::uint32_t[]> landmark_feature;  // left feature index of each landmark
  std::uint32_t landmark_count = 0;
  std::unique_ptr<StereoMatch[]> stereo;
  std::uint32_t stereo_count = 0;
};

// Correspondences of the current estimate and the RANSAC/Gauss-Newton work arrays.
struct StereoOdometry::Workspace {
  std::unique_ptr<std::uint32_t[]> row_start;   // per image row + 1: first index in row_order
  std::unique_ptr<std::uint32_t[]> row_order;   // right features sorted by row
  std::unique_ptr<std::uint32_t[]> row_fill;    // counting-sort cursor per row
  std::unique_ptr<DescriptorMatch[]> temporal;  // temporal matches
  std::unique_ptr<Eigen::Vector3d[]> previous_points;
  std::unique_ptr<float[]> observed_left_x, observed_left_y, observed_right_x;
  std::unique_ptr<std::uint32_t[]> permutation;
  std::unique_ptr<std::uint8_t[]> inlier, best_inlier;
  std::uint32_t count = 0;
};

StereoOdometry::StereoOdometry() noexcept = default;
StereoOdometry::~StereoOdometry() = default;

Status StereoOdometry::init(const StereoCameraModel& camera, const StereoOdometryOptions& options) {
  if (camera.width < 64 || camera.height < 64 || !(camera.focal > 0.0) ||
      !(camera.baseline > 0.0)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoOdometry: camera %ux%u, focal %g px, baseline %g m: need at least "
                         "64x64 pixels and positive focal length and baseline",
                         camera.width, camera.height, camera.focal, camera.baseline);
  }
  if (!(options.min_disparity > 0.0F) || !(options.max_disparity > options.min_disparity) ||
      !(options.row_tolerance >= 0.0F)) {
    return Status::error(StatusCode::kOutOfRange,
                         "StereoOdometry: disparity range [%g, %g] or row tolerance %g invalid",
                         static_cast<double>(options.min_disparity),
                         static_cast<double>(options.max_disparity),
                         static_cast<double>(options.row_tolerance));
  }
  if (options.subpixel_search < 1 || options.subpixel_search > kMaxSubpixelSearch) {
    return Status::error(StatusCode::kOutOfRange,
                         "StereoOdometry: subpixel_search %u must be in [1, %u]",
                         options.subpixel_search, kMaxSubpixelSearch);
  }
  if (options.ransac_iterations == 0 || options.min_inliers < kSampleSize ||
      !(options.inlier_threshold > 0.0)) {
    return Status::error(StatusCode::kOutOfRange,
                         "StereoOdometry: ransac_iterations must be >= 1, min_inliers >= 3 and "
                         "inlier_threshold > 0");
  }
  // The own extractor sizes its pyramid for the camera's images.
  OrbOptions features = options.features;
  features.max_image_width = std::max(features.max_image_width, camera.width);
  features.max_image_height = std::max(features.max_image_height, camera.height);
  LCV_RETURN_IF_ERROR(extractor_.init(features));
  const std::uint32_t capacity = options.features.max_features;
  LCV_RETURN_IF_ERROR(temporal_matcher_.init(capacity, options.temporal_matching));
  for (auto& frame : frames_) {
    frame.reset(new (std::nothrow) Frame);
    if (!frame) {
      return Status::error(StatusCode::kCapacityExceeded, "StereoOdometry: cannot allocate");
    }
    LCV_RETURN_IF_ERROR(frame->left.init(capacity));
    LCV_RETURN_IF_ERROR(frame->right.init(capacity));
    frame->right_x.reset(new (std::nothrow) float[capacity]);
    frame->points.reset(new (std::nothrow) Eigen::Vector3d[capacity]);
    frame->landmark_descriptors.reset(new (std::nothrow) Descriptor256[capacity]);
    frame->landmark_feature.reset(new (std::nothrow) std::uint32_t[capacity]);
    frame->stereo.reset(new (std::nothrow) StereoMatch[capacity]);
    if (!frame->right_x || !frame->points || !frame->landmark_descriptors ||
        !frame->landmark_feature || !frame->stereo) {
      return Status::error(StatusCode::kCapacityExceeded, "StereoOdometry: cannot allocate");
    }
  }
  workspace_.reset(new (std::nothrow) Workspace);
  if (!workspace_) {
    return Status::error(StatusCode::kCapacityExceeded, "StereoOdometry: cannot allocate");
  }
  Workspace& w = *workspace_;
  w.row_start.reset(new (std::nothrow) std::uint32_t[camera.height + 1U]);
  w.row_fill.reset(new (std::nothrow) std::uint32_t[camera.height]);
  w.row_order.reset(new (std::nothrow) std::uint32_t[capacity]);
  w.temporal.reset(new (std::nothrow) DescriptorMatch[capacity]);
  w.previous_points.reset(new (std::nothrow) Eigen::Vector3d[capacity]);
  w.observed_left_x.reset(new (std::nothrow) float[capacity]);
  w.observed_left_y.reset(new (std::nothrow) float[capacity]);
  w.observed_right_x.reset(new (std::nothrow) float[capacity]);
  w.permutation.reset(new (std::nothrow) std::uint32_t[capacity]);
  w.inlier.reset(new (std::nothrow) std::uint8_t[capacity]);
  w.best_inlier.reset(new (std::nothrow) std::uint8_t[capacity]);
  if (!w.row_start || !w.row_fill || !w.row_order || !w.temporal || !w.previous_points ||
      !w.observed_left_x || !w.observed_left_y || !w.observed_right_x || !w.permutation ||
      !w.inlier || !w.best_inlier) {
    return Status::error(StatusCode::kCapacityExceeded, "StereoOdometry: cannot allocate");
  }
  camera_ = camera;
  options_ = options;
  reset();
  return Status();
}

void StereoOdometry::reset() noexcept {
  has_previous_ = false;
  frame_count_ = 0;
  last_valid_motion_ = RigidMotion{};
}

FrameFeatures StereoOdometry::left_features() const noexcept {
  return frames_[current_] && has_previous_ ? frames_[current_]->left.view() : FrameFeatures{};
}

std::uint32_t StereoOdometry::left_points(Eigen::Vector3f* points,
                                          std::uint32_t capacity) const noexcept {
  if (!frames_[current_] || !has_previous_) {
    return 0;
  }
  const Frame& frame = *frames_[current_];
  const std::uint32_t count = std::min(frame.left.count(), capacity);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t i = 0; i < count; ++i) {
    points[i] =
        frame.right_x[i] >= 0.0F ? frame.points[i].cast<float>() : Eigen::Vector3f(nan, nan, nan);
  }
  return count;
}

const StereoMatch* StereoOdometry::stereo_matches() const noexcept {
  return frames_[current_] ? frames_[current_]->stereo.get() : nullptr;
}
std::uint32_t StereoOdometry::stereo_match_count() const noexcept {
  return frames_[current_] ? frames_[current_]->stereo_count : 0U;
}

void StereoOdometry::match_stereo(Frame& frame, const cv::Mat& left_image,
                                  const cv::Mat& right_image) noexcept {
  Workspace& w = *workspace_;
  const std::uint32_t height = camera_.height;
  const Keypoint* right_points = frame.right.keypoints();
  const std::uint32_t right_count = frame.right.count();
  // Counting sort of the right features by (rounded) row.
  std::fill(w.row_start.get(), w.row_start.get() + height + 1U, 0U);
  auto row_of = [height](float y) {
    const long row = std::lround(static_cast<double>(y));
    return static_cast<std::uint32_t>(std::clamp<long>(row, 0, static_cast<long>(height) - 1));
  };
  for (std::uint32_t j = 0; j < right_count; ++j) {
    ++w.row_start[row_of(right_points[j].y) + 1U];
  }
  for (std::uint32_t row = 0; row < height; ++row) {
    w.row_start[row + 1U] += w.row_start[row];
    w.row_fill[row] = w.row_start[row];
  }
  for (std::uint32_t j = 0; j < right_count; ++j) {
    w.row_order[w.row_fill[row_of(right_points[j].y)]++] = j;
  }

  const Keypoint* left_points = frame.left.keypoints();
  const Descriptor256* left_descriptors = frame.left.descriptors();
  const Descriptor256* right_descriptors = frame.right.descriptors();
  const auto band = static_cast<long>(std::ceil(static_cast<double>(options_.row_tolerance)));
  frame.landmark_count = 0;
  frame.stereo_count = 0;
  // With sub-pixel refinement a far point's keypoints may be 0 px apart (a keypoint of pyramid
  // level l is a whole pixel of that level, 1.2^l px here); the refined disparity decides.
  const float keypoint_min = options_.subpixel_radius > 0 ? 0.0F : options_.min_disparity;
  for (std::uint32_t i = 0; i < frame.left.count(); ++i) {
    frame.right_x[i] = kNoRightMatch;
    const Keypoint& left = left_points[i];
    const auto center_row = static_cast<long>(row_of(left.y));
    const long first_row = std::max<long>(0, center_row - band);
    const long last_row = std::min<long>(static_cast<long>(height) - 1, center_row + band);
    std::uint32_t best = std::numeric_limits<std::uint32_t>::max();
    std::uint32_t second = best;
    std::uint32_t best_index = 0;
    const std::uint32_t band_begin = w.row_start[static_cast<std::size_t>(first_row)];
    const std::uint32_t band_end = w.row_start[static_cast<std::size_t>(last_row) + 1U];
    for (std::uint32_t k = band_begin; k < band_end; ++k) {
      const std::uint32_t j = w.row_order[k];
      const Keypoint& right = right_points[j];
      const float disparity = left.x - right.x;
      if (std::fabs(right.y - left.y) > options_.row_tolerance || disparity < keypoint_min ||
          disparity > options_.max_disparity) {
        continue;
      }
      const std::uint32_t distance = hamming_distance(left_descriptors[i], right_descriptors[j]);
      if (distance < best) {
        second = best;
        best = distance;
        best_index = j;
      } else if (distance < second) {
        second = distance;
      }
    }
    if (best > options_.stereo_max_distance) {
      continue;
    }
    if (second != std::numeric_limits<std::uint32_t>::max() &&
        !(static_cast<float>(best) < options_.stereo_ratio * static_cast<float>(second))) {
      continue;
    }
    const Keypoint& right = right_points[best_index];
    double disparity = static_cast<double>(left.x - right.x);
    if (options_.subpixel_radius > 0) {
      disparity = refine_disparity(
          left_image, right_image, std::lround(static_cast<double>(left.x)),
          std::lround(static_cast<double>(left.y)), std::lround(disparity),
          static_cast<long>(options_.subpixel_radius), static_cast<long>(options_.subpixel_search),
          options_.subpixel_fit, disparity);
      if (disparity < static_cast<double>(options_.min_disparity)) {
        continue;
      }
    }
    const double depth = camera_.focal * camera_.baseline / disparity;
    frame.right_x[i] = static_cast<float>(static_cast<double>(left.x) - disparity);
    frame.points[i] = Eigen::Vector3d(
        (static_cast<double>(left.x) - camera_.center_x) * depth / camera_.focal,
        (static_cast<double>(left.y) - camera_.center_y) * depth / camera_.focal, depth);
    frame.landmark_descriptors[frame.landmark_count] = left_descriptors[i];
    frame.landmark_feature[frame.landmark_count] = i;
    ++frame.landmark_count;
    frame.stereo[frame.stereo_count++] =
        StereoMatch{i, best_index, left.x, left.y, right.x, right.y};
  }
}

namespace {

// Gauss-Newton on the stereo reprojection error of the correspondences `indices` (or all `count`
// when indices is null), starting from and updating (rotation, translation).
struct ReprojectionProblem {
  const Eigen::Vector3d* points;
  const float* left_x;
  const float* left_y;
  const float* right_x;
  double focal, center_x, center_y, baseline;

  // Squared reprojection error (max of the left 2D error and the right horizontal error).
  [[nodiscard]] double error_squared(const RigidMotion& motion, std::uint32_t i) const noexcept {
    const Eigen::Vector3d p = motion.rotation * points[i] + motion.translation;
    if (p.z() < kMinimumDepth) {
      return std::numeric_limits<double>::infinity();
    }
    const double inverse_depth = 1.0 / p.z();
    const double du = focal * p.x() * inverse_depth + center_x - static_cast<double>(left_x[i]);
    const double dv = focal * p.y() * inverse_depth + center_y - static_cast<double>(left_y[i]);
    double error = du * du + dv * dv;
    if (right_x[i] >= 0.0F) {
      const double dr =
          focal * (p.x() - baseline) * inverse_depth + center_x - static_cast<double>(right_x[i]);
      error = std::max(error, dr * dr);
    }
    return error;
  }

  // One Gauss-Newton step over the selected correspondences; false when the system is singular.
  bool step(RigidMotion* motion, const std::uint32_t* indices, std::uint32_t count,
            const std::uint8_t* mask) const noexcept {
    Matrix6d normal = Matrix6d::Zero();
    Vector6d gradient = Vector6d::Zero();
    std::uint32_t used = 0;
    for (std::uint32_t k = 0; k < count; ++k) {
      const std::uint32_t i = indices != nullptr ? indices[k] : k;
      if (mask != nullptr && mask[i] == 0) {
        continue;
      }
      const Eigen::Vector3d p = motion->rotation * points[i] + motion->translation;
      if (p.z() < kMinimumDepth) {
        continue;
      }
      ++used;
      const double inverse_depth = 1.0 / p.z();
      const double inverse_depth2 = inverse_depth * inverse_depth;
      // d p / d (omega, t) = [ -[p]x  I ].
      Eigen::Matrix<double, 3, 6> point_jacobian;
      point_jacobian << 0, p.z(), -p.y(), 1, 0, 0,  //
          -p.z(), 0, p.x(), 0, 1, 0,                //
          p.y(), -p.x(), 0, 0, 0, 1;
      Eigen::Matrix<double, 1, 3> du, dv;
      du << focal * inverse_depth, 0, -focal * p.x() * inverse_depth2;
      dv << 0, focal * inverse_depth, -focal * p.y() * inverse_depth2;
      const Eigen::Matrix<double, 1, 6> ju = du * point_jacobian;
      const Eigen::Matrix<double, 1, 6> jv = dv * point_jacobian;
      const double ru = focal * p.x() * inverse_depth + center_x - static_cast<double>(left_x[i]);
      const double rv = focal * p.y() * inverse_depth + center_y - static_cast<double>(left_y[i]);
      normal.noalias() += ju.transpose() * ju + jv.transpose() * jv;
      gradient.noalias() += ju.transpose() * ru + jv.transpose() * rv;
      if (right_x[i] >= 0.0F) {
        Eigen::Matrix<double, 1, 3> dr;
        dr << focal * inverse_depth, 0, -focal * (p.x() - baseline) * inverse_depth2;
        const Eigen::Matrix<double, 1, 6> jr = dr * point_jacobian;
        const double rr =
            focal * (p.x() - baseline) * inverse_depth + center_x - static_cast<double>(right_x[i]);
        normal.noalias() += jr.transpose() * jr;
        gradient.noalias() += jr.transpose() * rr;
      }
    }
    if (used < kSampleSize) {
      return false;
    }
    const Eigen::LDLT<Matrix6d> solver(normal);
    if (solver.info() != Eigen::Success) {
      return false;
    }
    const Vector6d delta = solver.solve(-gradient);
    if (!delta.allFinite()) {
      return false;
    }
    const Eigen::Matrix3d increment = exp_so3(delta.head<3>());
    motion->rotation = increment * motion->rotation;
    motion->translation = increment * motion->translation + delta.tail<3>();
    return true;
  }
};

}  // namespace

OdometryResult StereoOdometry::estimate(const Frame& previous, Frame& current) noexcept {
  OdometryResult result;
  Workspace& w = *workspace_;
  if (previous.landmark_count < options_.min_inliers) {
    result.status = OdometryStatus::kTooFewStereoPoints;
    return result;
  }
  // Temporal matches: current left features against the previous frame's landmarks.
  const std::uint32_t match_count = temporal_matcher_.match(
      current.left.descriptors(), current.left.count(), previous.landmark_descriptors.get(),
      previous.landmark_count, w.temporal.get());
  const float max_displacement_squared = options_.max_displacement * options_.max_displacement;
  w.count = 0;
  for (std::uint32_t k = 0; k < match_count; ++k) {
    const Keypoint& now = current.left.keypoints()[w.temporal[k].first];
    const std::uint32_t previous_feature = previous.landmark_feature[w.temporal[k].second];
    const Keypoint& before = previous.left.keypoints()[previous_feature];
    const float dx = now.x - before.x;
    const float dy = now.y - before.y;
    if (dx * dx + dy * dy > max_displacement_squared) {
      continue;
    }
    const std::uint32_t n = w.count++;
    w.previous_points[n] = previous.points[previous_feature];
    w.observed_left_x[n] = now.x;
    w.observed_left_y[n] = now.y;
    w.observed_right_x[n] = current.right_x[w.temporal[k].first];
  }
  result.temporal_matches = w.count;
  if (w.count < options_.min_inliers) {
    result.status = OdometryStatus::kTooFewMatches;
    return result;
  }

  const ReprojectionProblem problem{w.previous_points.get(), w.observed_left_x.get(),
                                    w.observed_left_y.get(), w.observed_right_x.get(),
                                    camera_.focal,           camera_.center_x,
                                    camera_.center_y,        camera_.baseline};
  const double threshold_squared = options_.inlier_threshold * options_.inlier_threshold;
  Pcg32 generator(options_.seed ^ frame_count_, 0x766f);
  for (std::uint32_t i = 0; i < w.count; ++i) {
    w.permutation[i] = i;
  }
  RigidMotion best;
  std::uint32_t best_inliers = 0;
  for (std::uint32_t iteration = 0; iteration < options_.ransac_iterations; ++iteration) {
    for (std::uint32_t k = 0; k < kSampleSize; ++k) {
      const std::uint32_t pick = k + generator.uniform_below(w.count - k);
      std::swap(w.permutation[k], w.permutation[pick]);
    }
    RigidMotion hypothesis;
    bool solved = true;
    for (std::uint32_t step = 0; step < options_.sample_iterations && solved; ++step) {
      solved = problem.step(&hypothesis, w.permutation.get(), kSampleSize, nullptr);
    }
    if (!solved) {
      continue;
    }
    std::uint32_t inliers = 0;
    for (std::uint32_t i = 0; i < w.count; ++i) {
      const bool is_inlier = problem.error_squared(hypothesis, i) < threshold_squared;
      w.inlier[i] = is_inlier ? 1U : 0U;
      inliers += is_inlier ? 1U : 0U;
    }
    if (inliers > best_inliers) {
      best_inliers = inliers;
      best = hypothesis;
      std::copy(w.inlier.get(), w.inlier.get() + w.count, w.best_inlier.get());
    }
  }
  if (best_inliers < options_.min_inliers) {
    result.inliers = best_inliers;
    result.status = OdometryStatus::kTooFewInliers;
    return result;
  }
  // Refinement on all inliers, then the inliers of the refined motion.
  RigidMotion refined = best;
  for (std::uint32_t step = 0; step < options_.refinement_iterations; ++step) {
    if (!problem.step(&refined, nullptr, w.count, w.best_inlier.get())) {
      break;
    }
  }
  std::uint32_t inliers = 0;
  double squared_sum = 0.0;
  for (std::uint32_t i = 0; i < w.count; ++i) {
    const double error = problem.error_squared(refined, i);
    if (error < threshold_squared) {
      ++inliers;
      squared_sum += error;
    }
  }
  if (inliers < best_inliers) {
    refined = best;  // refinement diverged: keep the RANSAC motion
    inliers = 0;
    squared_sum = 0.0;
    for (std::uint32_t i = 0; i < w.count; ++i) {
      const double error = problem.error_squared(refined, i);
      if (error < threshold_squared) {
        ++inliers;
        squared_sum += error;
      }
    }
  }
  result.inliers = inliers;
  result.inlier_rms_error =
      inliers > 0 ? std::sqrt(squared_sum / static_cast<double>(inliers)) : 0.0;
  // (R, t) maps previous-frame points into the current frame; the camera motion is its inverse.
  result.motion = refined.inverse();
  if (inliers < options_.min_inliers) {
    result.status = OdometryStatus::kTooFewInliers;
    return result;
  }
  if (result.motion.translation.norm() > options_.max_translation ||
      result.motion.angle() > options_.max_rotation) {
    result.status = OdometryStatus::kImplausibleMotion;
    return result;
  }
  result.status = OdometryStatus::kValid;
  result.valid = true;
  return result;
}

OdometryResult StereoOdometry::process(const cv::Mat& left, const cv::Mat& right) noexcept {
  OdometryResult result;
  if (!workspace_) {
    result.status = OdometryStatus::kInvalidImage;
    return result;
  }
  const int next = 1 - current_;
  Frame& frame = *frames_[next];
  const bool sizes_ok = left.cols == static_cast<int>(camera_.width) &&
                        left.rows == static_cast<int>(camera_.height) &&
                        right.size() == left.size();
  const bool left_ok = sizes_ok && extractor_.extract(left, &frame.left).ok();
  const std::uint32_t left_candidates = extractor_.last_candidate_count();
  const std::uint32_t left_full_cells = extractor_.last_full_cell_count();
  if (!left_ok || !extractor_.extract(right, &frame.right).ok()) {
    result.status = OdometryStatus::kInvalidImage;
    result.motion = last_valid_motion_;
    result.fallback_used = true;
    has_previous_ = false;
    return result;
  }
  match_stereo(frame, left, right);
  if (has_previous_) {
    result = estimate(*frames_[current_], frame);
  } else {
    result.status = OdometryStatus::kFirstFrame;
  }
  result.left_features = frame.left.count();
  result.right_features = frame.right.count();
  result.left_candidates = left_candidates;
  result.right_candidates = extractor_.last_candidate_count();
  result.left_full_cells = left_full_cells;
  result.right_full_cells = extractor_.last_full_cell_count();
  result.stereo_matches = frame.stereo_count;
  if (result.valid) {
    last_valid_motion_ = result.motion;
  } else if (result.status != OdometryStatus::kFirstFrame) {
    result.motion = last_valid_motion_;
    result.fallback_used = true;
  }
  current_ = next;
  has_previous_ = true;
  ++frame_count_;
  return result;
}

}  // namespace lcv

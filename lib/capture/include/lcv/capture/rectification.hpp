// Stereo rectification: maps computed once with calib3d (cv::stereoRectify, Bouguet's method, and
// cv::initUndistortRectifyMap; G. Bradski, A. Kaehler, "Learning OpenCV", ch. 12), applied per
// frame by lcv's own fixed-point lookup-table remap (imgproc's cv::remap is off-limits).
//
// RemapTable
// - init() converts a floating-point map (source x, y per output pixel) into one 8-byte entry per
//   output pixel: the offset of the top-left source pixel and two 7-bit bilinear weights
//   (kFractionBits). Memory: 8 bytes per output pixel (752x480: 2.9 MB per camera).
// - apply() never allocates: out(u, v) = bilinear interpolation of the four source pixels with
//   integer arithmetic, rounded; |error| <= 1 grey level against exact bilinear interpolation at
//   the map position quantised to 1/128 pixel. Output pixels whose source lies outside the image
//   get 0. Cost: O(output pixels), about 10 integer operations each.
// StereoRectifier
// - init() (allocates: the two tables, OpenCV temporaries) rectifies with alpha = 0 (only valid
//   pixels, OpenCV's default cropping) and CALIB_ZERO_DISPARITY (equal principal points), so that
//   the rectified cameras share focal length, principal point and image rows; baseline() is the
//   distance between them.
// - rectify() never allocates; the output images must be preallocated (allocate_output()).
// - Preconditions: CV_8UC1 images of the calibrated size.
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lcv/capture/calibration.hpp"
#include "lcv/core/status.hpp"

namespace lcv {

class RemapTable {
 public:
  static constexpr int kFractionBits = 7;
  static constexpr int kFractionOne = 1 << kFractionBits;

  /// `map_x`, `map_y`: CV_32FC1 of the output size, source coordinates in pixels (OpenCV
  /// convention: pixel centres at integers). Source images are source_width x source_height.
  [[nodiscard]] Status init(const cv::Mat& map_x, const cv::Mat& map_y, int source_width,
                            int source_height);

  /// Resamples `source` (CV_8UC1, the source size) into `output` (CV_8UC1, the output size).
  [[nodiscard]] Status apply(const cv::Mat& source, cv::Mat& output) const noexcept;

  [[nodiscard]] int output_width() const noexcept { return output_width_; }
  [[nodiscard]] int output_height() const noexcept { return output_height_; }
  [[nodiscard]] std::size_t storage_bytes() const noexcept {
    return static_cast<std::size_t>(output_width_) * static_cast<std::size_t>(output_height_) *
           sizeof(Entry);
  }

 private:
  struct Entry {
    std::int32_t
        offset;  ///< index of the top-left source pixel (row * width + column); -1: outside
    std::uint8_t weight_x;
    std::uint8_t weight_y;
    std::uint16_t padding;
  };
  std::unique_ptr<Entry[]> entries_;
  int output_width_ = 0;
  int output_height_ = 0;
  int source_width_ = 0;
  int source_height_ = 0;
};

/// The rectified stereo camera: both cameras have this pinhole model, the right one is shifted by
/// `baseline` metres along the x axis of the rectified left camera.
struct RectifiedStereoCamera {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  double focal = 0.0;  ///< pixels (fx = fy)
  double center_x = 0.0;
  double center_y = 0.0;
  double baseline = 0.0;  ///< metres, > 0
  /// Rotation from the original left camera frame to the rectified left camera frame.
  Eigen::Matrix3d rectified_from_left = Eigen::Matrix3d::Identity();
};

class StereoRectifier {
 public:
  [[nodiscard]] Status init(const StereoCalibration& calibration);

  /// Rectifies a stereo pair into preallocated images of camera().width x camera().height.
  [[nodiscard]] Status rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_output,
                               cv::Mat& right_output) const noexcept;

  /// Allocates an output image of the rectified size (init-time helper).
  [[nodiscard]] Status allocate_output(cv::Mat* image) const;

  [[nodiscard]] const RectifiedStereoCamera& camera() const noexcept { return camera_; }
  [[nodiscard]] const RemapTable& left_table() const noexcept { return left_; }
  [[nodiscard]] const RemapTable& right_table() const noexcept { return right_; }
  /// The float maps of init (kept for tests and tools): source x, y of each rectified pixel.
  [[nodiscard]] const cv::Mat& left_map_x() const noexcept { return left_map_x_; }
  [[nodiscard]] const cv::Mat& left_map_y() const noexcept { return left_map_y_; }

 private:
  RemapTable left_;
  RemapTable right_;
  RectifiedStereoCamera camera_;
  cv::Mat left_map_x_, left_map_y_;
};

}  // namespace lcv

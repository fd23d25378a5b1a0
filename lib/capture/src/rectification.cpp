#include "lcv/capture/rectification.hpp"

#include <cmath>
#include <new>

#include <opencv2/calib3d.hpp>

#include "lcv/core/opencv_runtime.hpp"

namespace lcv {

Status RemapTable::init(const cv::Mat& map_x, const cv::Mat& map_y, int source_width,
                        int source_height) {
  if (map_x.type() != CV_32FC1 || map_y.type() != CV_32FC1 || map_x.size() != map_y.size() ||
      map_x.empty()) {
    return Status::error(StatusCode::kInvalidArgument,
                         "RemapTable: maps must be two CV_32FC1 matrices of the same size");
  }
  if (source_width < 2 || source_height < 2) {
    return Status::error(StatusCode::kInvalidArgument,
                         "RemapTable: source %dx%d must be at least 2x2", source_width,
                         source_height);
  }
  const auto count = static_cast<std::size_t>(map_x.cols) * static_cast<std::size_t>(map_x.rows);
  entries_.reset(new (std::nothrow) Entry[count]);
  if (!entries_) {
    return Status::error(StatusCode::kCapacityExceeded, "RemapTable: cannot allocate %zu entries",
                         count);
  }
  output_width_ = map_x.cols;
  output_height_ = map_x.rows;
  source_width_ = source_width;
  source_height_ = source_height;
  const float last_x = static_cast<float>(source_width - 1);
  const float last_y = static_cast<float>(source_height - 1);
  for (int v = 0; v < map_x.rows; ++v) {
    const float* xs = map_x.ptr<float>(v);
    const float* ys = map_y.ptr<float>(v);
    for (int u = 0; u < map_x.cols; ++u) {
      Entry& entry = entries_[static_cast<std::size_t>(v) * static_cast<std::size_t>(map_x.cols) +
                              static_cast<std::size_t>(u)];
      const float x = xs[u];
      const float y = ys[u];
      if (!(x >= 0.0F && y >= 0.0F && x <= last_x && y <= last_y)) {
        entry = Entry{-1, 0, 0, 0};
        continue;
      }
      // Quantise to 1/128 pixel, then split into the top-left pixel and the fraction; the
      // top-left pixel is kept inside [0, size - 2] so that its 2x2 block is in the image.
      const auto fixed_x = static_cast<int>(std::lround(x * static_cast<float>(kFractionOne)));
      const auto fixed_y = static_cast<int>(std::lround(y * static_cast<float>(kFractionOne)));
      int column = fixed_x >> kFractionBits;
      int row = fixed_y >> kFractionBits;
      int weight_x = fixed_x & (kFractionOne - 1);
      int weight_y = fixed_y & (kFractionOne - 1);
      if (column > source_width - 2) {
        column = source_width - 2;
        weight_x = kFractionOne;
      }
      if (row > source_height - 2) {
        row = source_height - 2;
        weight_y = kFractionOne;
      }
      entry = Entry{row * source_width + column, static_cast<std::uint8_t>(weight_x),
                    static_cast<std::uint8_t>(weight_y), 0};
    }
  }
  return Status();
}

Status RemapTable::apply(const cv::Mat& source, cv::Mat& output) const noexcept {
  if (!entries_) {
    return Status::error(StatusCode::kFailedPrecondition, "RemapTable: apply() before init()");
  }
  if (source.type() != CV_8UC1 || source.cols != source_width_ || source.rows != source_height_ ||
      !source.isContinuous()) {
    return Status::error(StatusCode::kInvalidArgument,
                         "RemapTable: source must be a continuous CV_8UC1 %dx%d image (%dx%d type "
                         "%d given)",
                         source_width_, source_height_, source.cols, source.rows, source.type());
  }
  if (output.type() != CV_8UC1 || output.cols != output_width_ || output.rows != output_height_) {
    return Status::error(StatusCode::kInvalidArgument,
                         "RemapTable: output must be a preallocated CV_8UC1 %dx%d image",
                         output_width_, output_height_);
  }
  const std::uint8_t* const pixels = source.ptr<std::uint8_t>(0);
  const auto stride = static_cast<std::size_t>(source_width_);
  constexpr std::uint32_t kRound = 1U << (2 * kFractionBits - 1);
  for (int v = 0; v < output_height_; ++v) {
    std::uint8_t* out = output.ptr<std::uint8_t>(v);
    const Entry* entries =
        entries_.get() + static_cast<std::size_t>(v) * static_cast<std::size_t>(output_width_);
    for (int u = 0; u < output_width_; ++u) {
      const Entry entry = entries[u];
      if (entry.offset < 0) {
        out[u] = 0;
        continue;
      }
      const std::uint8_t* top = pixels + static_cast<std::size_t>(entry.offset);
      const std::uint8_t* bottom = top + stride;
      const std::uint32_t wx = entry.weight_x;
      const std::uint32_t wy = entry.weight_y;
      const std::uint32_t ix = kFractionOne - wx;
      const std::uint32_t iy = kFractionOne - wy;
      const std::uint32_t upper = top[0] * ix + top[1] * wx;
      const std::uint32_t lower = bottom[0] * ix + bottom[1] * wx;
      out[u] = static_cast<std::uint8_t>((upper * iy + lower * wy + kRound) >> (2 * kFractionBits));
    }
  }
  return Status();
}

namespace {

cv::Mat camera_matrix(const CameraCalibration& camera) {
  cv::Mat matrix = cv::Mat::eye(3, 3, CV_64F);
  matrix.at<double>(0, 0) = camera.focal_x;
  matrix.at<double>(1, 1) = camera.focal_y;
  matrix.at<double>(0, 2) = camera.center_x;
  matrix.at<double>(1, 2) = camera.center_y;
  return matrix;
}

cv::Mat distortion_vector(const CameraCalibration& camera) {
  cv::Mat vector(1, 5, CV_64F);
  for (int k = 0; k < 5; ++k) {
    vector.at<double>(0, k) = camera.distortion[static_cast<std::size_t>(k)];
  }
  return vector;
}

}  // namespace

Status StereoRectifier::init(const StereoCalibration& calibration) {
  if (calibration.left.width != calibration.right.width ||
      calibration.left.height != calibration.right.height || calibration.left.width == 0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoRectifier: left %ux%u and right %ux%u images must have the same "
                         "non-zero size",
                         calibration.left.width, calibration.left.height, calibration.right.width,
                         calibration.right.height);
  }
  if (calibration.translation_right_from_left.norm() <= 0.0) {
    return Status::error(StatusCode::kInvalidArgument, "StereoRectifier: the baseline is zero");
  }
  use_single_threaded_opencv();
  try {
    const cv::Size size(static_cast<int>(calibration.left.width),
                        static_cast<int>(calibration.left.height));
    cv::Mat rotation(3, 3, CV_64F);
    cv::Mat translation(3, 1, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        rotation.at<double>(r, c) = calibration.rotation_right_from_left(r, c);
      }
      translation.at<double>(r, 0) = calibration.translation_right_from_left(r);
    }
    const cv::Mat left_camera = camera_matrix(calibration.left);
    const cv::Mat right_camera = camera_matrix(calibration.right);
    const cv::Mat left_distortion = distortion_vector(calibration.left);
    const cv::Mat right_distortion = distortion_vector(calibration.right);
    cv::Mat left_rotation, right_rotation, left_projection, right_projection, disparity_to_depth;
    cv::stereoRectify(left_camera, left_distortion, right_camera, right_distortion, size, rotation,
                      translation, left_rotation, right_rotation, left_projection, right_projection,
                      disparity_to_depth, cv::CALIB_ZERO_DISPARITY, 0.0);
    cv::Mat right_map_x, right_map_y;
    cv::initUndistortRectifyMap(left_camera, left_distortion, left_rotation, left_projection, size,
                                CV_32FC1, left_map_x_, left_map_y_);
    cv::initUndistortRectifyMap(right_camera, right_distortion, right_rotation, right_projection,
                                size, CV_32FC1, right_map_x, right_map_y);
    LCV_RETURN_IF_ERROR(left_.init(left_map_x_, left_map_y_, size.width, size.height));
    LCV_RETURN_IF_ERROR(right_.init(right_map_x, right_map_y, size.width, size.height));
    camera_.width = calibration.left.width;
    camera_.height = calibration.left.height;
    camera_.focal = left_projection.at<double>(0, 0);
    camera_.center_x = left_projection.at<double>(0, 2);
    camera_.center_y = left_projection.at<double>(1, 2);
    camera_.baseline = -right_projection.at<double>(0, 3) / right_projection.at<double>(0, 0);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        camera_.rectified_from_left(r, c) = left_rotation.at<double>(r, c);
      }
    }
    if (!(camera_.baseline > 0.0) || !(camera_.focal > 0.0)) {
      return Status::error(StatusCode::kNumericalFailure,
                           "StereoRectifier: rectification gave focal %g px and baseline %g m; "
                           "is the right camera to the right of the left one?",
                           camera_.focal, camera_.baseline);
    }
  } catch (const cv::Exception& error) {
    return Status::error(StatusCode::kNumericalFailure, "StereoRectifier: OpenCV failed: %s",
                         error.what());
  }
  return Status();
}

Status StereoRectifier::rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_output,
                                cv::Mat& right_output) const noexcept {
  LCV_RETURN_IF_ERROR(left_.apply(left, left_output).with_prefix("left image"));
  return right_.apply(right, right_output).with_prefix("right image");
}

Status StereoRectifier::allocate_output(cv::Mat* image) const {
  try {
    image->create(static_cast<int>(camera_.height), static_cast<int>(camera_.width), CV_8UC1);
  } catch (const cv::Exception& error) {
    return Status::error(StatusCode::kCapacityExceeded, "StereoRectifier: %s", error.what());
  }
  return Status();
}

}  // namespace lcv

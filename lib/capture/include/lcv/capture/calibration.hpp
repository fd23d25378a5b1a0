// Camera calibration: pinhole intrinsics with radial-tangential distortion, and the stereo
// extrinsics, read from YAML with lcv's own reader (lcv/core/yaml.hpp).
//
// Two layouts are read:
// - EuRoC's sensor.yaml, one file per camera (M. Burri et al., "The EuRoC micro aerial vehicle
//   datasets", IJRR 2016): `resolution: [w, h]`, `intrinsics: [fu, fv, cu, cv]`,
//   `distortion_model: radial-tangential`, `distortion_coefficients: [k1, k2, p1, p2]`,
//   `T_BS: {rows: 4, cols: 4, data: [16 values]}` (body-from-sensor). The stereo extrinsics
//   are T_right_left = T_BS_right^-1 * T_BS_left.
// - lcv's stereo layout, one file: `left:` and `right:` maps with the same three camera keys
//   (resolution, intrinsics, distortion_coefficients with 4 or 5 values), plus
//   `rotation_right_from_left: [9 values, row-major]` and `translation_right_from_left: [3 values,
//   metres]`, so that X_right = R X_left + t (OpenCV's stereoRectify convention).
//
// Contract: loading allocates (the parsed tree) and is for init. Errors name the file and the key
// (and the line where one is known) and say what was expected; the YAML reader's rules (a
// regular file of at most 1 MiB, no NUL, nesting and integer literals checked) apply, and every
// exception (std::exception, anything) becomes a Status. Plausibility: each focal length within 0.1
// to 10 times the image width (a field of view of 157 down to 5.7 degrees), the principal point
// inside the image, the stereo baseline within 1 cm to 2 m; the message gives the reason.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "lcv/core/status.hpp"

namespace lcv {

struct CameraCalibration {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  double focal_x = 0.0;  ///< fu, pixels
  double focal_y = 0.0;  ///< fv, pixels
  double center_x = 0.0;
  double center_y = 0.0;
  /// k1, k2, p1, p2, k3 (OpenCV's order; k3 = 0 when the file gives four).
  std::array<double, 5> distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  /// T_BS: pose of the camera in the body frame (identity when the layout has none).
  Eigen::Matrix4d body_from_camera = Eigen::Matrix4d::Identity();
};

struct StereoCalibration {
  CameraCalibration left;
  CameraCalibration right;
  /// X_right = rotation_right_from_left * X_left + translation_right_from_left (metres).
  Eigen::Matrix3d rotation_right_from_left = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_right_from_left = Eigen::Vector3d::Zero();
};

/// One EuRoC sensor.yaml.
[[nodiscard]] Status load_euroc_camera(const std::string& path, CameraCalibration* camera);

/// A stereo pair from two EuRoC sensor.yaml files (left = cam0, right = cam1).
[[nodiscard]] Status load_euroc_stereo(const std::string& left_path, const std::string& right_path,
                                       StereoCalibration* stereo);

/// lcv's stereo layout (see above).
[[nodiscard]] Status load_stereo_calibration(const std::string& path, StereoCalibration* stereo);

}  // namespace lcv

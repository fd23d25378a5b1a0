#include "lcv/capture/calibration.hpp"

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "lcv/core/yaml.hpp"

namespace lcv {
namespace {

// Reads a sequence of numbers of `node` (named `key` in messages) with a length in
// [minimum, maximum].
// A missing key (nullptr) or an empty value is kNotFound.
Status read_numbers(const std::string& path, const std::string& key, const YamlNode* node,
                    std::size_t minimum, std::size_t maximum, std::vector<double>* values) {
  values->clear();
  if (node == nullptr || node->is_null()) {
    return Status::error(StatusCode::kNotFound, "%s: key '%s' is missing", path.c_str(),
                         key.c_str());
  }
  if (!node->is_sequence()) {
    return Status::error(StatusCode::kParseError,
                         "%s: line %zu: key '%s' must be a sequence of numbers", path.c_str(),
                         node->line(), key.c_str());
  }
  for (std::size_t i = 0; i < node->size(); ++i) {
    const YamlNode& element = node->child(i);
    if (!element.is_number()) {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: key '%s': element %zu is not a number", path.c_str(),
                           element.line(), key.c_str(), i);
    }
    values->push_back(element.real());
  }
  if (values->size() < minimum || values->size() > maximum) {
    return Status::error(StatusCode::kParseError, "%s: key '%s' has %zu numbers, expected %zu%s%s",
                         path.c_str(), key.c_str(), values->size(), minimum,
                         maximum > minimum ? " to " : "",
                         maximum > minimum ? std::to_string(maximum).c_str() : "");
  }
  for (std::size_t k = 0; k < values->size(); ++k) {
    if (!std::isfinite((*values)[k])) {
      return Status::error(StatusCode::kParseError, "%s: key '%s': element %zu is not finite",
                           path.c_str(), key.c_str(), k);
    }
  }
  return Status();
}

Status read_camera_keys(const std::string& path, const std::string& prefix, const YamlNode* node,
                        CameraCalibration* camera) {
  if (node == nullptr || !node->is_map()) {
    return Status::error(
        StatusCode::kNotFound, "%s: key '%s' must be a map of the camera's keys", path.c_str(),
        prefix.empty() ? "(top level)" : prefix.substr(0, prefix.size() - 1).c_str());
  }
  std::vector<double> values;
  LCV_RETURN_IF_ERROR(
      read_numbers(path, prefix + "resolution", node->find("resolution"), 2, 2, &values));
  if (values[0] < 1 || values[1] < 1 || values[0] > 65535 || values[1] > 65535 ||
      values[0] != std::floor(values[0]) || values[1] != std::floor(values[1])) {
    return Status::error(StatusCode::kOutOfRange,
                         "%s: key '%sresolution': [%g, %g] is not a size in pixels", path.c_str(),
                         prefix.c_str(), values[0], values[1]);
  }
  camera->width = static_cast<std::uint32_t>(values[0]);
  camera->height = static_cast<std::uint32_t>(values[1]);
  LCV_RETURN_IF_ERROR(
      read_numbers(path, prefix + "intrinsics", node->find("intrinsics"), 4, 4, &values));
  if (!(values[0] > 0 && values[1] > 0)) {
    return Status::error(StatusCode::kOutOfRange,
                         "%s: key '%sintrinsics': focal lengths %g, %g must be positive",
                         path.c_str(), prefix.c_str(), values[0], values[1]);
  }
  camera->focal_x = values[0];
  camera->focal_y = values[1];
  camera->center_x = values[2];
  camera->center_y = values[3];
  const YamlNode* model = node->find("distortion_model");
  if (model != nullptr && !model->is_null()) {
    const std::string name = model->is_string() ? model->text() : std::string();
    if (name != "radial-tangential" && name != "radtan" && name != "plumb_bob") {
      return Status::error(StatusCode::kParseError,
                           "%s: key '%sdistortion_model': '%s' is not supported (expected "
                           "radial-tangential)",
                           path.c_str(), prefix.c_str(), name.c_str());
    }
  }
  LCV_RETURN_IF_ERROR(read_numbers(path, prefix + "distortion_coefficients",
                                   node->find("distortion_coefficients"), 4, 5, &values));
  camera->distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < values.size(); ++k) {
    camera->distortion[k] = values[k];
  }
  return Status();
}

// Plausibility of one camera's intrinsics: the focal length relative to the image width gives the
// horizontal field of view, 2 atan(w / 2f); 0.1 w .. 10 w spans 157 deg down to 5.7 deg, beyond
// which a value is a typo (a focal length in mm, a swapped field), not a lens.
constexpr double kMinFocalPerWidth = 0.1;
constexpr double kMaxFocalPerWidth = 10.0;

Status check_camera_plausible(const std::string& path, const std::string& prefix,
                              const CameraCalibration& camera) {
  const double width = static_cast<double>(camera.width);
  for (const double focal : {camera.focal_x, camera.focal_y}) {
    if (focal < kMinFocalPerWidth * width || focal > kMaxFocalPerWidth * width) {
      return Status::error(StatusCode::kOutOfRange,
                           "%s: key '%sintrinsics': focal length %g px is implausible for a "
                           "%u-pixel-wide image (expected %g to %g px: a horizontal field of view "
                           "between 5.7 and 157 degrees)",
                           path.c_str(), prefix.c_str(), focal, camera.width,
                           kMinFocalPerWidth * width, kMaxFocalPerWidth * width);
    }
  }
  if (camera.center_x < 0.0 || camera.center_x > width || camera.center_y < 0.0 ||
      camera.center_y > static_cast<double>(camera.height)) {
    return Status::error(StatusCode::kOutOfRange,
                         "%s: key '%sintrinsics': principal point (%g, %g) lies outside the %ux%u "
                         "image",
                         path.c_str(), prefix.c_str(), camera.center_x, camera.center_y,
                         camera.width, camera.height);
  }
  return Status();
}

// A stereo baseline between 1 cm and 2 m: below, depth from disparity is noise at any range a
// robot needs; above, no rig mounts on a robot (KITTI's is 0.54 m, the Bumblebee2's 0.12 m).
constexpr double kMinBaselineM = 0.01;
constexpr double kMaxBaselineM = 2.0;

Status check_baseline_plausible(const std::string& path, const char* key,
                                const Eigen::Vector3d& translation) {
  const double baseline = translation.norm();
  if (!(baseline >= kMinBaselineM && baseline <= kMaxBaselineM)) {
    return Status::error(StatusCode::kOutOfRange,
                         "%s: %s: stereo baseline %g m is implausible (expected %g to %g m; a "
                         "baseline in mm, or both cameras at the same place?)",
                         path.c_str(), key, baseline, kMinBaselineM, kMaxBaselineM);
  }
  return Status();
}

}  // namespace

Status load_euroc_camera(const std::string& path, CameraCalibration* camera) {
  try {
    YamlNode root;
    LCV_RETURN_IF_ERROR(parse_yaml_file(path, &root));
    CameraCalibration result;
    LCV_RETURN_IF_ERROR(read_camera_keys(path, "", &root, &result));
    LCV_RETURN_IF_ERROR(check_camera_plausible(path, "", result));
    const YamlNode* body = root.find("T_BS");
    if (body == nullptr || body->is_null()) {
      return Status::error(StatusCode::kNotFound, "%s: key 'T_BS' is missing", path.c_str());
    }
    const YamlNode* rows = body->find("rows");
    const YamlNode* cols = body->find("cols");
    if (rows == nullptr || cols == nullptr || !rows->is_integer() || !cols->is_integer() ||
        rows->integer() != 4 || cols->integer() != 4) {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: key 'T_BS' must be a 4x4 matrix (rows: 4, cols: 4)",
                           path.c_str(), body->line());
    }
    std::vector<double> values;
    LCV_RETURN_IF_ERROR(read_numbers(path, "T_BS.data", body->find("data"), 16, 16, &values));
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        result.body_from_camera(r, c) = values[static_cast<std::size_t>(4 * r + c)];
      }
    }
    const Eigen::Matrix3d rotation = result.body_from_camera.topLeftCorner<3, 3>();
    if ((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 ||
        rotation.determinant() < 0) {
      return Status::error(StatusCode::kParseError,
                           "%s: key 'T_BS': the rotation part is not a rotation matrix",
                           path.c_str());
    }
    *camera = result;
  } catch (const std::exception& error) {
    return Status::error(StatusCode::kParseError, "%s: %s", path.c_str(), error.what());
  } catch (...) {
    return Status::error(StatusCode::kParseError, "%s: unreadable calibration (unknown exception)",
                         path.c_str());
  }
  return Status();
}

Status load_euroc_stereo(const std::string& left_path, const std::string& right_path,
                         StereoCalibration* stereo) {
  StereoCalibration result;
  LCV_RETURN_IF_ERROR(load_euroc_camera(left_path, &result.left));
  LCV_RETURN_IF_ERROR(load_euroc_camera(right_path, &result.right));
  const Eigen::Matrix4d right_from_left =
      result.right.body_from_camera.inverse() * result.left.body_from_camera;
  result.rotation_right_from_left = right_from_left.topLeftCorner<3, 3>();
  result.translation_right_from_left = right_from_left.topRightCorner<3, 1>();
  LCV_RETURN_IF_ERROR(check_baseline_plausible(right_path, "key 'T_BS' of both cameras",
                                               result.translation_right_from_left));
  *stereo = result;
  return Status();
}

Status load_stereo_calibration(const std::string& path, StereoCalibration* stereo) {
  try {
    YamlNode root;
    LCV_RETURN_IF_ERROR(parse_yaml_file(path, &root));
    StereoCalibration result;
    LCV_RETURN_IF_ERROR(read_camera_keys(path, "left.", root.find("left"), &result.left));
    LCV_RETURN_IF_ERROR(read_camera_keys(path, "right.", root.find("right"), &result.right));
    LCV_RETURN_IF_ERROR(check_camera_plausible(path, "left.", result.left));
    LCV_RETURN_IF_ERROR(check_camera_plausible(path, "right.", result.right));
    std::vector<double> values;
    LCV_RETURN_IF_ERROR(read_numbers(path, "rotation_right_from_left",
                                     root.find("rotation_right_from_left"), 9, 9, &values));
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        result.rotation_right_from_left(r, c) = values[static_cast<std::size_t>(3 * r + c)];
      }
    }
    const Eigen::Matrix3d& rotation = result.rotation_right_from_left;
    if ((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 ||
        rotation.determinant() < 0) {
      return Status::error(StatusCode::kParseError,
                           "%s: key 'rotation_right_from_left' is not a rotation matrix",
                           path.c_str());
    }
    LCV_RETURN_IF_ERROR(read_numbers(path, "translation_right_from_left",
                                     root.find("translation_right_from_left"), 3, 3, &values));
    result.translation_right_from_left = Eigen::Vector3d(values[0], values[1], values[2]);
    LCV_RETURN_IF_ERROR(check_baseline_plausible(path, "key 'translation_right_from_left'",
                                                 result.translation_right_from_left));
    *stereo = result;
  } catch (const std::exception& error) {
    return Status::error(StatusCode::kParseError, "%s: %s", path.c_str(), error.what());
  } catch (...) {
    return Status::error(StatusCode::kParseError, "%s: unreadable calibration (unknown exception)",
                         path.c_str());
  }
  return Status();
}

}  // namespace lcv

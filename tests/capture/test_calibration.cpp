#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "lcv/capture/calibration.hpp"

namespace lcv {
namespace {

std::string data(const std::string& relative) {
  return std::string(LCV_DATA_DIR) + "/" + relative;
}
bool exists(const std::string& path) {
  return std::ifstream(path).good();
}

TEST(Calibration, ReadsTheEurocSensorLayout) {
  const std::string left = data("images/euroc_micro/cam0/sensor.yaml");
  const std::string right = data("images/euroc_micro/cam1/sensor.yaml");
  if (!exists(left) || !exists(right)) {
    GTEST_SKIP() << "euroc_micro not found under " << LCV_DATA_DIR;
  }
  StereoCalibration stereo;
  const Status status = load_euroc_stereo(left, right, &stereo);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(stereo.left.width, 752U);
  EXPECT_EQ(stereo.left.height, 480U);
  EXPECT_DOUBLE_EQ(stereo.left.focal_x, 458.654);
  EXPECT_DOUBLE_EQ(stereo.right.center_x, 379.999);
  EXPECT_DOUBLE_EQ(stereo.left.distortion[0], -0.28340811);
  EXPECT_DOUBLE_EQ(stereo.left.distortion[4], 0.0);
  // EuRoC's stereo baseline is about 11 cm, the right camera on the +x side of the left one.
  EXPECT_NEAR(stereo.translation_right_from_left.norm(), 0.110, 0.002);
  EXPECT_LT(stereo.translation_right_from_left.x(), -0.10);
  EXPECT_NEAR((stereo.rotation_right_from_left * stereo.rotation_right_from_left.transpose() -
               Eigen::Matrix3d::Identity())
                  .norm(),
              0.0, 1e-6);
}

TEST(Calibration, ReadsTheLcvStereoLayout) {
  const std::string path = ::testing::TempDir() + "lcv_stereo.yaml";
  std::ofstream(path) << "%YAML:1.0\n"
                         "left:\n  resolution: [640, 480]\n  intrinsics: [400, 401, 320, 240]\n"
                         "  distortion_coefficients: [0.1, -0.01, 0.001, 0.002, 0.0003]\n"
                         "right:\n  resolution: [640, 480]\n  intrinsics: [402, 403, 321, 241]\n"
                         "  distortion_coefficients: [0, 0, 0, 0]\n"
                         "rotation_right_from_left: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
                         "translation_right_from_left: [-0.12, 0, 0]\n";
  StereoCalibration stereo;
  const Status status = load_stereo_calibration(path, &stereo);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_DOUBLE_EQ(stereo.left.focal_y, 401.0);
  EXPECT_DOUBLE_EQ(stereo.left.distortion[4], 0.0003);
  EXPECT_DOUBLE_EQ(stereo.right.center_y, 241.0);
  EXPECT_DOUBLE_EQ(stereo.translation_right_from_left.x(), -0.12);
}

TEST(Calibration, ErrorsNameTheFileAndTheKey) {
  const std::string path = ::testing::TempDir() + "lcv_bad_stereo.yaml";
  std::ofstream(path) << "%YAML:1.0\n"
                         "left:\n  resolution: [640, 480]\n  intrinsics: [400, 401, 320]\n"
                         "  distortion_coefficients: [0, 0, 0, 0]\n";
  StereoCalibration stereo;
  Status status = load_stereo_calibration(path, &stereo);
  ASSERT_FALSE(status.ok());
  const std::string message = status.message();
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("left.intrinsics"), std::string::npos) << message;
  EXPECT_NE(message.find("expected 4"), std::string::npos) << message;

  status = load_stereo_calibration("/nonexistent/calibration.yaml", &stereo);
  EXPECT_EQ(status.code(), StatusCode::kNotFound);

  const std::string not_rotation = ::testing::TempDir() + "lcv_bad_rotation.yaml";
  std::ofstream(not_rotation) << "%YAML:1.0\n"
                                 "left:\n  resolution: [64, 48]\n  intrinsics: [40, 40, 32, 24]\n"
                                 "  distortion_coefficients: [0, 0, 0, 0]\n"
                                 "right:\n  resolution: [64, 48]\n  intrinsics: [40, 40, 32, 24]\n"
                                 "  distortion_coefficients: [0, 0, 0, 0]\n"
                                 "rotation_right_from_left: [2, 0, 0, 0, 1, 0, 0, 0, 1]\n"
                                 "translation_right_from_left: [-0.1, 0, 0]\n";
  status = load_stereo_calibration(not_rotation, &stereo);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(std::string(status.message()).find("rotation_right_from_left"), std::string::npos);
}

}  // namespace
}  // namespace lcv

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "allocation_guard.hpp"
#include "lcv/capture/calibration.hpp"
#include "lcv/capture/pgm.hpp"
#include "lcv/capture/rectification.hpp"

namespace lcv {
namespace {

// Exact bilinear interpolation (double) at (x, y); the reference for the fixed-point table.
double bilinear(const cv::Mat& image, double x, double y) {
  const int x0 = std::min(static_cast<int>(std::floor(x)), image.cols - 2);
  const int y0 = std::min(static_cast<int>(std::floor(y)), image.rows - 2);
  const double fx = x - x0;
  const double fy = y - y0;
  const auto at = [&](int r, int c) { return static_cast<double>(image.at<std::uint8_t>(r, c)); };
  return (at(y0, x0) * (1 - fx) + at(y0, x0 + 1) * fx) * (1 - fy) +
         (at(y0 + 1, x0) * (1 - fx) + at(y0 + 1, x0 + 1) * fx) * fy;
}

TEST(RemapTable, MatchesExactBilinearInterpolationWithinOneGreyLevel) {
  cv::Mat source(60, 80, CV_8UC1);
  for (int r = 0; r < source.rows; ++r) {
    for (int c = 0; c < source.cols; ++c) {
      source.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>((r * 37 + c * 91 + r * c) % 256);
    }
  }
  cv::Mat map_x(50, 70, CV_32FC1);
  cv::Mat map_y(50, 70, CV_32FC1);
  for (int v = 0; v < map_x.rows; ++v) {
    for (int u = 0; u < map_x.cols; ++u) {
      // A rotation and scale, partly outside the source image.
      map_x.at<float>(v, u) = static_cast<float>(5.3 + 1.07 * u + 0.21 * v - 3.0);
      map_y.at<float>(v, u) = static_cast<float>(2.9 - 0.18 * u + 1.11 * v);
    }
  }
  RemapTable table;
  ASSERT_TRUE(table.init(map_x, map_y, source.cols, source.rows).ok());
  cv::Mat output(50, 70, CV_8UC1);
  const test::AllocationGuard guard;
  ASSERT_TRUE(table.apply(source, output).ok());
  EXPECT_EQ(guard.allocations(), 0U);
  int inside = 0;
  for (int v = 0; v < map_x.rows; ++v) {
    for (int u = 0; u < map_x.cols; ++u) {
      const double x = map_x.at<float>(v, u);
      const double y = map_y.at<float>(v, u);
      if (x < 0 || y < 0 || x > source.cols - 1 || y > source.rows - 1) {
        EXPECT_EQ(output.at<std::uint8_t>(v, u), 0) << u << "," << v;
        continue;
      }
      ++inside;
      // The table quantises the position to 1/128 px; compare at the quantised position.
      const double qx = std::round(x * 128.0) / 128.0;
      const double qy = std::round(y * 128.0) / 128.0;
      EXPECT_LE(std::fabs(output.at<std::uint8_t>(v, u) - bilinear(source, qx, qy)), 1.0)
          << u << "," << v;
    }
  }
  EXPECT_GT(inside, 2000);
}

TEST(StereoRectifier, EurocMapsGiveACommonCameraAndAllocationFreeFrames) {
  const std::string folder = std::string(LCV_DATA_DIR) + "/images/euroc_micro/";
  if (!std::ifstream(folder + "cam0/sensor.yaml").good()) {
    GTEST_SKIP() << "euroc_micro not found under " << LCV_DATA_DIR;
  }
  StereoCalibration calibration;
  ASSERT_TRUE(
      load_euroc_stereo(folder + "cam0/sensor.yaml", folder + "cam1/sensor.yaml", &calibration)
          .ok());
  StereoRectifier rectifier;
  const Status status = rectifier.init(calibration);
  ASSERT_TRUE(status.ok()) << status.message();
  const RectifiedStereoCamera& camera = rectifier.camera();
  EXPECT_EQ(camera.width, 752U);
  EXPECT_NEAR(camera.baseline, 0.110, 0.002);
  EXPECT_GT(camera.focal, 300.0);
  EXPECT_LT(camera.focal, 500.0);
  cv::Mat left(480, 752, CV_8UC1, cv::Scalar(100));
  cv::Mat right(480, 752, CV_8UC1, cv::Scalar(100));
  cv::Mat left_out, right_out;
  ASSERT_TRUE(rectifier.allocate_output(&left_out).ok());
  ASSERT_TRUE(rectifier.allocate_output(&right_out).ok());
  const test::AllocationGuard guard;
  ASSERT_TRUE(rectifier.rectify(left, right, left_out, right_out).ok());
  EXPECT_EQ(guard.allocations(), 0U);
  // alpha = 0 keeps only valid pixels: a uniform image stays uniform.
  EXPECT_EQ(left_out.at<std::uint8_t>(240, 376), 100);
  EXPECT_EQ(right_out.at<std::uint8_t>(10, 10), 100);
  cv::Mat wrong(480, 750, CV_8UC1);
  EXPECT_FALSE(rectifier.rectify(wrong, right, left_out, right_out).ok());
}

}  // namespace
}  // namespace lcv

// Rectification and stereo VO on the 95 real EuRoC frames of euroc_micro (no ground truth: the
// checks are near-zero vertical disparity of rectified matches, validity and smoothness).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lcv/capture/calibration.hpp"
#include "lcv/capture/pgm.hpp"
#include "lcv/capture/rectification.hpp"
#include "lcv/odometry/stereo_odometry.hpp"

namespace lcv {
namespace {

std::vector<std::string> frame_names(const std::string& csv) {
  std::vector<std::string> names;
  std::ifstream file(csv);
  std::string line;
  while (std::getline(file, line)) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    const auto comma = line.find(',');
    if (comma != std::string::npos) {
      std::string name = line.substr(comma + 1);
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) {
        name.pop_back();
      }
      names.push_back(name);
    }
  }
  return names;
}

// Bounds, measured (see the printed figures) with margin for ORB differences across architectures.
// Measured on x86-64 with a 3 px row band: median 0.000 px (level-0 ORB keypoints sit on integer
// pixels), 90th percentile 1.73 px (keypoints of the coarser pyramid levels, and some wrong
// matches inside the band). Unrectified, the EuRoC cameras differ by several pixels vertically.
constexpr double kMedianVerticalDisparity = 0.5;     // px
constexpr double kNinetiethVerticalDisparity = 2.5;  // px
constexpr double kFractionWithinOnePixel = 0.70;     // measured 0.776
constexpr std::size_t kAllowedInvalidFrames = 2;
// The MAV moves slowly in this excerpt: 20 Hz frames, under 1 m/s and 30 deg/s.
constexpr double kLargestStep = 0.05;                    // m per frame
constexpr double kLargestRotation = 2.0 * M_PI / 180.0;  // rad per frame
constexpr double kLargestStepChange = 0.03;              // m between consecutive steps

TEST(StereoOdometryEuroc, RectifiedMatchesAreRowAlignedAndMotionIsSmooth) {
  const std::string folder = std::string(LCV_DATA_DIR) + "/images/euroc_micro/";
  if (!std::ifstream(folder + "cam0/data.csv").good()) {
    GTEST_SKIP() << "euroc_micro not found under " << LCV_DATA_DIR;
  }
  StereoCalibration calibration;
  ASSERT_TRUE(
      load_euroc_stereo(folder + "cam0/sensor.yaml", folder + "cam1/sensor.yaml", &calibration)
          .ok());
  StereoRectifier rectifier;
  ASSERT_TRUE(rectifier.init(calibration).ok());
  const RectifiedStereoCamera& rectified = rectifier.camera();
  StereoCameraModel camera{rectified.width,    rectified.height,   rectified.focal,
                           rectified.center_x, rectified.center_y, rectified.baseline};
  StereoOdometryOptions options;
  // Matches on rectified rows are checked below, so the row band is wider than needed here.
  options.row_tolerance = 3.0F;
  StereoOdometry odometry;
  ASSERT_TRUE(odometry.init(camera, options).ok());

  const std::vector<std::string> left_names = frame_names(folder + "cam0/data.csv");
  // cam1 lists a few more frames than cam0; stereo frames are the cam0 timestamps (same file
  // name in both folders).
  const std::vector<std::string> right_names = left_names;
  ASSERT_EQ(left_names.size(), 95U);
  cv::Mat left(480, 752, CV_8UC1), right(480, 752, CV_8UC1), left_rectified, right_rectified;
  ASSERT_TRUE(rectifier.allocate_output(&left_rectified).ok());
  ASSERT_TRUE(rectifier.allocate_output(&right_rectified).ok());

  std::vector<double> vertical_disparity;
  std::size_t valid = 0;
  double largest_step = 0.0;
  double largest_rotation = 0.0;
  double largest_change = 0.0;
  RigidMotion previous_motion;
  bool have_previous_motion = false;
#if defined(LCV_SHORT_SIMULATION)
  const std::size_t frames = 24;  // sanitizer or emulated build: tests/odometry/CMakeLists.txt
#else
  const std::size_t frames = left_names.size();
#endif
  for (std::size_t k = 0; k < frames; ++k) {
    ASSERT_TRUE(read_pgm_into((folder + "cam0/data/" + left_names[k]).c_str(), left).ok());
    ASSERT_TRUE(read_pgm_into((folder + "cam1/data/" + right_names[k]).c_str(), right).ok());
    ASSERT_TRUE(rectifier.rectify(left, right, left_rectified, right_rectified).ok());
    const OdometryResult result = odometry.process(left_rectified, right_rectified);
    for (std::uint32_t m = 0; m < odometry.stereo_match_count(); ++m) {
      const StereoMatch& match = odometry.stereo_matches()[m];
      vertical_disparity.push_back(std::fabs(static_cast<double>(match.left_y - match.right_y)));
    }
    if (k == 0) {
      continue;
    }
    if (result.valid) {
      ++valid;
      largest_step = std::max(largest_step, result.motion.translation.norm());
      largest_rotation = std::max(largest_rotation, result.motion.angle());
      if (have_previous_motion) {
        largest_change = std::max(largest_change,
                                  (result.motion.translation - previous_motion.translation).norm());
      }
      previous_motion = result.motion;
      have_previous_motion = true;
    } else {
      std::printf("frame %zu invalid: %s\n", k, odometry_status_name(result.status));
      have_previous_motion = false;
    }
  }
  std::sort(vertical_disparity.begin(), vertical_disparity.end());
  ASSERT_FALSE(vertical_disparity.empty());
  const double median = vertical_disparity[vertical_disparity.size() / 2];
  const double p90 = vertical_disparity[vertical_disparity.size() * 9 / 10];
  const auto within_one = static_cast<double>(
      std::upper_bound(vertical_disparity.begin(), vertical_disparity.end(), 1.0) -
      vertical_disparity.begin());
  const double fraction_within_one = within_one / static_cast<double>(vertical_disparity.size());
  std::printf(
      "%zu stereo matches: |vertical disparity| median %.3f px, 90th percentile %.3f px, "
      "%.3f within 1 px\n",
      vertical_disparity.size(), median, p90, fraction_within_one);
  std::printf(
      "VO: %zu of %zu frames valid; largest step %.4f m, rotation %.3f deg, step change "
      "%.4f m\n",
      valid, frames - 1, largest_step, largest_rotation * 180.0 / M_PI, largest_change);
  // ORB keypoints are localised to about a pixel at pyramid level 0 (coarser at higher levels);
  // after rectification the rows agree to well under that.
  EXPECT_LT(median, kMedianVerticalDisparity);
  EXPECT_LT(p90, kNinetiethVerticalDisparity);
  EXPECT_GT(fraction_within_one, kFractionWithinOnePixel);
  EXPECT_GE(valid, frames - 1 - kAllowedInvalidFrames);
  EXPECT_LT(largest_step, kLargestStep);
  EXPECT_LT(largest_rotation, kLargestRotation);
  EXPECT_LT(largest_change, kLargestStepChange);
}

}  // namespace
}  // namespace lcv

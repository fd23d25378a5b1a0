// Stereo depth of the odometry against the simulator's geometry: every stereo point on a facade
// is compared with the depth of the ray through its pixel (CampusWorld::cast, the renderer's own
// ray). The depth decides the speed: a disparity bias of 0.07 px on the far points (1-2 px of
// disparity, 30-60 m) made the campus drive's speed 2 % too low (docs/vision.md "Stereo odometry:
// far points").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "lcv/capture/stereo_decoder.hpp"
#include "lcv/odometry/stereo_odometry.hpp"
#include "lcv/pipeline/pipeline_config.hpp"
#include "lcv/port/sim_camera.hpp"

namespace lcv {
namespace {

#if defined(LCV_SHORT_SIMULATION)
constexpr int kFrames = 8;  // the same code, fewer frames, under the sanitizers and qemu
#else
constexpr int kFrames = 30;
#endif

struct DisparityFigures {
  long points = 0;  // facade points compared
  long gross = 0;   // |error| >= 3 px (a wrong match; RANSAC's business)
  double mean = 0.0;
  double rms = 0.0;
  long far = 0;  // points with an estimated disparity below 1 px (beyond 60 m)
};

DisparityFigures measure(const StereoOdometryOptions& options) {
  DisparityFigures figures;
  port::SimOptions sim;
  sim.route.frames = kFrames;
  port::SimCamera camera(sim);
  port::CameraOptions camera_options;
  camera_options.width = 640;
  camera_options.height = 480;
  camera_options.buffer_count = 4;
  StereoDecoder decoder;
  cv::Mat left;
  cv::Mat right;
  if (!camera.open(camera_options).ok() || !decoder.init(StereoDecoderOptions{}).ok() ||
      !decoder.allocate_output(&left).ok() || !decoder.allocate_output(&right).ok()) {
    ADD_FAILURE() << "the simulator did not open";
    return figures;
  }
  const port::SimCameraModel model = camera.camera_model();
  const StereoCameraModel stereo{model.width,    model.height,   model.focal,
                                 model.center_x, model.center_y, model.baseline};
  StereoOdometry odometry;
  if (!odometry.init(stereo, options).ok()) {
    ADD_FAILURE() << "odometry init failed";
    return figures;
  }
  const double focal_baseline = model.focal * model.baseline;
  const double camera_height = sim.camera_height;
  std::vector<Eigen::Vector3f> points(options.features.max_features);
  std::vector<port::WallSegment> occluders(256);
  double sum = 0.0;
  double squares = 0.0;
  for (int t = 0; t < kFrames; ++t) {
    port::CameraFrame frame;
    if (!camera.acquire(&frame, 0).ok() || !decoder.decode(frame.raw, left, right).ok()) {
      ADD_FAILURE() << "frame " << t;
      return figures;
    }
    const GroundTruthPose pose = frame.raw.ground_truth;
    EXPECT_TRUE(camera.release(frame).ok());
    odometry.process(left, right);
    const std::uint32_t count =
        odometry.left_points(points.data(), static_cast<std::uint32_t>(points.size()));
    const std::uint32_t occluder_count =
        camera.world().occluders_at(static_cast<std::uint64_t>(t), occluders.data(),
                                    static_cast<std::uint32_t>(occluders.size()));
    const double forward_x = std::cos(pose.yaw);
    const double forward_y = std::sin(pose.yaw);
    for (std::uint32_t i = 0; i < count; ++i) {
      const Eigen::Vector3d p = points[i].cast<double>();
      if (!std::isfinite(p.z())) {
        continue;  // no stereo match
      }
      const double u = model.focal * p.x() / p.z() + model.center_x;
      const double v = model.focal * p.y() / p.z() + model.center_y;
      const double slope = (u - model.center_x) / model.focal;
      // The renderer's camera: right = (forward_y, -forward_x).
      const port::RayHit hit =
          camera.world().cast(static_cast<float>(pose.x), static_cast<float>(pose.y),
                              static_cast<float>(forward_x + slope * forward_y),
                              static_cast<float>(forward_y - slope * forward_x), 250.0F,
                              occluders.data(), occluder_count);
      if (!hit.hit) {
        continue;
      }
      const auto true_depth = static_cast<double>(hit.depth);
      // Facade rows only: 2 px clear of the line where the facade meets the ground.
      const double ground_line = model.center_y + model.focal * camera_height / true_depth;
      if (v > ground_line - 2.0) {
        continue;
      }
      const double error = focal_baseline / p.z() - focal_baseline / true_depth;
      if (std::fabs(error) >= 3.0) {
        ++figures.gross;
        continue;
      }
      ++figures.points;
      sum += error;
      squares += error * error;
      figures.far += focal_baseline / p.z() < 1.0 ? 1 : 0;
    }
  }
  if (figures.points > 0) {
    figures.mean = sum / static_cast<double>(figures.points);
    figures.rms = std::sqrt(squares / static_cast<double>(figures.points));
  }
  return figures;
}

// The shipped odometry options on the demo's campus drive: the refined disparity of the facade
// points is within 0.3 px RMS of the truth (measured 0.21 here and 0.25 over 600 frames; a 7x7
// patch gave 0.31 here, +-2 px of search 0.57, the keypoints alone 0.79), with no bias above
// 0.05 px, and the far points are kept.
TEST(StereoOdometrySim, FacadeDisparityMatchesTheRenderedDepthAndFarPointsAreKept) {
  const DisparityFigures figures = measure(PipelineConfig{}.odometry);
  std::printf(
      "facade points %ld (gross %ld): disparity error mean %+.4f px, rms %.4f px; %ld far\n",
      figures.points, figures.gross, figures.mean, figures.rms, figures.far);
  ASSERT_GT(figures.points, 100 * kFrames);
  EXPECT_LT(figures.gross, figures.points / 20);
  EXPECT_LT(figures.rms, 0.3);
  EXPECT_LT(std::fabs(figures.mean), 0.05);
  EXPECT_GT(figures.far, kFrames);
}

// The search must span the keypoints' rounding: with +-2 px (the former default) the RMS error
// is well above the shipped one.
TEST(StereoOdometrySim, ANarrowSubpixelSearchLeavesCoarseKeypointsUnrefined) {
  StereoOdometryOptions narrow = PipelineConfig{}.odometry;
  narrow.subpixel_search = 2;
  const DisparityFigures shipped = measure(PipelineConfig{}.odometry);
  const DisparityFigures figures = measure(narrow);
  std::printf("+-2 px: rms %.4f px against %.4f px\n", figures.rms, shipped.rms);
  EXPECT_GT(figures.rms, shipped.rms * 1.3);
}

// The equiangular fit (StereoOdometryOptions::subpixel_fit) reads the SAD minimum with less error
// than the parabola on the rendered facades (30 frames: 0.19 against 0.21 px RMS), with the same
// points matched: the fit changes the offset, not which matches are kept.
TEST(StereoOdometrySim, TheEquiangularFitLowersTheFacadeDisparityError) {
  StereoOdometryOptions equiangular = PipelineConfig{}.odometry;
  equiangular.subpixel_fit = SubpixelFit::kEquiangular;
  const DisparityFigures parabola = measure(PipelineConfig{}.odometry);
  const DisparityFigures figures = measure(equiangular);
  std::printf("equiangular: rms %.4f px, mean %+.4f px against the parabola's %.4f px, %+.4f px\n",
              figures.rms, figures.mean, parabola.rms, parabola.mean);
  EXPECT_LT(figures.rms, parabola.rms);
  EXPECT_LT(std::fabs(figures.mean), 0.05);
  EXPECT_NEAR(static_cast<double>(figures.points + figures.gross),
              static_cast<double>(parabola.points + parabola.gross),
              0.02 * static_cast<double>(parabola.points));
}

}  // namespace
}  // namespace lcv

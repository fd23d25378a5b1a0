// Tests of the world built along a route (CampusWorld::build_along, SimCamera with a KITTI pose
// file): the camera never stands in a building, facades line both sides of the route, the same
// place renders the same image on every pass, look-alikes, the memory estimate, bad routes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "../test_support_files.hpp"
#include "lcv/port/sim_camera.hpp"

namespace lcv::port {
namespace {

// A closed loop of 70 x 50 m driven one and a half times (its first 120 m are driven twice,
// pose for pose), then a diagonal street off the axes (a staircase of corridor cells): 1 m steps,
// heading along the direction of travel.
Route loop_route() {
  const double corners[][2] = {{0, 0}, {70, 0}, {70, 50}, {0, 50},
                               {0, 0}, {70, 0}, {70, 50}, {100, 80}};
  Route route;
  route.name = "test-loop";
  for (std::size_t c = 0; c + 1 < sizeof(corners) / sizeof(corners[0]); ++c) {
    const double dx = corners[c + 1][0] - corners[c][0];
    const double dy = corners[c + 1][1] - corners[c][1];
    const double length = std::hypot(dx, dy);
    const auto steps = static_cast<int>(std::lround(length));
    for (int k = 0; k < steps; ++k) {
      const double f = static_cast<double>(k) / steps;
      route.poses.emplace_back(corners[c][0] + f * dx, corners[c][1] + f * dy, std::atan2(dy, dx));
    }
  }
  return route;
}

double distance_to_segment(const WallSegment& s, double x, double y) {
  const double wx = x - static_cast<double>(s.x0);
  const double wy = y - static_cast<double>(s.y0);
  const double ex = static_cast<double>(s.dx);
  const double ey = static_cast<double>(s.dy);
  const double t = std::clamp(wx * ex + wy * ey, 0.0, static_cast<double>(s.length));
  return std::hypot(wx - t * ex, wy - t * ey);
}

StereoRenderOptions clean_options() {
  StereoRenderOptions options;
  options.width = 320;
  options.height = 240;
  options.focal = 250.0;
  options.noise_sigma = 0.0;
  options.exposure_variation = 0.0;
  return options;
}

TEST(SimRouteWorld, CameraStaysClearOfWallsAndFacadesLineBothSides) {
  const Route route = loop_route();
  CampusWorld world;
  const CampusWorldOptions options;
  ASSERT_TRUE(world.build_along(options, route, 3).ok());
  ASSERT_GT(world.segments().size(), 20U);
  // Every route position: at least setback - cell / sqrt(2) from every wall (cells whose centre
  // is within the setback are street; a wall is an edge of a cell whose centre is not).
  const double clearance = options.setback_metres - options.corridor_cell_metres / std::sqrt(2.0);
  double nearest = std::numeric_limits<double>::infinity();
  for (const SE2& pose : route.poses) {
    for (const WallSegment& segment : world.segments()) {
      nearest = std::min(nearest, distance_to_segment(segment, pose.x(), pose.y()));
    }
  }
  EXPECT_GE(nearest, clearance - 1e-3);
  EXPECT_LE(nearest, options.setback_metres + 1e-3);  // and the walls are close: a street
  for (const WallSegment& segment : world.segments()) {
    EXPECT_GE(segment.height, options.min_height - 1e-3);  // taller than any allowed camera
  }
  // Left and right of the direction of travel a wall, within the corridor except where a crossing
  // street opens (at the loop's corners), and a facade texture (not a plain gap wall) on most.
  std::size_t near_hits = 0;
  std::size_t facade_hits = 0;
  std::size_t rays = 0;
  for (std::size_t i = 0; i < route.poses.size(); i += 7) {
    const SE2& pose = route.poses[i];
    const double c = std::cos(pose.angle());
    const double s = std::sin(pose.angle());
    for (const double side : {1.0, -1.0}) {
      const RayHit hit = world.cast(static_cast<float>(pose.x()), static_cast<float>(pose.y()),
                                    static_cast<float>(-s * side), static_cast<float>(c * side),
                                    100.0F, nullptr, 0);
      ASSERT_TRUE(hit.hit) << "no wall beside pose " << i;  // a closed canyon
      near_hits +=
          static_cast<double>(hit.depth) <= options.setback_metres + options.corridor_cell_metres
              ? 1U
              : 0U;
      ++rays;
      facade_hits += world.segments()[hit.segment].texture >= 5U ? 1U : 0U;
    }
  }
  EXPECT_GT(static_cast<double>(near_hits), 0.8 * static_cast<double>(rays));
  EXPECT_GT(static_cast<double>(facade_hits), 0.6 * static_cast<double>(rays));
}

TEST(SimRouteWorld, SamePlaceLooksTheSameOnEveryPass) {
  const Route route = loop_route();
  CampusWorld world;
  ASSERT_TRUE(world.build_along(CampusWorldOptions{}, route, 3).ok());
  // Pose 30 on the first lap and pose 30 + 240 (the loop is 240 m) on the second: same place.
  const std::size_t first = 30;
  const std::size_t second = 30 + 240;
  ASSERT_NEAR(route.poses[first].x(), route.poses[second].x(), 1e-9);
  ASSERT_NEAR(route.poses[first].y(), route.poses[second].y(), 1e-9);
  cv::Mat a, b, other, unused;
  ASSERT_TRUE(
      render_stereo_pair(world, clean_options(), route.poses[first], first, &a, &unused).ok());
  ASSERT_TRUE(
      render_stereo_pair(world, clean_options(), route.poses[second], second, &b, &unused).ok());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_L1), 0.0);  // frame index changes only noise and occluders
  // Sanity: another place of the same street looks different, and the image is not empty sky.
  ASSERT_TRUE(
      render_stereo_pair(world, clean_options(), route.poses[first + 25], 0, &other, &unused).ok());
  EXPECT_GT(cv::norm(a, other, cv::NORM_L1) / static_cast<double>(a.total()), 8.0);
  cv::Scalar mean, deviation;
  cv::meanStdDev(a, mean, deviation);
  EXPECT_GT(deviation[0], 20.0);
  // With sensor noise: the two passes differ by the noise only.
  StereoRenderOptions noisy = clean_options();
  noisy.noise_sigma = 2.0;
  ASSERT_TRUE(render_stereo_pair(world, noisy, route.poses[first], first, &a, &unused).ok());
  ASSERT_TRUE(render_stereo_pair(world, noisy, route.poses[second], second, &b, &unused).ok());
  EXPECT_LT(cv::norm(a, b, cv::NORM_L1) / static_cast<double>(a.total()), 4.0);
}

TEST(SimRouteWorld, BuildIsDeterministicWithLookAlikesAndABoundedEstimate) {
  const Route route = loop_route();
  CampusWorld first;
  CampusWorld second;
  const CampusWorldOptions options;
  ASSERT_TRUE(first.build_along(options, route, 5).ok());
  ASSERT_TRUE(second.build_along(options, route, 5).ok());
  ASSERT_EQ(first.segments().size(), second.segments().size());
  for (std::size_t i = 0; i < first.segments().size(); ++i) {
    const WallSegment& a = first.segments()[i];
    const WallSegment& b = second.segments()[i];
    ASSERT_TRUE(a.x0 == b.x0 && a.y0 == b.y0 && a.dx == b.dx && a.dy == b.dy &&
                a.length == b.length && a.height == b.height && a.u_offset == b.u_offset &&
                a.texture == b.texture)
        << i;
  }
  ASSERT_EQ(first.ground_width(), second.ground_width());
  ASSERT_EQ(first.ground_height(), second.ground_height());
  EXPECT_EQ(std::memcmp(first.ground(), second.ground(),
                        std::size_t{first.ground_width()} * first.ground_height()),
            0);
  EXPECT_DOUBLE_EQ(first.options().ground_texel_metres, options.along_ground_texel_metres);
  // Look-alikes: about repeated_fraction of the facades show a template.
  std::size_t repeated = 0;
  for (const Facade& facade : first.facades()) {
    repeated += facade.repeated ? 1U : 0U;
  }
  ASSERT_GT(first.facades().size(), 20U);
  const double fraction =
      static_cast<double>(repeated) / static_cast<double>(first.facades().size());
  EXPECT_GT(fraction, 0.08);
  EXPECT_LT(fraction, 0.45);
  // The estimate (planned before anything is built) bounds what the world holds, not loosely.
  const std::size_t estimate = CampusWorld::estimate_memory_bytes(options, route, 5);
  EXPECT_GE(estimate, first.memory_bytes());
  EXPECT_LE(static_cast<double>(estimate), 1.3 * static_cast<double>(first.memory_bytes()));
  // Another seed: other buildings on the same streets (the same clearance, other facades).
  CampusWorld third;
  ASSERT_TRUE(third.build_along(options, route, 6).ok());
  std::size_t same = 0;
  const std::size_t compared = std::min(third.facades().size(), first.facades().size());
  for (std::size_t i = 0; i < compared; ++i) {
    same += third.facades()[i].width == first.facades()[i].width ? 1U : 0U;
  }
  EXPECT_LT(same, compared / 2U);
}

TEST(SimRouteWorld, RejectsEmptyDegenerateAndNonFiniteRoutes) {
  CampusWorld world;
  const CampusWorldOptions options;
  Route route;
  route.name = "bad";
  Status status = world.build_along(options, route, 1);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(status.message(), "at least 2"), nullptr) << status.message();
  route.poses.assign(50, SE2(3.0, 4.0, 0.0));  // standing still
  status = world.build_along(options, route, 1);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(status.message(), "degenerate"), nullptr) << status.message();
  route.poses[7] = SE2(std::numeric_limits<double>::quiet_NaN(), 4.0, 0.0);
  status = world.build_along(options, route, 1);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(status.message(), "pose 7"), nullptr) << status.message();
  EXPECT_FALSE(world.built());
  EXPECT_EQ(CampusWorld::estimate_memory_bytes(options, route, 1), 0U);
  CampusWorldOptions coarse;
  coarse.corridor_cell_metres = 5.0;  // more than setback / 2
  status = world.build_along(coarse, loop_route(), 1);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(status.message(), "corridor_cell_metres"), nullptr) << status.message();
}

TEST(SimRouteWorld, SimCameraBuildsTheWorldAlongAKittiPoseFile) {
  const Route route = loop_route();
  test::TemporaryFolder folder;
  const std::string path = folder.file("poses.txt");
  std::FILE* file = std::fopen(path.c_str(), "w");
  ASSERT_NE(file, nullptr);
  for (const SE2& pose : route.poses) {
    // Camera z axis (heading) = (r13, r33) in the ground plane (x, z), y down.
    const double c = std::cos(pose.angle());
    const double s = std::sin(pose.angle());
    std::fprintf(file, "%.9e 0 %.9e %.9e 0 1 0 0 %.9e 0 %.9e %.9e\n", s, c, pose.x(), -c, s,
                 pose.y());
  }
  ASSERT_EQ(std::fclose(file), 0);
  SimOptions options;
  options.kitti_pose_path = path;
  options.seed = 3;
  const std::size_t estimate = SimCamera::estimate_memory_bytes(options);
  SimCamera camera(options);
  CameraOptions camera_options;
  camera_options.width = 160;
  camera_options.height = 120;
  camera_options.buffer_count = 2;
  camera_options.frame_rate_hz = 10.0;
  ASSERT_TRUE(camera.open(camera_options).ok());
  ASSERT_EQ(camera.route().poses.size(), route.poses.size());
  EXPECT_NEAR(camera.route().poses[100].x(), route.poses[100].x(), 1e-6);
  EXPECT_NEAR(camera.route().poses[100].y(), route.poses[100].y(), 1e-6);
  EXPECT_NEAR(camera.route().poses[100].angle(), route.poses[100].angle(), 1e-6);
  // The same world as build_along() of the route, counted by the estimate.
  CampusWorld direct;
  ASSERT_TRUE(direct.build_along(options.world, camera.route(), 3).ok());
  ASSERT_EQ(camera.world().segments().size(), direct.segments().size());
  EXPECT_GE(estimate, camera.world().memory_bytes());
  CameraFrame frame;
  ASSERT_TRUE(camera.acquire(&frame, 0).ok());
  EXPECT_TRUE(frame.raw.ground_truth.valid);
  ASSERT_TRUE(camera.release(frame).ok());
}

TEST(SimRouteWorld, OccludersDriveAlongTheRoute) {
  const Route route = loop_route();
  CampusWorldOptions options;
  options.occluders = 3;
  CampusWorld world;
  ASSERT_TRUE(world.build_along(options, route, 3).ok());
  WallSegment boxes[12];
  WallSegment later[12];
  ASSERT_EQ(world.occluders_at(10, boxes, 12), 12U);
  ASSERT_EQ(world.occluders_at(20, later, 12), 12U);
  for (std::uint32_t k = 0; k < 3; ++k) {
    // The box's centre (mean of its corners) is in the lane: 2.5 m from the route's centre line.
    double cx = 0.0;
    double cy = 0.0;
    for (std::uint32_t c = 0; c < 4; ++c) {
      cx += 0.25 * static_cast<double>(boxes[4 * k + c].x0);
      cy += 0.25 * static_cast<double>(boxes[4 * k + c].y0);
    }
    double nearest = std::numeric_limits<double>::infinity();
    for (const SE2& pose : route.poses) {
      nearest = std::min(nearest, std::hypot(pose.x() - cx, pose.y() - cy));
    }
    EXPECT_LT(nearest, 2.5 + 0.6) << k;  // poses 1 m apart
    // 10 frames later it has moved by 3 m (0.3 m per frame) along the route.
    const double moved = std::hypot(static_cast<double>(later[4 * k].x0 - boxes[4 * k].x0),
                                    static_cast<double>(later[4 * k].y0 - boxes[4 * k].y0));
    EXPECT_GT(moved, 1.0) << k;
    EXPECT_LE(moved, 3.0 + 1e-3) << k;
  }
}

// The same bytes on every platform: a fixed checksum of the world along the loop (walls, ground
// map) and of frames rendered in it (160 x 120, with sensor noise and exposure), on the straight
// streets, a corner and the diagonal street. x86-64 Release, ASan and aarch64 (qemu) must all
// give kExpected (docs/simulator.md, determinism).
TEST(SimRouteWorld, WorldAndFramesAreBitIdenticalAcrossPlatforms) {
  constexpr std::uint64_t kExpected = 0x1e1a23c83a2592a8ULL;
  const Route route = loop_route();
  CampusWorld world;
  ASSERT_TRUE(world.build_along(CampusWorldOptions{}, route, 11).ok());
  std::uint64_t hash = 0xcbf29ce484222325ULL;  // FNV-1a
  auto mix = [&hash](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      hash = (hash ^ p[i]) * 0x100000001b3ULL;
    }
  };
  for (const WallSegment& s : world.segments()) {  // field by field: no padding bytes
    const float values[7] = {s.x0, s.y0, s.dx, s.dy, s.length, s.height, s.u_offset};
    mix(values, sizeof(values));
    mix(&s.texture, sizeof(s.texture));
    mix(s.tint, sizeof(s.tint));
  }
  mix(world.ground(), std::size_t{world.ground_width()} * world.ground_height());
  StereoRenderOptions options;
  options.width = 160;
  options.height = 120;
  options.focal = 125.0;
  for (const std::size_t index :
       {std::size_t{0}, std::size_t{35}, std::size_t{69}, std::size_t{200}, std::size_t{400}}) {
    cv::Mat left, right;
    ASSERT_TRUE(render_stereo_pair(world, options, route.poses[index], index, &left, &right).ok());
    ASSERT_TRUE(left.isContinuous() && right.isContinuous());
    mix(left.data, left.total());
    mix(right.data, right.total());
  }
  EXPECT_EQ(hash, kExpected) << std::hex << "0x" << hash;
}

}  // namespace
}  // namespace lcv::port

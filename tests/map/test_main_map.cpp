#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/map/main_map.hpp"
#include "test_support.hpp"

namespace {

using lcv::test::SquareWorld;

// Dead-reckoned poses of the square world (heading drift 0.002 rad per frame).
std::vector<lcv::SE2> odometry_poses(std::uint32_t frames) {
  std::vector<lcv::SE2> poses(frames);
  for (std::uint32_t f = 1; f < frames; ++f) {
    poses[f] = poses[f - 1].compose(SquareWorld::motion(f));
  }
  return poses;
}

double rms_error(const lcv::MainMap& map, const std::vector<lcv::SE2>& poses) {
  double sum = 0.0;
  for (std::uint32_t f = 0; f < poses.size(); ++f) {
    sum += (map.corrected_pose(f, poses[f]).translation() - SquareWorld::truth(f)).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(poses.size()));
}

}  // namespace

TEST(MainMap, VerifiedLoopsCorrectTheDriftAndFalseLoopsAreDownWeighted) {
  constexpr std::uint32_t kFrames = 800;  // four laps
  const std::vector<lcv::SE2> poses = odometry_poses(kFrames);
  lcv::MainMapOptions options;
  options.max_windows = kFrames / 10 + 1;
  options.max_loops = 200;
  lcv::MainMap map;
  ASSERT_TRUE(map.init(options).ok());
  lcv::test::AllocationGuard guard;
  for (std::uint32_t f = 0; f < kFrames; ++f) {
    map.add_frame(poses[f], f * 1.0);
    // True loops: the same point of the square one lap back, every 20 frames after the first lap.
    if (f >= 200 && f % 20 == 5) {
      EXPECT_TRUE(map.add_loop(f, f - 200));
    }
  }
  // Two false loops between far-apart places (opposite corners).
  EXPECT_TRUE(map.add_loop(700, 125));
  EXPECT_TRUE(map.add_loop(650, 475));
  EXPECT_EQ(guard.allocations(), 0U);  // adding frames and loops allocates nothing
  const double before = rms_error(map, poses);
  lcv::pose_graph::Summary summary;
  ASSERT_TRUE(map.solve(&summary).ok());
  const double after = rms_error(map, poses);
  EXPECT_GT(before, 10.0);  // the drift is real
  EXPECT_LT(after, 0.3 * before) << "before " << before << " after " << after;
  EXPECT_EQ(map.loop_count(), 32U);
  EXPECT_FALSE(map.loop_kept(30));  // the false loops lose their weight
  EXPECT_FALSE(map.loop_kept(31));
  EXPECT_GE(map.kept_loops(), 28U);
}

TEST(MainMap, RefusesLoopsBeyondCapacityAndUnknownFrames) {
  lcv::MainMapOptions options;
  options.max_windows = 10;
  options.max_loops = 1;
  lcv::MainMap map;
  ASSERT_TRUE(map.init(options).ok());
  for (std::uint32_t f = 0; f < 50; ++f) {
    map.add_frame(lcv::SE2(f * 1.0, 0.0, 0.0), f * 1.0);
  }
  EXPECT_FALSE(map.add_loop(60, 1));  // frame 60 not added yet
  EXPECT_FALSE(map.add_loop(5, 3));   // same window
  EXPECT_TRUE(map.add_loop(45, 2));
  EXPECT_FALSE(map.add_loop(46, 3));  // capacity
  EXPECT_EQ(map.dropped_loops(), 3U);
}

// The online map's solver re-analyses only when the map outgrows the analysed headroom: the loops
// of one revisit lie on one line (window offset 20), which the analysis continues for
// reserve_loop_length = 80 windows, and 80 windows fit in reserve_windows = 128, so 30 slices
// need one analysis (the first); without headroom every slice after a new loop re-analyses.
TEST(MainMap, SliceSolvesReanalyseOnlyWhenTheMapOutgrowsTheHeadroom) {
  constexpr std::uint32_t kFrames = 800;
  const std::vector<lcv::SE2> poses = odometry_poses(kFrames);
  double odometry_error = 0.0;
  for (std::uint32_t f = 0; f < kFrames; ++f) {
    odometry_error += (poses[f].translation() - SquareWorld::truth(f)).squaredNorm();
  }
  odometry_error = std::sqrt(odometry_error / kFrames);
  std::vector<double> errors;
  for (const bool headroom : {true, false}) {
    lcv::MainMapOptions options;
    options.max_windows = kFrames / 10 + 1;
    options.max_loops = 200;
    options.reserve_windows = headroom ? 128 : 0;
    options.reserve_loop_band = headroom ? 2 : 0;
    options.reserve_loop_length = 80;
    lcv::MainMap map;
    ASSERT_TRUE(map.init(options).ok());
    std::uint64_t slices = 0;
    std::uint64_t allocations_after_first = 0;
    std::uint64_t extended = 0;
    for (std::uint32_t f = 0; f < kFrames; ++f) {
      map.add_frame(poses[f], f * 1.0);
      if (f >= 200 && f % 20 == 5) {
        ASSERT_TRUE(map.add_loop(f, f - 200));
        lcv::pose_graph::Summary summary;
        lcv::test::AllocationGuard guard;
        ASSERT_TRUE(map.solve_slice(5, &summary).ok());
        if (slices > 0) {
          allocations_after_first += guard.allocations();
        }
        extended += summary.pattern_extended ? 1U : 0U;
        ++slices;
      }
    }
    EXPECT_EQ(slices, 30U);
    if (headroom) {
      EXPECT_EQ(map.reanalyses(), 1U);
      EXPECT_EQ(extended, 29U);
      EXPECT_EQ(allocations_after_first, 0U);
    } else {
      EXPECT_EQ(map.reanalyses(), 30U);
      EXPECT_EQ(extended, 0U);
      EXPECT_GT(allocations_after_first, 0U);
    }
    errors.push_back(rms_error(map, poses));
  }
  // The same answer either way (the reserved variables are uncoupled), and loops that help.
  EXPECT_NEAR(errors[0], errors[1], 1e-9);
  EXPECT_LT(errors[0], 0.5 * odometry_error) << errors[0] << " vs odometry " << odometry_error;
}

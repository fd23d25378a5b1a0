#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "lcv/guided_sampling/hypothesis_pool.hpp"
#include "test_support.hpp"

namespace {

// A straight corridor along x, 1 m per frame, frames 0..200.
void fill_straight_trajectory(lcv::OdometryTrajectory* trajectory) {
  ASSERT_TRUE(trajectory->init(500).ok());
  for (int frame = 0; frame <= 200; ++frame) {
    trajectory->append(lcv::SE2(1.0, 0.0, 0.0));
  }
}

}  // namespace

TEST(OdometryTrajectory, ComposesMotionsAndCountsDistance) {
  lcv::OdometryTrajectory trajectory;
  ASSERT_TRUE(trajectory.init(3).ok());
  trajectory.append(lcv::SE2(5.0, 5.0, 1.0));  // first frame: the identity
  trajectory.append(lcv::SE2(1.0, 0.0, M_PI / 2));
  trajectory.append(lcv::SE2(1.0, 0.0, 0.0));
  EXPECT_NEAR(trajectory.pose(0).x(), 0.0, 1e-12);
  EXPECT_NEAR(trajectory.pose(2).x(), 1.0, 1e-12);
  EXPECT_NEAR(trajectory.pose(2).y(), 1.0, 1e-12);
  EXPECT_NEAR(trajectory.distance(2), 2.0, 1e-12);
  trajectory.append(lcv::SE2(1.0, 0.0, 0.0));
  EXPECT_FALSE(trajectory.contains(0));  // capacity 3: frame 0 left
  EXPECT_EQ(trajectory.frame_count(), 4U);
}

TEST(HypothesisPool, PrefixStaysCycleBendsSuffixMovesRigidly) {
  lcv::OdometryTrajectory trajectory;
  fill_straight_trajectory(&trajectory);
  lcv::HypothesisPool pool;
  lcv::HypothesisOptions options;
  options.capacity = 2;
  options.cycle_nodes = 11;
  ASSERT_TRUE(pool.init(options).ok());
  lcv::test::LinearCycleSolver solver;
  // Loop: frame 150 is the same place as frame 50 (odometry says they are 100 m apart).
  ASSERT_TRUE(pool.build(0, 150, 50, 155, trajectory, solver).ok());
  EXPECT_EQ(solver.calls, 1U);
  Eigen::Vector2d p;
  ASSERT_TRUE(pool.position(0, 20, trajectory, &p));
  EXPECT_NEAR(p.x(), 20.0, 1e-4);  // prefix: odometry
  ASSERT_TRUE(pool.position(0, 150, trajectory, &p));
  EXPECT_NEAR(p.x(), 50.0, 1e-3);  // the loop closes
  ASSERT_TRUE(pool.position(0, 100, trajectory, &p));
  EXPECT_NEAR(p.x(), 50.0, 1e-3);  // node 5 of 11: half-way, moved by half the error
  ASSERT_TRUE(pool.position(0, 180, trajectory, &p));
  EXPECT_NEAR(p.x(), 80.0, 1e-3);  // suffix: rigidly with frame 150
  EXPECT_TRUE(pool.consistent(0, 150, 50, trajectory, 10.0));
  EXPECT_TRUE(pool.consistent(0, 155, 55, trajectory, 10.0));   // suffix 155 -> 55 m
  EXPECT_TRUE(pool.consistent(0, 120, 50, trajectory, 10.0));   // node 7: 120 - 70 = 50 m
  EXPECT_FALSE(pool.consistent(0, 180, 20, trajectory, 10.0));  // 80 m vs 20 m
  EXPECT_FALSE(pool.consistent(0, 10, 0, trajectory, 5.0));
  EXPECT_EQ(pool.node_frame(150, 50, 0), 50U);
  EXPECT_EQ(pool.node_frame(150, 50, 10), 150U);
  pool.invalidate(0);
  EXPECT_FALSE(pool.consistent(0, 150, 50, trajectory, 10.0));
}

TEST(HypothesisPool, ShortCyclesAndRebuildsAllocateNothing) {
  lcv::OdometryTrajectory trajectory;
  fill_straight_trajectory(&trajectory);
  lcv::HypothesisPool pool;
  lcv::HypothesisOptions options;
  options.capacity = 4;
  options.cycle_nodes = 32;  // more nodes than frames in the cycle: duplicates are fine
  ASSERT_TRUE(pool.init(options).ok());
  lcv::test::LinearCycleSolver solver;
  lcv::test::AllocationGuard guard;
  for (std::uint32_t i = 0; i < 100; ++i) {
    ASSERT_TRUE(pool.build(i % 4, 30 + i, 20 + i, 200, trajectory, solver).ok());
  }
  EXPECT_EQ(guard.allocations(), 0U);
  Eigen::Vector2d p;
  ASSERT_TRUE(pool.position(3, 129, trajectory, &p));  // loop (129, 119): closes
  EXPECT_NEAR(p.x(), 119.0, 1e-3);
  EXPECT_FALSE(pool.build(0, 10, 10, 11, trajectory, solver).ok());  // query must exceed match
}

TEST(OdometryTrajectory, HoldsExactlyTheLastCapacityFramesWithAnyCapacity) {
  lcv::OdometryTrajectory trajectory;
  ASSERT_TRUE(trajectory.init(5).ok());  // storage rounds up to 8, contains() keeps 5
  for (int frame = 0; frame < 13; ++frame) {
    trajectory.append(lcv::SE2(1.0, 0.0, 0.0));
  }
  for (std::uint32_t frame = 0; frame < 16; ++frame) {
    EXPECT_EQ(trajectory.contains(frame), frame >= 8 && frame < 13) << frame;
  }
  EXPECT_NEAR(trajectory.pose(8).x(), 8.0, 1e-12);
  EXPECT_NEAR(trajectory.pose(12).x(), 12.0, 1e-12);
  EXPECT_NEAR(trajectory.distance(12), 12.0, 1e-12);
  EXPECT_FALSE(lcv::OdometryTrajectory().init(0).ok());
}

TEST(HypothesisPool, MapPositionUsesTheNodeOfEveryFrameLongAndShortCycles) {
  // node_of must be the largest k with node_frame(k) <= frame, also for cycles shorter than the
  // node count (repeated node frames): compare position() with the reference rule.
  lcv::OdometryTrajectory trajectory;
  fill_straight_trajectory(&trajectory);
  lcv::HypothesisPool pool;
  lcv::HypothesisOptions options;
  options.capacity = 3;
  options.cycle_nodes = 7;
  ASSERT_TRUE(pool.init(options).ok());
  lcv::test::LinearCycleSolver solver;
  const std::uint32_t loops[3][2] = {{150, 50}, {60, 57}, {199, 1}};
  for (std::uint32_t slot = 0; slot < 3; ++slot) {
    ASSERT_TRUE(pool.build(slot, loops[slot][0], loops[slot][1], 200, trajectory, solver).ok());
  }
  for (std::uint32_t slot = 0; slot < 3; ++slot) {
    const std::uint32_t query = loops[slot][0];
    const std::uint32_t match = loops[slot][1];
    for (std::uint32_t frame = match; frame < query; ++frame) {
      std::size_t expected = 0;
      for (std::size_t k = 0; k < options.cycle_nodes; ++k) {
        if (pool.node_frame(query, match, k) <= frame) {
          expected = k;
        }
      }
      // The position of `frame` equals node `expected`'s correction applied to its odometry:
      // frames sharing a node move rigidly together, so compare with the node's own frame.
      const std::uint32_t node = pool.node_frame(query, match, expected);
      Eigen::Vector2d at_frame;
      Eigen::Vector2d at_node;
      ASSERT_TRUE(pool.position(slot, frame, trajectory, &at_frame));
      ASSERT_TRUE(pool.position(slot, node, trajectory, &at_node));
      const Eigen::Vector2d odometry_offset =
          trajectory.pose(frame).translation() - trajectory.pose(node).translation();
      // Straight corridor: the correction is a rigid motion, so the offset is rotated only.
      EXPECT_NEAR((at_frame - at_node).norm(), odometry_offset.norm(), 1e-3)
          << "slot " << slot << " frame " << frame;
      const Eigen::Vector2d mapped =
          pool.map_position(slot, frame, trajectory.pose(frame).translation());
      EXPECT_EQ(mapped.x(), at_frame.x());
      EXPECT_EQ(mapped.y(), at_frame.y());
    }
  }
}

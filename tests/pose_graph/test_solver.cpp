// The solver on hand-built graphs with known optima, its failure modes, pattern changes, and the
// allocation-free re-solve (allocation guard + SuiteSparse allocator counters).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/geometry/so3.hpp"
#include "lcv/pose_graph/solver.hpp"
#include "lcv/pose_graph/suitesparse_allocator.hpp"

namespace {

namespace pg = lcv::pose_graph;
using lcv::SE2;
using lcv::SE3;

SE3 se3(double x, double y, double z, double ax, double ay, double az) {
  return SE3(lcv::so3_exp(Eigen::Vector3d(ax, ay, az)), Eigen::Vector3d(x, y, z));
}

// Makes CHOLMOD single-threaded once for the whole test program (as the applications do).
const bool kSingleThreaded = pg::use_single_threaded_cholmod();

// A square loop of side 1 m: node k at (k-th corner, heading), odometry (1, 0, pi/2) and a loop
// edge 3 -> 0 closing it. Initial guess perturbed.
void build_square(pg::Graph2d* graph, bool consistent) {
  ASSERT_TRUE(graph->init(4, 8).ok());
  const SE2 truth[4] = {SE2(0, 0, 0), SE2(1, 0, M_PI / 2), SE2(1, 1, M_PI), SE2(0, 1, -M_PI / 2)};
  const SE2 noise[4] = {SE2(0, 0, 0), SE2(0.1, -0.2, 0.05), SE2(-0.3, 0.1, -0.1),
                        SE2(0.2, 0.2, 0.2)};
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(graph->add_node(truth[k] * noise[k], k).ok());
  }
  const SE2 step(1, 0, M_PI / 2);
  const Eigen::Matrix3d information = Eigen::Vector3d(100, 100, 400).asDiagonal();
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(graph->add_edge(k, k + 1, step, information).ok());
  }
  const SE2 loop = consistent ? step : SE2(1.1, 0.0, M_PI / 2);
  ASSERT_TRUE(graph->add_edge(3, 0, loop, information, pg::EdgeKind::kLoop).ok());
  ASSERT_TRUE(graph->set_fixed(0, true).ok());
}

}  // namespace

TEST(Solver, TwoNodesReachTheMeasurementExactly) {
  pg::Graph2d graph;
  ASSERT_TRUE(graph.init(2, 1).ok());
  ASSERT_TRUE(graph.add_node(SE2(0, 0, 0), 0).ok());
  ASSERT_TRUE(graph.add_node(SE2(3, -1, 2.0), 1).ok());
  const SE2 measurement(1.0, 0.5, 0.3);
  ASSERT_TRUE(graph.add_edge(0, 1, measurement, Eigen::Matrix3d::Identity()).ok());
  ASSERT_TRUE(graph.set_fixed(0, true).ok());
  pg::Solver2d solver;
  ASSERT_TRUE(solver.init(graph, pg::Options{}).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_NEAR(graph.estimate(1).x(), 1.0, 1e-12);
  EXPECT_NEAR(graph.estimate(1).y(), 0.5, 1e-12);
  EXPECT_NEAR(graph.estimate(1).angle(), 0.3, 1e-12);
  EXPECT_LT(summary.final_chi2, 1e-20);
  EXPECT_GT(summary.initial_chi2, 1.0);
  EXPECT_GE(summary.iterations, 1);
  // Two conflicting measurements with equal information: the optimum is their midpoint.
  pg::Graph2d conflict;
  ASSERT_TRUE(conflict.init(2, 2).ok());
  ASSERT_TRUE(conflict.add_node(SE2(0, 0, 0), 0).ok());
  ASSERT_TRUE(conflict.add_node(SE2(0, 0, 0), 1).ok());
  ASSERT_TRUE(conflict.add_edge(0, 1, SE2(1, 0, 0), Eigen::Matrix3d::Identity()).ok());
  ASSERT_TRUE(conflict.add_edge(0, 1, SE2(2, 0, 0), Eigen::Matrix3d::Identity()).ok());
  ASSERT_TRUE(conflict.set_fixed(0, true).ok());
  pg::Solver2d conflict_solver;
  ASSERT_TRUE(conflict_solver.init(conflict, pg::Options{}).ok());
  ASSERT_TRUE(conflict_solver.solve(conflict, &summary).ok());
  EXPECT_NEAR(conflict.estimate(1).x(), 1.5, 1e-12);
  EXPECT_NEAR(summary.final_chi2, 0.5, 1e-12);  // 2 * 0.5^2
}

TEST(Solver, Se3TwoNodes) {
  pg::Graph3d graph;
  ASSERT_TRUE(graph.init(2, 1).ok());
  ASSERT_TRUE(graph.add_node(SE3(), 0).ok());
  ASSERT_TRUE(graph.add_node(se3(2, 1, -1, 0.5, -0.3, 1.0), 1).ok());
  const SE3 measurement = se3(1.0, 0.5, 0.2, 0.1, 0.2, -0.3);
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
  information(0, 3) = information(3, 0) = 0.3;  // correlated
  ASSERT_TRUE(graph.add_edge(0, 1, measurement, information).ok());
  ASSERT_TRUE(graph.set_fixed(0, true).ok());
  pg::Solver3d solver;
  ASSERT_TRUE(solver.init(graph, pg::Options{}).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_NEAR((graph.estimate(1).translation() - measurement.translation()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(graph.estimate(1).rotation().dot(measurement.rotation())), 1.0, 1e-12);
  EXPECT_LT(summary.final_chi2, 1e-20);
}

TEST(Solver, SquareLoopGaussNewtonAndLevenbergMarquardt) {
  for (const pg::Method method : {pg::Method::kGaussNewton, pg::Method::kLevenbergMarquardt}) {
    pg::Graph2d graph;
    build_square(&graph, true);
    pg::Options options;
    options.method = method;
    pg::Solver2d solver;
    ASSERT_TRUE(solver.init(graph, options).ok());
    pg::Summary summary;
    ASSERT_TRUE(solver.solve(graph, &summary).ok());
    EXPECT_LT(summary.final_chi2, 1e-18);
    EXPECT_NEAR(graph.estimate(2).x(), 1.0, 1e-9);
    EXPECT_NEAR(graph.estimate(2).y(), 1.0, 1e-9);
    EXPECT_NEAR(std::abs(graph.estimate(2).angle()), M_PI, 1e-9);
    EXPECT_NEAR(graph.estimate(3).angle(), -M_PI / 2, 1e-9);
    EXPECT_EQ(summary.termination == pg::TerminationReason::kFunctionTolerance ||
                  summary.termination == pg::TerminationReason::kGradientTolerance ||
                  summary.termination == pg::TerminationReason::kStepTolerance,
              true)
        << pg::termination_name(summary.termination);
  }
  // An inconsistent loop (1.1 m instead of 1 m): both methods find the same optimum, with the
  // 0.1 m spread over the four edges and chi2 > 0.
  double chi2[2] = {0.0, 0.0};
  int k = 0;
  for (const pg::Method method : {pg::Method::kGaussNewton, pg::Method::kLevenbergMarquardt}) {
    pg::Graph2d graph;
    build_square(&graph, false);
    pg::Options options;
    options.method = method;
    pg::Solver2d solver;
    ASSERT_TRUE(solver.init(graph, options).ok());
    pg::Summary summary;
    ASSERT_TRUE(solver.solve(graph, &summary).ok());
    chi2[k++] = summary.final_chi2;
    EXPECT_LT(summary.final_chi2, summary.initial_chi2);
  }
  EXPECT_GT(chi2[0], 0.1);
  EXPECT_NEAR(chi2[0], chi2[1], 1e-9 * chi2[0]);
}

TEST(Solver, Se3SquareLoop) {
  pg::Graph3d graph;
  ASSERT_TRUE(graph.init(4, 4).ok());
  const SE3 step = se3(1, 0, 0.1, 0, 0, M_PI / 2);
  SE3 truth;
  for (int k = 0; k < 4; ++k) {
    const SE3 noise = k == 0 ? SE3() : se3(0.1 * k, -0.05, 0.1, 0.05, -0.1, 0.1 * k);
    ASSERT_TRUE(graph.add_node(truth * noise, k).ok());
    truth = truth * step;
  }
  const Eigen::Matrix<double, 6, 6> information =
      (Eigen::Matrix<double, 6, 1>() << 10, 10, 10, 100, 100, 100).finished().asDiagonal();
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(graph
                    .add_edge(k, (k + 1) % 4, step, information,
                              k == 3 ? pg::EdgeKind::kLoop : pg::EdgeKind::kOdometry)
                    .ok());
  }
  ASSERT_TRUE(graph.set_fixed(0, true).ok());
  pg::Solver3d solver;
  ASSERT_TRUE(solver.init(graph, pg::Options{}).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  // The loop closes up to the z drift (4 x 0.1 m): not consistent, so check the planar part only
  // through the optimum's own consistency: chi2 equals the one of spreading z evenly.
  EXPECT_LT(summary.final_chi2, summary.initial_chi2);
  EXPECT_NEAR(graph.estimate(2).translation().x(), 1.0, 1e-2);
  EXPECT_NEAR(graph.estimate(2).translation().y(), 1.0, 1e-2);
  // With z drift removed from the measurement the loop is consistent and chi2 -> 0.
  pg::Graph3d flat;
  ASSERT_TRUE(flat.init(4, 4).ok());
  const SE3 flat_step = se3(1, 0, 0, 0, 0, M_PI / 2);
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(flat.add_node(graph.estimate(k), k).ok());
  }
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(flat.add_edge(k, (k + 1) % 4, flat_step, information).ok());
  }
  ASSERT_TRUE(flat.set_fixed(0, true).ok());
  pg::Solver3d flat_solver;
  ASSERT_TRUE(flat_solver.init(flat, pg::Options{}).ok());
  ASSERT_TRUE(flat_solver.solve(flat, &summary).ok());
  EXPECT_LT(summary.final_chi2, 1e-18);
  EXPECT_NEAR(flat.estimate(2).translation().x(), 1.0, 1e-9);
  EXPECT_NEAR(flat.estimate(2).translation().y(), 1.0, 1e-9);
  EXPECT_NEAR(flat.estimate(2).translation().z(), 0.0, 1e-9);
}

TEST(Solver, PositionOnlyEdgeClosesTheLoopInPositionOnly) {
  // Odometry around the square, then a "same place" (x, y) edge 3 -> 0 at (0, 1): node 3 sees node
  // 0 at 1 m ahead. The loop's orientation is left to the odometry.
  pg::Graph2d graph;
  ASSERT_TRUE(graph.init(4, 4).ok());
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(graph.add_node(SE2(0.3 * k, 0.1 * k, 0.4 * k), k).ok());
  }
  const SE2 step(1, 0, M_PI / 2);
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(graph.add_edge(k, k + 1, step, Eigen::Matrix3d::Identity() * 100.0).ok());
  }
  ASSERT_TRUE(
      graph.add_position_edge(3, 0, Eigen::Vector2d(1.0, 0.0), Eigen::Matrix2d::Identity() * 10.0)
          .ok());
  ASSERT_TRUE(graph.set_fixed(0, true).ok());
  EXPECT_EQ(graph.edge(3).type, pg::EdgeType::kPosition);
  pg::Solver2d solver;
  ASSERT_TRUE(solver.init(graph, pg::Options{}).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_LT(summary.final_chi2, 1e-18);  // consistent: odometry + position loop agree
  EXPECT_NEAR(graph.estimate(3).x(), 0.0, 1e-9);
  EXPECT_NEAR(graph.estimate(3).y(), 1.0, 1e-9);
  // SE3 graphs have no position-only edges.
  pg::Graph3d graph3;
  ASSERT_TRUE(graph3.init(2, 1).ok());
  ASSERT_TRUE(graph3.add_node(SE3(), 0).ok());
  ASSERT_TRUE(graph3.add_node(SE3(), 1).ok());
  EXPECT_EQ(
      graph3.add_position_edge(0, 1, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity()).code(),
      lcv::StatusCode::kInvalidArgument);
}

TEST(Solver, ReportsAFreeGaugeAndOtherMisuse) {
  pg::Graph2d graph;
  build_square(&graph, true);
  ASSERT_TRUE(graph.set_fixed(0, false).ok());  // no gauge: H is singular
  pg::Solver2d solver;
  ASSERT_TRUE(solver.init(graph, pg::Options{}).ok());
  pg::Summary summary;
  const lcv::Status status = solver.solve(graph, &summary);
  EXPECT_EQ(status.code(), lcv::StatusCode::kNumericalFailure);
  EXPECT_NE(std::strstr(status.message(), "not positive definite at node id"), nullptr)
      << status.message();
  EXPECT_EQ(summary.termination, pg::TerminationReason::kNumericalFailure);

  // All nodes fixed: nothing to do.
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(graph.set_fixed(k, true).ok());
  }
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_EQ(summary.termination, pg::TerminationReason::kNoFreeNodes);
  EXPECT_TRUE(summary.pattern_rebuilt);

  // Capacity, bad indices, bad information, solve before init, bad options.
  pg::Graph2d small;
  ASSERT_TRUE(small.init(1, 0).ok());
  ASSERT_TRUE(small.add_node(SE2(), 0).ok());
  EXPECT_EQ(small.add_node(SE2(), 1).status().code(), lcv::StatusCode::kCapacityExceeded);
  EXPECT_EQ(small.add_edge(0, 0, SE2(), Eigen::Matrix3d::Identity()).code(),
            lcv::StatusCode::kInvalidArgument);
  pg::Graph2d two;
  ASSERT_TRUE(two.init(2, 2).ok());
  ASSERT_TRUE(two.add_node(SE2(), 0).ok());
  ASSERT_TRUE(two.add_node(SE2(), 1).ok());
  EXPECT_EQ(two.add_edge(0, 5, SE2(), Eigen::Matrix3d::Identity()).code(),
            lcv::StatusCode::kInvalidArgument);
  Eigen::Matrix3d indefinite = Eigen::Matrix3d::Identity();
  indefinite(2, 2) = -1.0;
  EXPECT_EQ(two.add_edge(0, 1, SE2(), indefinite).code(), lcv::StatusCode::kInvalidArgument);
  pg::Solver2d uninitialised;
  EXPECT_EQ(uninitialised.solve(two, &summary).code(), lcv::StatusCode::kFailedPrecondition);
  pg::Options bad;
  bad.kernel_width = 0.0;
  EXPECT_EQ(uninitialised.init(two, bad).code(), lcv::StatusCode::kInvalidArgument);
}

TEST(Solver, AddingEdgesRebuildsThePatternThenReSolvesWithoutIt) {
  pg::Graph2d graph;
  ASSERT_TRUE(graph.init(4, 8).ok());
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(graph.add_node(SE2(0.9 * k, 0.1, 0.0), k).ok());
  }
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(graph.add_edge(k, k + 1, SE2(1, 0, 0), Eigen::Matrix3d::Identity()).ok());
  }
  ASSERT_TRUE(graph.set_fixed(0, true).ok());
  pg::Solver2d solver;
  ASSERT_TRUE(solver.init(graph, pg::Options{}).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_FALSE(summary.pattern_rebuilt);
  EXPECT_NEAR(graph.estimate(3).x(), 3.0, 1e-12);
  // A loop edge 0 -> 3 saying 2.7 m: new pattern (block (0, 3)); the optimum spreads 0.3 m.
  ASSERT_TRUE(
      graph.add_edge(0, 3, SE2(2.7, 0, 0), Eigen::Matrix3d::Identity() * 3.0, pg::EdgeKind::kLoop)
          .ok());
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_TRUE(summary.pattern_rebuilt);
  // Equal weights 1, 1, 1 in series against 3: x3 = (3 * 1/3 + 2.7 * 3) / (1/3 + 3) = 2.73.
  EXPECT_NEAR(graph.estimate(3).x(), (3.0 / 3.0 + 2.7 * 3.0) / (1.0 / 3.0 + 3.0), 1e-9);
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_FALSE(summary.pattern_rebuilt);
}

// Headroom (Options::reserve_nodes, reserve_loop_band): a graph that grows as an online map grows
// -- nodes appended with their odometry, the next loops of a revisit beside the last one -- is
// solved on the analysis it has, allocation-free, with the answer a fresh solver gives; growth
// outside the headroom, or a node fixed, re-analyses.
namespace {

void append_chain_node(pg::Graph2d* graph, int node, double drift) {
  ASSERT_TRUE(graph->add_node(SE2(1.0 * node + drift * node, 0.05 * node, 0.0), node).ok());
  ASSERT_TRUE(
      graph->add_edge(node - 1, node, SE2(1.0, 0.0, 0.0), Eigen::Matrix3d::Identity()).ok());
}

// A graph of `capacity` nodes (4 edges each) holding a chain of `nodes` nodes, node 0 fixed.
void start_chain(pg::Graph2d* graph, std::size_t capacity, int nodes, double drift) {
  ASSERT_TRUE(graph->init(capacity, 4 * capacity).ok());
  ASSERT_TRUE(graph->add_node(SE2(), 0).ok());
  ASSERT_TRUE(graph->set_fixed(0, true).ok());
  for (int node = 1; node < nodes; ++node) {
    append_chain_node(graph, node, drift);
  }
}

void add_loop(pg::Graph2d* graph, int from, int to) {
  // Node `to` seen from `from` at the true offset of a straight chain of 1 m steps.
  ASSERT_TRUE(graph
                  ->add_edge(from, to, SE2(1.0 * (to - from), 0.0, 0.0),
                             Eigen::Matrix3d::Identity() * 4.0, pg::EdgeKind::kLoop)
                  .ok());
}

void expect_same_estimates(const pg::Graph2d& a, const pg::Graph2d& b) {
  ASSERT_EQ(a.node_count(), b.node_count());
  for (std::size_t node = 0; node < a.node_count(); ++node) {
    const auto index = static_cast<pg::NodeIndex>(node);
    EXPECT_NEAR(a.estimate(index).x(), b.estimate(index).x(), 1e-9) << node;
    EXPECT_NEAR(a.estimate(index).y(), b.estimate(index).y(), 1e-9) << node;
    EXPECT_NEAR(a.estimate(index).angle(), b.estimate(index).angle(), 1e-9) << node;
  }
}

// Solves a copy of `graph` with a solver analysed for exactly its pattern.
pg::Graph2d fresh_solution(const pg::Graph2d& graph, const pg::Options& options) {
  pg::Graph2d copy = graph;
  pg::Options exact = options;
  exact.reserve_nodes = 0;
  exact.reserve_loop_band = 0;
  pg::Solver2d solver;
  EXPECT_TRUE(solver.init(copy, exact).ok());
  pg::Summary summary;
  EXPECT_TRUE(solver.solve(copy, &summary).ok());
  return copy;
}

}  // namespace

TEST(Solver, AGraphGrowingInsideItsHeadroomIsSolvedOnTheSameAnalysisWithoutAllocating) {
  ASSERT_TRUE(lcv::test::allocation_counting_active());
  pg::Graph2d graph;
  start_chain(&graph, 64, 20, 0.02);
  add_loop(&graph, 3, 19);  // the start of a revisit
  pg::Options options;
  options.reserve_nodes = 16;
  options.reserve_loop_band = 2;
  options.max_iterations = 50;
  pg::Solver2d solver;
  ASSERT_TRUE(solver.init(graph, options).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_FALSE(summary.pattern_rebuilt);
  EXPECT_FALSE(summary.pattern_extended);
  EXPECT_EQ(summary.variables, 19U * 3U);  // the reserved nodes are not counted as unknowns

  // The drive goes on: 10 new nodes (inside the 16 reserved) and the revisit's next loops, each
  // within 2 nodes of (3, 19) at both ends.
  for (int node = 20; node < 30; ++node) {
    append_chain_node(&graph, node, 0.02);
  }
  add_loop(&graph, 4, 20);
  add_loop(&graph, 5, 21);
  add_loop(&graph, 4, 21);
  const pg::Graph2d expected = fresh_solution(graph, options);
  pg::Summary grown;
  lcv::Status status;
  std::uint64_t allocations = 0;
  {
    lcv::test::AllocationGuard guard;
    status = solver.solve(graph, &grown);
    allocations = guard.allocations();
  }
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(grown.pattern_extended);
  EXPECT_FALSE(grown.pattern_rebuilt);
  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ(grown.variables, 29U * 3U);
  EXPECT_TRUE(pg::is_converged(grown.termination)) << pg::termination_name(grown.termination);
  expect_same_estimates(graph, expected);

  // A loop far from every analysed one (11 nodes away at one end): re-analysed.
  add_loop(&graph, 10, 29);
  ASSERT_TRUE(solver.solve(graph, &grown).ok());
  EXPECT_TRUE(grown.pattern_rebuilt);
  EXPECT_FALSE(grown.pattern_extended);
  expect_same_estimates(graph, fresh_solution(graph, options));
  // ... after which its neighbours are in the pattern, and new nodes again fit the headroom.
  append_chain_node(&graph, 30, 0.02);
  add_loop(&graph, 11, 30);
  ASSERT_TRUE(solver.solve(graph, &grown).ok());
  EXPECT_TRUE(grown.pattern_extended);
  expect_same_estimates(graph, fresh_solution(graph, options));

  // More nodes than were reserved at the last analysis (30 + 16 = 46 analysed): re-analysed.
  for (int node = 31; node < 47; ++node) {
    append_chain_node(&graph, node, 0.02);
  }
  ASSERT_TRUE(solver.solve(graph, &grown).ok());
  EXPECT_TRUE(grown.pattern_rebuilt);
  expect_same_estimates(graph, fresh_solution(graph, options));

  // A node fixed (the layout changed, not just appended): re-analysed.
  ASSERT_TRUE(graph.set_fixed(10, true).ok());
  ASSERT_TRUE(solver.solve(graph, &grown).ok());
  EXPECT_TRUE(grown.pattern_rebuilt);
  expect_same_estimates(graph, fresh_solution(graph, options));
}

TEST(Solver, TheHeadroomFollowsARevisitInEitherDirectionForItsLength) {
  pg::Graph2d graph;
  start_chain(&graph, 64, 30, 0.01);
  add_loop(&graph, 10, 29);  // a revisit joins node 29 to node 10
  pg::Options options;
  options.reserve_nodes = 16;
  options.reserve_loop_band = 1;
  options.reserve_loop_length = 4;
  pg::Solver2d solver;
  ASSERT_TRUE(solver.init(graph, options).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  // Driven the other way: (30, 9), (31, 8), the line hi + lo = 39, within its 4 + 1 nodes.
  append_chain_node(&graph, 30, 0.01);
  add_loop(&graph, 9, 30);
  append_chain_node(&graph, 31, 0.01);
  add_loop(&graph, 8, 31);
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_TRUE(summary.pattern_extended);
  // The same way, one node off the line (hi - lo = 20 instead of 19): inside the band.
  add_loop(&graph, 11, 31);
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_TRUE(summary.pattern_extended);
  // Beyond the line's length (29 + 4 + 1 = 34): re-analysed.
  for (int node = 32; node < 36; ++node) {
    append_chain_node(&graph, node, 0.01);
  }
  add_loop(&graph, 16, 35);
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_TRUE(summary.pattern_rebuilt);
  expect_same_estimates(graph, fresh_solution(graph, options));
}

TEST(Solver, AnUnanchoredPartAppendedInsideTheHeadroomIsStillRefused) {
  pg::Graph2d graph;
  start_chain(&graph, 32, 6, 0.0);
  pg::Options options;
  options.reserve_nodes = 8;
  pg::Solver2d solver;
  ASSERT_TRUE(solver.init(graph, options).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  // Nodes 6 and 7, joined to each other only: a part without a fixed node, inside the pattern
  // (the reserved chain holds the block (6, 7)).
  ASSERT_TRUE(graph.add_node(SE2(6.0, 0.0, 0.0), 6).ok());
  ASSERT_TRUE(graph.add_node(SE2(7.0, 0.0, 0.0), 7).ok());
  ASSERT_TRUE(graph.add_edge(6, 7, SE2(1.0, 0.0, 0.0), Eigen::Matrix3d::Identity()).ok());
  const lcv::Status status = solver.solve(graph, &summary);
  EXPECT_TRUE(summary.pattern_extended);
  EXPECT_EQ(status.code(), lcv::StatusCode::kNumericalFailure);
  EXPECT_NE(std::strstr(status.message(), "node id 6"), nullptr) << status.message();
  // Joined to the chain, the part is anchored and solved on the same analysis.
  ASSERT_TRUE(graph.add_edge(5, 6, SE2(1.0, 0.0, 0.0), Eigen::Matrix3d::Identity()).ok());
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_TRUE(summary.pattern_extended);
  EXPECT_NEAR(graph.estimate(7).x(), 7.0, 1e-9);
}

TEST(Solver, HeadroomOptionsOutOfRangeAreRefused) {
  pg::Graph2d graph;
  ASSERT_TRUE(graph.init(2, 1).ok());
  ASSERT_TRUE(graph.add_node(SE2(), 0).ok());
  ASSERT_TRUE(graph.set_fixed(0, true).ok());
  pg::Options options;
  options.reserve_loop_band = pg::Options::kMaxReserveLoopBand + 1;
  pg::Solver2d solver;
  EXPECT_EQ(solver.init(graph, options).code(), lcv::StatusCode::kInvalidArgument);
  options.reserve_loop_band = -1;
  EXPECT_EQ(solver.init(graph, options).code(), lcv::StatusCode::kInvalidArgument);
  options.reserve_loop_band = 0;
  options.reserve_nodes = 100;  // beyond the graph's capacity: capped, not an error
  ASSERT_TRUE(solver.init(graph, options).ok());
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_EQ(summary.termination, pg::TerminationReason::kNoFreeNodes);  // one reserved node only
  EXPECT_EQ(summary.variables, 0U);
}

// The allocation-free re-solve: after init (and hence the first factorization), solving again with
// new values on the same pattern allocates nothing — neither lcv nor CHOLMOD (whose allocator goes
// through lcv's hooks, observed here) nor anything else in the process (the guard counts every
// malloc/new).
template <class Pose>
void expect_allocation_free_resolve(pg::Graph<Pose>& graph, pg::Factorization factorization) {
  ASSERT_TRUE(lcv::test::allocation_counting_active());
  std::vector<Pose> initial(graph.node_count());
  graph.copy_estimates_to(initial.data());
  pg::Options options;
  options.factorization = factorization;
  pg::Solver<Pose> solver;
  const pg::SuiteSparseAllocationCounts before_init = pg::suitesparse_allocation_counts();
  ASSERT_TRUE(solver.init(graph, options).ok());
  ASSERT_TRUE(pg::suitesparse_allocator_installed());
  // init's CHOLMOD work (analysis, factor storage, workspaces) went through the hooks.
  const pg::SuiteSparseAllocationCounts after_init = pg::suitesparse_allocation_counts();
  EXPECT_GT(after_init.requests - before_init.requests, 0u);
  EXPECT_GT(after_init.heap_allocations - before_init.heap_allocations, 0u);
  pg::Summary first;
  ASSERT_TRUE(solver.solve(graph, &first).ok());
  EXPECT_EQ(first.supernodal, factorization == pg::Factorization::kSupernodal);

  graph.copy_estimates_from(initial.data());
  pg::Summary again;
  const pg::SuiteSparseAllocationCounts before = pg::suitesparse_allocation_counts();
  lcv::test::AllocationGuard guard;
  const lcv::Status status = solver.solve(graph, &again);
  const std::uint64_t allocations = guard.allocations();
  const pg::SuiteSparseAllocationCounts after = pg::suitesparse_allocation_counts();
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(after.heap_allocations - before.heap_allocations, 0u);
  EXPECT_FALSE(again.pattern_rebuilt);
  EXPECT_GE(again.iterations, 2);
  EXPECT_DOUBLE_EQ(again.final_chi2, first.final_chi2);  // same start, same answer, bit for bit
  // Whatever CHOLMOD still asks for during a re-solve comes from retained blocks (for lcv's
  // supernodal path it asks for nothing at all).
  EXPECT_EQ(after.cache_hits - before.cache_hits, after.requests - before.requests);
}

TEST(Solver, ReSolveIsAllocationFree) {
  for (const pg::Factorization factorization :
       {pg::Factorization::kSimplicial, pg::Factorization::kSupernodal}) {
    pg::Graph2d graph2;
    build_square(&graph2, false);
    expect_allocation_free_resolve(graph2, factorization);
    // A larger SE3 graph: a helix of 60 poses with loop edges, so that supernodes get big.
    pg::Graph3d graph3;
    ASSERT_TRUE(graph3.init(60, 120).ok());
    const SE3 step = se3(1.0, 0.0, 0.05, 0.0, 0.0, 2.0 * M_PI / 20.0);
    SE3 pose;
    for (int k = 0; k < 60; ++k) {
      ASSERT_TRUE(graph3.add_node(pose * se3(0.02 * k, 0.01, 0.0, 0.0, 0.01, 0.0), k).ok());
      pose = pose * step;
    }
    const Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity() * 10.0;
    for (int k = 0; k + 1 < 60; ++k) {
      ASSERT_TRUE(graph3.add_edge(k, k + 1, step, information).ok());
    }
    SE3 twenty;
    for (int k = 0; k < 20; ++k) {
      twenty = twenty * step;
    }
    for (int k = 0; k + 20 < 60; ++k) {
      ASSERT_TRUE(graph3.add_edge(k, k + 20, twenty, information, pg::EdgeKind::kLoop).ok());
    }
    ASSERT_TRUE(graph3.set_fixed(0, true).ok());
    expect_allocation_free_resolve(graph3, factorization);
  }
}

TEST(Solver, StageTimesComeFromTheCallersClock) {
  std::uint64_t fake_now = 0;
  pg::Options options;
  options.clock.now_us = [](void* context) -> std::uint64_t {
    return *static_cast<std::uint64_t*>(context) += 10;
  };
  options.clock.context = &fake_now;
  pg::Graph2d graph;
  build_square(&graph, false);
  pg::Solver2d solver;
  ASSERT_TRUE(solver.init(graph, options).ok());
  EXPECT_GT(solver.init_times().total_us, 0u);
  pg::Summary summary;
  ASSERT_TRUE(solver.solve(graph, &summary).ok());
  EXPECT_GT(summary.times.total_us, 0u);
  EXPECT_GT(summary.times.factorize_us, 0u);
  EXPECT_GT(summary.times.linearize_us, 0u);
  // Without a clock every time is 0 (lib/ never reads one itself).
  pg::Solver2d untimed;
  ASSERT_TRUE(untimed.init(graph, pg::Options{}).ok());
  ASSERT_TRUE(untimed.solve(graph, &summary).ok());
  EXPECT_EQ(summary.times.total_us, 0u);
}

// The solver on the SLAM community's standard benchmarks (../shared/data/posegraph): final chi2
// against recorded reference values, trajectories against ground truth, and robustness to the real
// false loop closures of newcollege_long. Each test skips with a message when its file is absent.
//
// Reference chi2 values (g2o's error definitions, default Options: Gauss-Newton, function tolerance
// 1e-10), recorded on x86-64 (Debian 12, CHOLMOD 3.0.14, OpenBLAS 0.3.21) with
//   build/pg-host/bin/lcv_posegraph ../shared/data/posegraph/<name>.g2o
// ("chi2 <initial> -> <final>" line). They agree with g2o's published figures (intel 45.0047,
// kitti_00 98.322, sphere2500 727.149, parking-garage 1.23868) and with Ceres minimising the same
// function (tests/pose_graph/bench_posegraph.cpp, docs/pose_graph.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "lcv/pose_graph/g2o_io.hpp"
#include "lcv/pose_graph/solver.hpp"
#include "lcv/pose_graph/suitesparse_allocator.hpp"

namespace {

namespace pg = lcv::pose_graph;

const bool kSingleThreaded = pg::use_single_threaded_cholmod();
constexpr double kRelativeTolerance = 1e-6;

std::string data_path(const char* name) {
  return std::string(LCV_DATA_DIR) + "/posegraph/" + name;
}

bool exists(const std::string& path) {
  return std::ifstream(path).good();
}

template <class Pose>
pg::Summary solve_file(const std::string& path, pg::Graph<Pose>* graph,
                       const pg::Options& options = pg::Options{},
                       const pg::G2oReadOptions& read_options = pg::G2oReadOptions{}) {
  pg::Summary summary;
  const lcv::Status read = pg::read_g2o(path.c_str(), read_options, graph);
  EXPECT_TRUE(read.ok()) << read.message();
  if (!read.ok()) {
    return summary;
  }
  pg::Solver<Pose> solver;
  const lcv::Status init = solver.init(*graph, options);
  EXPECT_TRUE(init.ok()) << init.message();
  const lcv::Status solved = solver.solve(*graph, &summary);
  EXPECT_TRUE(solved.ok()) << solved.message();
  std::printf("%s: chi2 %.12g -> %.12g, %d iterations (%s, %s)\n", path.c_str(),
              summary.initial_chi2, summary.final_chi2, summary.iterations,
              pg::termination_name(summary.termination),
              summary.supernodal ? "supernodal" : "simplicial");
  return summary;
}

// Root-mean-square distance between the graph's positions and ground-truth (x, y) per node.
double rms_position_error(const pg::Graph2d& graph, const std::vector<Eigen::Vector2d>& truth) {
  double sum = 0.0;
  for (std::size_t k = 0; k < graph.node_count(); ++k) {
    sum += (graph.estimate(static_cast<pg::NodeIndex>(k)).translation() - truth[k]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(graph.node_count()));
}

#define LCV_SKIP_IF_MISSING(path)                                                      \
  if (!exists(path)) {                                                                 \
    GTEST_SKIP() << "data file " << (path) << " is absent (../shared/data/posegraph)"; \
  }

}  // namespace

TEST(Datasets, Intel) {
  const std::string path = data_path("intel.g2o");
  LCV_SKIP_IF_MISSING(path);
  pg::Graph2d graph;
  const pg::Summary summary = solve_file(path, &graph);
  EXPECT_NEAR(summary.final_chi2, 45.0046958058, kRelativeTolerance * 45.0);
}

TEST(Datasets, Kitti00EdgesOnly) {
  const std::string path = data_path("kitti_00.g2o");
  LCV_SKIP_IF_MISSING(path);
  pg::Graph2d graph;
  const pg::Summary summary = solve_file(path, &graph);
  EXPECT_EQ(graph.node_count(), 4541u);
  EXPECT_NEAR(summary.final_chi2, 98.3220117373, kRelativeTolerance * 98.3);
}

TEST(Datasets, ManhattanOlson3500AgainstGroundTruth) {
  const std::string path = data_path("manhattanOlson3500.g2o");
  const std::string truth_path = data_path("manhattanOlson3500_nodes_groundTruth.dat");
  LCV_SKIP_IF_MISSING(path);
  LCV_SKIP_IF_MISSING(truth_path);
  pg::Graph2d graph;
  ASSERT_TRUE(pg::read_g2o(path.c_str(), pg::G2oReadOptions{}, &graph).ok());
  std::ifstream truth_file(truth_path);
  std::vector<Eigen::Vector2d> truth;
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  while (truth_file >> x >> y >> theta) {
    truth.emplace_back(x, y);
  }
  ASSERT_EQ(truth.size(), graph.node_count());
  const double before = rms_position_error(graph, truth);
  const pg::Summary summary = solve_file(path, &graph);
  EXPECT_NEAR(summary.final_chi2, 146.076612872, kRelativeTolerance * 146.0);
  const double after = rms_position_error(graph, truth);
  std::printf("M3500: RMS position error against ground truth %.4f m -> %.4f m\n", before, after);
  // The optimum of the noisy graph lies within kMaxRms of the true poses (measured on x86-64:
  // 1.1793 m; the file's initial guess is 9.97 m off).
  constexpr double kMaxRms = 1.25;
  EXPECT_LT(after, kMaxRms);
  EXPECT_LT(after, before);
}

TEST(Datasets, RingAgainstGroundTruth) {
  const std::string path = data_path("ring.g2o");
  const std::string truth_path = data_path("ring_groundtruth_poses.txt");
  LCV_SKIP_IF_MISSING(path);
  LCV_SKIP_IF_MISSING(truth_path);
  pg::Graph2d graph;
  ASSERT_TRUE(pg::read_g2o(path.c_str(), pg::G2oReadOptions{}, &graph).ok());
  std::ifstream truth_file(truth_path);
  std::vector<Eigen::Vector2d> truth(graph.node_count(), Eigen::Vector2d::Zero());
  long long id = 0;
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  std::size_t count = 0;
  while (truth_file >> id >> x >> y >> theta) {
    const lcv::Result<pg::NodeIndex> node = graph.find_node(id);
    ASSERT_TRUE(node.ok());
    truth[static_cast<std::size_t>(*node)] = Eigen::Vector2d(x, y);
    ++count;
  }
  ASSERT_EQ(count, graph.node_count());
  const double before = rms_position_error(graph, truth);
  const pg::Summary summary = solve_file(path, &graph);
  EXPECT_NEAR(summary.final_chi2, 11.1631008331, kRelativeTolerance * 11.16);
  const double after = rms_position_error(graph, truth);
  std::printf("ring: RMS position error against ground truth %.4f m -> %.4f m\n", before, after);
  constexpr double kMaxRms = 4.6;  // measured on x86-64: 4.3934 m; the initial guess: 15.06 m
  EXPECT_LT(after, kMaxRms);
  EXPECT_LT(after, before);
}

TEST(Datasets, Sphere2500) {
  const std::string path = data_path("sphere2500.g2o");
  LCV_SKIP_IF_MISSING(path);
  pg::Graph3d graph;
  const pg::Summary summary = solve_file(path, &graph);
  EXPECT_TRUE(summary.supernodal);
  EXPECT_NEAR(summary.final_chi2, 727.149667203, kRelativeTolerance * 727.0);
}

TEST(Datasets, ParkingGarage) {
  const std::string path = data_path("parking-garage.g2o");
  LCV_SKIP_IF_MISSING(path);
  pg::Graph3d graph;
  const pg::Summary summary = solve_file(path, &graph);
  EXPECT_NEAR(summary.final_chi2, 1.23869057539, kRelativeTolerance * 1.2387);
}

// newcollege_long: the last 116 edges of the file are false loop closures. Reference: the solution
// without them. With DCS (phi = kDcsWidth) on the loop edges the trajectory stays within kMaxRms of
// it; without a kernel it does not (measured: 0.531 m with DCS, 53.2 m without; the trajectory
// spans about 229 m x 117 m).
TEST(Datasets, NewCollegeFalseLoopsWithDcs) {
  const std::string path = data_path("newcollege_long.g2o");
  LCV_SKIP_IF_MISSING(path);
  constexpr std::size_t kFalseLoops = 116;
  constexpr double kDcsWidth = 0.1;
  constexpr double kMaxRms = 1.0;
  pg::Graph3d all;
  ASSERT_TRUE(pg::read_g2o(path.c_str(), pg::G2oReadOptions{}, &all).ok());
  const std::size_t edge_count = all.edge_count();
  ASSERT_GT(edge_count, kFalseLoops);

  pg::Graph3d reference;
  pg::G2oReadOptions without_false;
  without_false.max_edges = edge_count - kFalseLoops;
  solve_file(path, &reference, pg::Options{}, without_false);
  ASSERT_EQ(reference.edge_count(), edge_count - kFalseLoops);

  auto rms_to_reference = [&](const pg::Graph3d& graph) {
    double sum = 0.0;
    for (std::size_t k = 0; k < graph.node_count(); ++k) {
      const auto node = static_cast<pg::NodeIndex>(k);
      sum += (graph.estimate(node).translation() - reference.estimate(node).translation())
                 .squaredNorm();
    }
    return std::sqrt(sum / static_cast<double>(graph.node_count()));
  };

  pg::Options dcs;
  dcs.kernel = pg::RobustKernel::kDcs;
  dcs.kernel_width = kDcsWidth;
  pg::Graph3d robust;
  solve_file(path, &robust, dcs);
  const double robust_rms = rms_to_reference(robust);

  pg::Graph3d plain;
  solve_file(path, &plain);
  const double plain_rms = rms_to_reference(plain);
  std::printf(
      "newcollege_long: RMS to the solution without false loops: DCS %.4f m, no kernel "
      "%.4f m\n",
      robust_rms, plain_rms);
  EXPECT_LT(robust_rms, kMaxRms);
  EXPECT_GT(plain_rms, 10.0 * kMaxRms);
}

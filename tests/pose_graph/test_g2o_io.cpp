// g2o reading and writing: every record type, the edges-only initial guess, exact round trips, and
// malformed input reported by file, line and problem (never a crash).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "lcv/pose_graph/g2o_io.hpp"

namespace {

namespace pg = lcv::pose_graph;
using lcv::SE2;
using lcv::SE3;

std::string write_file(const char* name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// Reads `text` as a 2D graph and returns the status.
lcv::Status read_2d(const char* name, const std::string& text, pg::Graph2d* graph) {
  const std::string path = write_file(name, text);
  return pg::read_g2o(path.c_str(), pg::G2oReadOptions{}, graph);
}

void expect_error(const lcv::Status& status, const char* fragment) {
  EXPECT_FALSE(status.ok());
  EXPECT_NE(std::strstr(status.message(), fragment), nullptr)
      << "message: " << status.message() << "\nexpected to contain: " << fragment;
}

const char* kSquare2d =
    "# a comment\n"
    "VERTEX_SE2 10 0 0 0\n"
    "VERTEX_SE2 11 1 0 1.5707963267948966\n"
    "\n"
    "VERTEX_SE2 12 1 1 3.14\n"
    "EDGE_SE2 10 11 1 0 1.5707963267948966 100 0 0 100 0 400\n"
    "EDGE_SE2 11 12 1 0 1.5707963267948966 100 1 2 100 3 400\n"
    "EDGE_SE2 12 10 1.4 -0.1 2.0 50 0 0 50 0 50\n"
    "EDGE_SE2_XY 12 10 0.5 0.5 10 0 10\n";

}  // namespace

TEST(G2o, ReadsEveryRecordOf2dGraphs) {
  pg::Graph2d graph;
  pg::G2oReadReport report;
  const std::string path = write_file("square.g2o", kSquare2d);
  ASSERT_TRUE(pg::read_g2o(path.c_str(), pg::G2oReadOptions{}, &graph, &report).ok());
  EXPECT_EQ(graph.node_count(), 3u);
  EXPECT_EQ(graph.edge_count(), 4u);
  EXPECT_EQ(report.vertices, 3u);
  EXPECT_EQ(report.loop_edges, 2u);  // 12 -> 10 twice
  EXPECT_EQ(report.fixed, 1u);       // no FIX: the first node is the gauge
  EXPECT_TRUE(graph.fixed(0));
  EXPECT_EQ(graph.id(2), 12);
  EXPECT_NEAR(graph.estimate(2).angle(), 3.14, 1e-15);
  EXPECT_EQ(graph.edge(0).kind, pg::EdgeKind::kOdometry);
  EXPECT_EQ(graph.edge(2).kind, pg::EdgeKind::kLoop);
  EXPECT_DOUBLE_EQ(graph.edge(1).information(0, 2), 2.0);  // upper triangle I13
  EXPECT_DOUBLE_EQ(graph.edge(1).information(2, 0), 2.0);  // mirrored
  EXPECT_DOUBLE_EQ(graph.edge(1).information(1, 2), 3.0);
  EXPECT_EQ(graph.edge(3).type, pg::EdgeType::kPosition);
  EXPECT_DOUBLE_EQ(graph.edge(3).position.y(), 0.5);
  const lcv::Result<pg::G2oDimension> dimension = pg::detect_g2o_dimension(path.c_str());
  ASSERT_TRUE(dimension.ok());
  EXPECT_EQ(*dimension, pg::G2oDimension::k2d);
}

TEST(G2o, RoundTripIsExact) {
  pg::Graph2d graph;
  ASSERT_TRUE(read_2d("round.g2o", std::string(kSquare2d) + "FIX 11\n", &graph).ok());
  EXPECT_TRUE(graph.fixed(1));
  EXPECT_FALSE(graph.fixed(0));  // a FIX record replaces the default gauge
  const std::string out = testing::TempDir() + "round_out.g2o";
  ASSERT_TRUE(pg::write_g2o(out.c_str(), graph).ok());
  pg::Graph2d again;
  ASSERT_TRUE(pg::read_g2o(out.c_str(), pg::G2oReadOptions{}, &again).ok());
  ASSERT_EQ(again.node_count(), graph.node_count());
  ASSERT_EQ(again.edge_count(), graph.edge_count());
  for (std::size_t k = 0; k < graph.node_count(); ++k) {
    const auto node = static_cast<pg::NodeIndex>(k);
    EXPECT_EQ(again.id(node), graph.id(node));
    EXPECT_EQ(again.fixed(node), graph.fixed(node));
    EXPECT_EQ(again.estimate(node).x(), graph.estimate(node).x());
    EXPECT_EQ(again.estimate(node).angle(), graph.estimate(node).angle());
  }
  for (std::size_t k = 0; k < graph.edge_count(); ++k) {
    EXPECT_EQ(again.edge(k).type, graph.edge(k).type);
    EXPECT_EQ(again.edge(k).measurement.y(), graph.edge(k).measurement.y());
    EXPECT_TRUE(again.edge(k).information == graph.edge(k).information);
  }

  // SE3.
  const std::string text3 =
      "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n"
      "VERTEX_SE3:QUAT 1 1 2 3 0.1 0.2 0.3 0.9\n"
      "FIX 0\n"
      "EDGE_SE3:QUAT 0 1 1 2 3 0 0 0.7071067811865476 0.7071067811865476 "
      "10 1 0 0 0 0 10 0 0 0 0 10 0 0 0 100 0 0 100 0 100\n";
  const std::string path3 = write_file("se3.g2o", text3);
  pg::Graph3d graph3;
  ASSERT_TRUE(pg::read_g2o(path3.c_str(), pg::G2oReadOptions{}, &graph3).ok());
  EXPECT_NEAR(graph3.estimate(1).rotation().norm(), 1.0, 1e-15);  // normalised on reading
  EXPECT_DOUBLE_EQ(graph3.edge(0).information(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(graph3.edge(0).information(5, 5), 100.0);
  const std::string out3 = testing::TempDir() + "se3_out.g2o";
  ASSERT_TRUE(pg::write_g2o(out3.c_str(), graph3).ok());
  pg::Graph3d again3;
  ASSERT_TRUE(pg::read_g2o(out3.c_str(), pg::G2oReadOptions{}, &again3).ok());
  EXPECT_EQ(again3.estimate(1).translation(), graph3.estimate(1).translation());
  EXPECT_NEAR(std::abs(again3.estimate(1).rotation().dot(graph3.estimate(1).rotation())), 1.0,
              1e-15);
  EXPECT_TRUE(again3.edge(0).information == graph3.edge(0).information);
  EXPECT_EQ(*pg::detect_g2o_dimension(path3.c_str()), pg::G2oDimension::k3d);
}

TEST(G2o, EdgesOnlyFileComposesTheOdometry) {
  pg::Graph2d graph;
  pg::G2oReadReport report;
  const std::string path = write_file("edges_only.g2o",
                                      "EDGE_SE2 0 1 1 0 1.5707963267948966 1 0 0 1 0 1\n"
                                      "EDGE_SE2 2 1 0 1 -1.5707963267948966 1 0 0 1 0 1\n"
                                      "EDGE_SE2 0 2 0.9 1.1 3.1 1 0 0 1 0 1\n");
  ASSERT_TRUE(pg::read_g2o(path.c_str(), pg::G2oReadOptions{}, &graph, &report).ok());
  EXPECT_TRUE(report.composed_initial_guess);
  ASSERT_EQ(graph.node_count(), 3u);
  // Node 1 = (1, 0, pi/2); node 2 = node 1 * inverse(edge 2 -> 1) = (1, 1, pi).
  EXPECT_NEAR(graph.estimate(1).x(), 1.0, 1e-12);
  EXPECT_NEAR(graph.estimate(2).x(), 1.0, 1e-12);
  EXPECT_NEAR(graph.estimate(2).y(), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(graph.estimate(2).angle()), 3.14159265358979, 1e-12);
  // A gap in the chain cannot be composed.
  expect_error(read_2d("gap.g2o",
                       "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\n", &graph),
               "no odometry edge between vertices 1 and 2");
}

TEST(G2o, MalformedInputNamesFileLineAndProblem) {
  pg::Graph2d graph;
  expect_error(read_2d("bad_number.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 abc 0\n", &graph),
               "bad_number.g2o:2: VERTEX_SE2 field 3 (y) 'abc' is not a finite number");
  expect_error(read_2d("nan.g2o", "VERTEX_SE2 0 0 0 nan\n", &graph), "(theta) 'nan'");
  expect_error(read_2d("fields.g2o", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0\n", &graph),
               "fields.g2o:2: EDGE_SE2 has 11 fields, expected 12");
  expect_error(read_2d("tag.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_XY 1 2 3\n", &graph),
               "tag.g2o:2: unsupported record 'VERTEX_XY'");
  expect_error(
      read_2d("undefined.g2o",
              "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\nEDGE_SE2 0 7 1 0 0 1 0 0 1 0 1\n", &graph),
      "undefined.g2o:3: edge 0 -> 7 names vertex 7");
  expect_error(read_2d("twice.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 0 1 0 0\n", &graph),
               "twice.g2o:2: vertex id 0 is defined twice");
  expect_error(read_2d("self.g2o", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 0 1 0 0 1 0 0 1 0 1\n", &graph),
               "self-loop");
  expect_error(read_2d("id.g2o", "VERTEX_SE2 x 0 0 0\n", &graph), "(id) 'x' is not an integer");
  expect_error(read_2d("fix.g2o", "VERTEX_SE2 0 0 0 0\nFIX 3\n", &graph),
               "fix.g2o:2: FIX names vertex 3");
  expect_error(
      read_2d("mixed.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE3:QUAT 1 0 0 0 0 0 0 1\n", &graph),
      "mixed.g2o:2: VERTEX_SE3:QUAT record in a 2D (SE2) graph");
  expect_error(read_2d("empty.g2o", "# nothing\n\n", &graph), "no vertex and no edge");
  const std::string missing = testing::TempDir() + "does_not_exist.g2o";
  const lcv::Status status = pg::read_g2o(missing.c_str(), pg::G2oReadOptions{}, &graph);
  EXPECT_EQ(status.code(), lcv::StatusCode::kIoError);
  expect_error(status, "cannot open for reading");
  expect_error(pg::detect_g2o_dimension(missing.c_str()).status(), "cannot open");
  // Information matrices that are not positive definite: every one counted, lines named.
  expect_error(read_2d("information.g2o",
                       "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\nVERTEX_SE2 2 0 0 0\n"
                       "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 -1\n"
                       "EDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n"
                       "EDGE_SE2 0 2 1 0 0 1 2 0 1 0 1\n",
                       &graph),
               "2 edge(s) with an information matrix that is not symmetric positive definite: "
               "line 4 (0 -> 1), line 6 (0 -> 2)");
  // Quaternion of zero norm.
  const std::string zero_q = write_file("zero_q.g2o", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 0\n");
  pg::Graph3d graph3;
  expect_error(pg::read_g2o(zero_q.c_str(), pg::G2oReadOptions{}, &graph3),
               "zero_q.g2o:1: VERTEX_SE3:QUAT quaternion (fields 5-8) has norm 0");
  // Truncated SE3 edge.
  const std::string short3 =
      write_file("short3.g2o", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nEDGE_SE3:QUAT 0 1 1 2\n");
  expect_error(pg::read_g2o(short3.c_str(), pg::G2oReadOptions{}, &graph3),
               "short3.g2o:2: EDGE_SE3:QUAT has 5 fields, expected 31");
}

TEST(G2o, ExtraCapacityAndMaxEdges) {
  pg::Graph2d graph;
  pg::G2oReadOptions options;
  options.extra_node_capacity = 5;
  options.extra_edge_capacity = 7;
  options.max_edges = 2;
  const std::string path = write_file("capacity.g2o", kSquare2d);
  ASSERT_TRUE(pg::read_g2o(path.c_str(), options, &graph).ok());
  EXPECT_EQ(graph.edge_count(), 2u);
  EXPECT_EQ(graph.node_capacity(), 8u);
  EXPECT_EQ(graph.edge_capacity(), 9u);
}

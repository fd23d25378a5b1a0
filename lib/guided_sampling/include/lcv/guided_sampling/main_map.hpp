// MainMap: the map the verified loops feed (MISSION.md pipeline step 7): a planar pose graph of
// odometry plus every verified-matched loop, with a robust kernel on the loops so that the false
// positives the verifier lets through do little harm; solved by Gauss-Newton on CHOLMOD.
//
// Model
// - One node per window of W frames (the odometry pose of the window's first frame); consecutive
//   nodes are joined by their odometry motion with the hypothesis pool's noise model.
// - A verified loop (i, j) says frames i and j are at the same place: a position-only edge between
//   the nodes a, b of their windows. With the odometry offsets d_i = X_a^-1 x_i, d_j = X_b^-1 x_j
//   of the frames from their nodes, p(i) = p(j) means: the position of node b seen from node a is
//   t(d_i) - R_a^T R_b t(d_j), where R_a^T R_b comes from the current estimate (the last solve, or
//   odometry). Its sigma is loop_sigma_m plus loop_heading_sigma x |t(d_j)| for that estimate's
//   heading error. Orientation is left to the odometry (MISSION.md).
// - Loops carry the robust kernel (dynamic covariance scaling by default); odometry does not.
//   Solving now and then while loops arrive (each solve starting from the last) keeps the
//   residuals of correct loops small enough for DCS to keep them.
//
// Contract
// - init() allocates the graph for max_windows nodes and max_loops loops. add_frame() and
// add_loop()
//   only append to it: allocation-free, O(1). They are what the per-frame loop calls.
// - solve() is called on demand, not per frame: the pattern changes as nodes and loops arrive, so
//   CHOLMOD analyses it again (allocates); its cost is bounded by the capacities
//   (max_windows x 3 unknowns, max_windows + max_loops edges, max_iterations iterations).
// - Beyond max_windows frames windows or max_loops loops, further ones are counted and dropped.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/status.hpp"
#include "lcv/geometry/se2.hpp"
#include "lcv/guided_sampling/hypothesis_pool.hpp"
#include "lcv/pose_graph/graph.hpp"
#include "lcv/pose_graph/solver.hpp"

namespace lcv {

struct MainMapOptions {
  std::size_t window = 10;          ///< W: frames per node
  std::size_t max_windows = 6000;   ///< nodes (60,000 frames at W = 10)
  std::size_t max_loops = 20000;    ///< loop edges
  double loop_sigma_m = 2.0;        ///< "same place" position sigma (m)
  double loop_heading_sigma = 0.2;  ///< heading uncertainty (rad) of the node-to-node rotation
  HypothesisOptions noise;          ///< odometry noise model (sigma per metre and floors)
  pose_graph::RobustKernel kernel = pose_graph::RobustKernel::kDcs;
  double kernel_width = 1.0;  ///< DCS Phi (or Huber / Cauchy width)
  int max_iterations = 20;
  /// solve() brings the loops in over this many stages, in the order they arrived, each stage
  /// starting from the last one's estimate — as if the map had been solved while they arrived, so
  /// that the robust kernel judges each loop against a map its predecessors already corrected
  /// (one stage: all loops at once, against the odometry). Each stage re-derives the loops'
  /// node-to-node rotation from the current estimate.
  std::size_t solve_stages = 1;
};

class MainMap {
 public:
  Status init(const MainMapOptions& options);

  /// Frame t = frames so far with its odometry pose (dead reckoning) and travelled distance.
  void add_frame(const SE2& odometry_pose, double travelled_m) noexcept;
  /// A verified-matched loop between two frames already added. Returns false when it was dropped
  /// (capacity, unknown frame).
  bool add_loop(std::uint32_t query, std::uint32_t match) noexcept;
  /// A verified loop with a metric relative pose: `match_in_query` is the pose of frame `match`
  /// in the frame of `query` (e.g. from the two frames' stereo points), sigmas of its
  /// translation (m) and rotation (rad). A full relative-pose edge between the two window nodes,
  /// X_a^-1 X_b = d_query * match_in_query * d_match^-1, with the robust kernel. Same rules.
  bool add_loop_pose(std::uint32_t query, std::uint32_t match, const SE2& match_in_query,
                     double sigma_m, double sigma_rad) noexcept;

  /// Optimises the graph (allocates: see the contract). `summary` may be null.
  Status solve(pose_graph::Summary* summary);

  /// Corrected pose of frame t after the last solve (odometry before any solve): the window node's
  /// corrected pose composed with the odometry from the node to t.
  [[nodiscard]] SE2 corrected_pose(std::uint32_t frame, const SE2& odometry_pose) const noexcept;

  [[nodiscard]] std::size_t loop_count() const noexcept { return loops_; }
  [[nodiscard]] std::uint64_t dropped_loops() const noexcept { return dropped_loops_; }
  [[nodiscard]] std::uint32_t frame_count() const noexcept { return frames_; }
  /// Loops whose robust weight after the last solve is at least 0.5 (the map "keeps" them).
  [[nodiscard]] std::size_t kept_loops() const noexcept { return kept_loops_; }
  [[nodiscard]] bool loop_kept(std::size_t loop_index) const noexcept;
  /// The pose graph (window nodes, odometry and loop edges), e.g. to write it as g2o.
  [[nodiscard]] const pose_graph::Graph<SE2>& graph() const noexcept { return graph_; }

 private:
  MainMapOptions options_;
  pose_graph::Graph<SE2> graph_;
  std::unique_ptr<SE2[]> node_odometry_;       // odometry pose of each window node
  std::unique_ptr<double[]> node_travelled_;   // travelled distance at each node
  std::unique_ptr<std::size_t[]> loop_edges_;  // edge index of each loop
  struct LoopGeometry {
    Eigen::Vector2d query_offset = Eigen::Vector2d::Zero();  // t(d_i): frame i from its node
    Eigen::Vector2d match_offset = Eigen::Vector2d::Zero();  // t(d_j)
    double sigma = 1.0;
    bool metric = false;  // a relative-pose edge (add_loop_pose)
    SE2 measurement;      // of a metric loop
    Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  };
  std::unique_ptr<LoopGeometry[]> loop_geometry_;
  void set_loop_measurement(std::size_t loop, bool enabled) noexcept;
  // The window nodes of a loop (query, match) and each frame's pose relative to its node; false
  // (and the loop counted as dropped) when the loop cannot enter the graph.
  struct LoopEnds {
    std::size_t query_node = 0;
    std::size_t match_node = 0;
    SE2 query_offset;
    SE2 match_offset;
  };
  [[nodiscard]] bool loop_ends(std::uint32_t query, std::uint32_t match, LoopEnds* ends) noexcept;
  // Adds the loop's edge (relative pose when geometry.metric, else position-only) and records it.
  [[nodiscard]] bool add_loop_edge(const LoopEnds& ends, const LoopGeometry& geometry) noexcept;
  std::unique_ptr<bool[]> loop_kept_;
  std::uint32_t frames_ = 0;
  std::size_t windows_ = 0;
  std::size_t loops_ = 0;
  std::size_t kept_loops_ = 0;
  std::uint64_t dropped_loops_ = 0;
  std::unique_ptr<SE2[]> frame_odometry_;  // odometry pose of every frame held
  std::size_t frame_capacity_ = 0;
};

}  // namespace lcv

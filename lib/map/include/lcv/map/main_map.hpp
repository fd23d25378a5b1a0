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
// - Online use (lcv/map/online_map.hpp): the map thread owns a MainMap, appends what the
//   per-frame path queued and calls solve_slice() whenever loops have arrived. A new node starts
//   from its predecessor's optimised estimate composed with the odometry between them (warm
//   start), so the map between solves is the last solution extended by odometry.
// - A window in which odometry fell back (constant velocity: OdometryResult::fallback_used, or a
//   camera gap) still gets its odometry edge, with every sigma multiplied by
//   fallback_sigma_scale: the chain never breaks into an unanchored part.
//
// Contract
// - init() allocates the graph for max_windows nodes and max_loops loops. add_frame() and
//   add_loop() only append to it: allocation-free, O(1).
// - solve() analyses the graph afresh (a new Solver). solve_slice() keeps one Solver whose
//   symbolic analysis has headroom (pose_graph::Options::reserve_nodes / reserve_loop_band =
//   reserve_windows / reserve_loop_band): windows appended since, and loops that continue the
//   revisit of a loop already analysed (same or opposite direction, within reserve_loop_band
//   windows of its line), re-use it, allocation-free (Summary::pattern_extended). Only a map
//   that outgrows it -- more windows than reserved, or a loop off every analysed revisit line
//   (the first loop of a new revisit) --
//   re-analyses (reanalyses()); that re-analysis allocates (Summary::pattern_rebuilt) and its
//   cost is bounded by the capacities (max_windows + reserve_windows nodes x 3 unknowns,
//   max_windows + max_loops edges and the loops' neighbourhoods, the iteration cap).
// - Beyond max_windows windows or max_loops loops, further ones are counted and dropped; the
//   rule is loop_admissible(), which the per-frame side evaluates too (it predicts map indices).
// - Not thread-safe: one thread owns a MainMap.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/status.hpp"
#include "lcv/geometry/se2.hpp"
#include "lcv/pose_graph/graph.hpp"
#include "lcv/pose_graph/solver.hpp"

namespace lcv {

/// Odometry noise of an edge over d metres: sigma_xy = max(minimum, per_metre x d), same for yaw.
struct OdometryNoise {
  double translation_sigma_per_metre = 0.05;
  double rotation_sigma_per_metre = 0.005;
  double minimum_translation_sigma = 0.05;
  double minimum_rotation_sigma = 0.002;
};

struct MainMapOptions {
  std::size_t window = 10;          ///< W: frames per node
  std::size_t max_windows = 6000;   ///< nodes (60,000 frames at W = 10)
  std::size_t max_loops = 20000;    ///< loop edges
  double loop_sigma_m = 2.0;        ///< "same place" position sigma (m)
  double loop_heading_sigma = 0.2;  ///< heading uncertainty (rad) of the node-to-node rotation
  OdometryNoise noise;              ///< odometry noise model (sigma per metre and floors)
  /// Sigma multiplier of an odometry edge whose window had a fallback frame (or a camera gap).
  double fallback_sigma_scale = 10.0;
  pose_graph::RobustKernel kernel = pose_graph::RobustKernel::kDcs;
  double kernel_width = 1.0;  ///< DCS Phi (or Huber / Cauchy width)
  int max_iterations = 20;
  /// solve() brings the loops in over this many stages, in the order they arrived, each stage
  /// starting from the last one's estimate — as if the map had been solved while they arrived, so
  /// that the robust kernel judges each loop against a map its predecessors already corrected
  /// (one stage: all loops at once, against the odometry). Each stage re-derives the loops'
  /// node-to-node rotation from the current estimate.
  std::size_t solve_stages = 1;
  /// solve_slice()'s analysis headroom: windows beyond the map's, and the half-width (windows)
  /// of the revisit line kept along each loop (pose_graph::Options::reserve_*).
  std::size_t reserve_windows = 32;
  int reserve_loop_band = 1;
  std::size_t reserve_loop_length = 8;
};

class MainMap {
 public:
  Status init(const MainMapOptions& options);
  /// Bytes init(options) allocates in its arrays and graph (saturating; before init, for
  /// budgets; the solver's factorisation comes on top, about the graph's size again).
  [[nodiscard]] static std::size_t storage_bytes_for(const MainMapOptions& options) noexcept;

  /// Frame t = frames so far with its odometry pose (dead reckoning) and travelled distance;
  /// `odometry_fallback`: its motion is a fallback (constant velocity, gap), see above.
  void add_frame(const SE2& odometry_pose, double travelled_m,
                 bool odometry_fallback = false) noexcept;
  /// Whether a loop (query, match) would enter a map of `frames` frames and `loops` loops.
  [[nodiscard]] static bool loop_admissible(const MainMapOptions& options, std::uint32_t frames,
                                            std::size_t loops, std::uint32_t query,
                                            std::uint32_t match) noexcept;
  /// A verified-matched loop between two frames already added. Returns false when it was dropped
  /// (capacity, unknown frame).
  bool add_loop(std::uint32_t query, std::uint32_t match) noexcept;
  /// A verified loop with a metric relative pose: `match_in_query` is the pose of frame `match`
  /// in the frame of `query` (e.g. from the two frames' stereo points), sigmas of its
  /// translation (m) and rotation (rad). A full relative-pose edge between the two window nodes,
  /// X_a^-1 X_b = d_query * match_in_query * d_match^-1, with the robust kernel. Same rules.
  bool add_loop_pose(std::uint32_t query, std::uint32_t match, const SE2& match_in_query,
                     double sigma_m, double sigma_rad) noexcept;

  /// Optimises the graph (allocates: see the contract). `summary` may be null. With
  /// solve_stages > 1 the loops are brought in over stages (see MainMapOptions).
  Status solve(pose_graph::Summary* summary);
  /// One online slice: at most `max_iterations` Gauss-Newton iterations from the current
  /// estimate over everything added so far, then the kept-loop count. `summary` may be null.
  Status solve_slice(int max_iterations, pose_graph::Summary* summary);

  /// The newest node (frames_ - 1) / W and its estimate and odometry pose; false before any.
  struct NewestNode {
    std::uint32_t node = 0;
    std::uint32_t frame = 0;  ///< the node's frame (node x W)
    SE2 estimate;
    SE2 odometry;
  };
  [[nodiscard]] bool newest_node(NewestNode* out) const noexcept;
  /// A covariance estimate (x, y, yaw) of the newest node's corrected pose: the odometry noise
  /// accumulated over the travel since the newest node that a kept loop anchors (the whole
  /// travel when none does). A drift model, not the marginal of the solve.
  [[nodiscard]] Eigen::Matrix3d newest_covariance() const noexcept;
  /// Odometry pose of frame t (t < frame_count() within capacity) and of node n.
  [[nodiscard]] const SE2& frame_odometry(std::uint32_t frame) const noexcept {
    return frame_odometry_[frame];
  }
  [[nodiscard]] std::size_t window_count() const noexcept { return windows_; }
  /// Travelled distance at node n (< window_count()).
  [[nodiscard]] double node_travelled(std::size_t node) const noexcept {
    return node_travelled_[node];
  }
  /// What add_loop / add_loop_pose were given for loop `index` (< loop_count()), to save a map.
  struct LoopInput {
    std::uint32_t query = 0;
    std::uint32_t match = 0;
    bool metric = false;
    SE2 match_in_query;  ///< metric loops
    double sigma_m = 0.0;
    double sigma_rad = 0.0;
  };
  [[nodiscard]] const LoopInput& loop_input(std::size_t index) const noexcept {
    return loop_inputs_[index];
  }
  /// Frame t's odometry was a fallback (as given to add_frame).
  [[nodiscard]] bool frame_fallback(std::uint32_t frame) const noexcept {
    return frame_fallback_[frame];
  }
  /// Iterations and pattern re-analyses (solve(): every call; solve_slice(): only when the map
  /// outgrew the analysed headroom) over every solve so far.
  [[nodiscard]] std::uint64_t total_iterations() const noexcept { return total_iterations_; }
  [[nodiscard]] std::uint64_t reanalyses() const noexcept { return reanalyses_; }

  /// Corrected pose of frame t after the last solve (odometry before any solve): the window node's
  /// corrected pose composed with the odometry from the node to t.
  [[nodiscard]] SE2 corrected_pose(std::uint32_t frame, const SE2& odometry_pose) const noexcept;

  [[nodiscard]] std::size_t loop_count() const noexcept { return loops_; }
  [[nodiscard]] std::uint64_t dropped_loops() const noexcept { return dropped_loops_; }
  [[nodiscard]] std::uint32_t frame_count() const noexcept { return frames_; }
  /// The odometry pose add_frame() was given for `frame`, into `pose`; false beyond the frames
  /// held (frame_count(), at most max_windows x W).
  [[nodiscard]] bool frame_odometry(std::uint32_t frame, SE2* pose) const noexcept {
    if (frame >= frames_ || frame >= frame_capacity_) {
      return false;
    }
    *pose = frame_odometry_[frame];
    return true;
  }
  /// Loops whose robust weight after the last solve is at least 0.5 (the map "keeps" them).
  [[nodiscard]] std::size_t kept_loops() const noexcept { return kept_loops_; }
  [[nodiscard]] bool loop_kept(std::size_t loop_index) const noexcept;
  /// The pose graph (window nodes, odometry and loop edges), e.g. to write it as g2o.
  [[nodiscard]] const pose_graph::Graph<SE2>& graph() const noexcept { return graph_; }

 private:
  MainMapOptions options_;
  pose_graph::Graph<SE2> graph_;
  std::unique_ptr<pose_graph::Solver<SE2>> solver_;
  bool solver_ready_ = false;
  bool window_fallback_ = false;                  // a fallback frame since the last node
  std::unique_ptr<std::uint32_t[]> node_anchor_;  // kept loops touching each node
  std::unique_ptr<LoopInput[]> loop_inputs_;
  std::unique_ptr<bool[]> frame_fallback_;
  std::uint64_t total_iterations_ = 0;
  std::uint64_t reanalyses_ = 0;
  void update_kept_loops() noexcept;
  [[nodiscard]] pose_graph::Options solver_options(int max_iterations) const noexcept;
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

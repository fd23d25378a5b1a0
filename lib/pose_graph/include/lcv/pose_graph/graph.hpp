// Graph<Pose>: a pose graph of fixed capacity — nodes (poses), relative-pose edges with full
// information matrices, position-only (x, y) edges, and fixed (gauge) nodes.
//
// Contract
// - Allocates only in init(): node_capacity * sizeof(Node) + edge_capacity * sizeof(Edge) bytes
//   (x86-64 and aarch64: SE2 48 B per node and 144 B per edge, SE3 80 B per node and 384 B per
//   edge; docs/pose_graph.md). add_node, add_edge, set_fixed, clear never allocate; a full graph
//   reports kCapacityExceeded.
// - Nodes are addressed by dense indices 0..node_count()-1 in insertion order; each also carries
// the
//   user's id (e.g. the g2o vertex id), which is only used for messages and for writing files.
// - Edge kinds: EdgeType::kRelativePose measures the pose of `to` in the frame of `from`
//   (g2o EDGE_SE2 / EDGE_SE3:QUAT); EdgeType::kPosition measures only the position of `to` in the
//   frame of `from` (x, y; SE2 graphs only) — the "same place" constraint of a trajectory
//   hypothesis (docs/MISSION.md, pipeline step 5). EdgeKind says whether an edge is odometry or a
//   loop closure: the solver's robust kernel applies to loop edges.
// - Information matrices must be symmetric positive definite: add_edge checks (Cholesky of a
//   fixed-size matrix, no allocation) and refuses others with kInvalidArgument.
// - structure_version() changes whenever the sparsity structure may change (a node or edge is
//   added, a node is fixed or released, clear()); the solver redoes its symbolic analysis then,
//   unless the graph only grew by appending into the pattern it analysed with headroom
//   (Options::reserve_nodes). layout_version() changes only when the structure changed other
//   than by appending (a node fixed or released, clear()).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "lcv/core/status.hpp"
#include "lcv/geometry/se2.hpp"
#include "lcv/geometry/se3.hpp"

namespace lcv::pose_graph {

/// Dense index of a node in a Graph.
using NodeIndex = std::int32_t;

enum class EdgeType : std::uint8_t {
  kRelativePose,  ///< full relative pose, residual of dimension Pose::kDoF
  kPosition,      ///< position of `to` in the frame of `from` only (x, y), residual of dimension 2
};

enum class EdgeKind : std::uint8_t {
  kOdometry,  ///< sequential motion: never down-weighted by a robust kernel (unless asked)
  kLoop,      ///< loop closure: the robust kernel (Options::kernel) applies
};

template <class Pose>
struct Edge {
  static constexpr int kDoF = Pose::kDoF;
  using Information = Eigen::Matrix<double, kDoF, kDoF>;

  NodeIndex from = 0;
  NodeIndex to = 0;
  EdgeType type = EdgeType::kRelativePose;
  EdgeKind kind = EdgeKind::kOdometry;
  /// kRelativePose: the measured pose of `to` in the frame of `from`.
  Pose measurement;
  /// kPosition: the measured (x, y) of `to` in the frame of `from`.
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  /// kRelativePose: the full information matrix (g2o order: translation first). kPosition: the
  /// top-left 2x2 block is the information of (x, y); the rest is zero.
  Information information = Information::Identity();
};

template <class Pose>
class Graph {
 public:
  static constexpr int kDoF = Pose::kDoF;
  using Information = typename Edge<Pose>::Information;

  struct Node {
    Pose estimate;
    std::int64_t id = 0;
    bool fixed = false;
  };

  Graph() = default;

  /// Allocates room for node_capacity nodes and edge_capacity edges; clears the graph. The only
  /// allocating call. Fails with kInvalidArgument when a capacity is 0 or above 2^31 - 1, and with
  /// kCapacityExceeded (the graph then empty, capacity 0) when the allocation fails: no exception
  /// escapes. A caller with a memory budget checks storage_bytes() first.
  [[nodiscard]] Status init(std::size_t node_capacity, std::size_t edge_capacity);

  /// Bytes init(node_capacity, edge_capacity) allocates (saturating, never overflows).
  [[nodiscard]] static std::size_t storage_bytes(std::size_t node_capacity,
                                                 std::size_t edge_capacity) noexcept;

  /// Removes every node and edge; keeps the capacity. Never allocates.
  void clear() noexcept;

  /// Appends a node with an initial estimate and a user id; returns its index, or
  /// kCapacityExceeded.
  [[nodiscard]] Result<NodeIndex> add_node(const Pose& estimate, std::int64_t id) noexcept;

  /// Appends a relative-pose edge. Fails with kInvalidArgument for an unknown node, from == to, or
  /// an information matrix that is not symmetric positive definite; kCapacityExceeded when full.
  [[nodiscard]] Status add_edge(NodeIndex from, NodeIndex to, const Pose& measurement,
                                const Information& information,
                                EdgeKind kind = EdgeKind::kOdometry) noexcept;

  /// Appends a position-only (x, y) edge (SE2 graphs only; kInvalidArgument for SE3).
  [[nodiscard]] Status add_position_edge(NodeIndex from, NodeIndex to,
                                         const Eigen::Vector2d& position,
                                         const Eigen::Matrix2d& information,
                                         EdgeKind kind = EdgeKind::kLoop) noexcept;

  /// Fixes a node (the gauge: its estimate is not optimised) or releases it.
  [[nodiscard]] Status set_fixed(NodeIndex node, bool fixed) noexcept;

  [[nodiscard]] std::size_t node_count() const noexcept { return node_count_; }
  [[nodiscard]] std::size_t edge_count() const noexcept { return edge_count_; }
  [[nodiscard]] std::size_t node_capacity() const noexcept { return nodes_.size(); }
  [[nodiscard]] std::size_t edge_capacity() const noexcept { return edges_.size(); }

  /// Precondition for the accessors below: the index is valid.
  [[nodiscard]] const Pose& estimate(NodeIndex node) const noexcept { return at(node).estimate; }
  void set_estimate(NodeIndex node, const Pose& estimate) noexcept { at(node).estimate = estimate; }
  [[nodiscard]] std::int64_t id(NodeIndex node) const noexcept { return at(node).id; }
  [[nodiscard]] bool fixed(NodeIndex node) const noexcept { return at(node).fixed; }
  [[nodiscard]] const Edge<Pose>& edge(std::size_t index) const noexcept { return edges_[index]; }

  /// The index of the node with a user id; kNotFound otherwise. O(node_count).
  [[nodiscard]] Result<NodeIndex> find_node(std::int64_t id) const noexcept;

  /// Changes whenever the sparsity structure may change.
  [[nodiscard]] std::uint64_t structure_version() const noexcept { return structure_version_; }
  /// Changes when the structure changed other than by appending nodes and edges.
  [[nodiscard]] std::uint64_t layout_version() const noexcept { return layout_version_; }

  /// Copies every estimate into `poses` (which must hold node_count() entries) / back from it.
  void copy_estimates_to(Pose* poses) const noexcept;
  void copy_estimates_from(const Pose* poses) noexcept;

  /// New measurement and information of relative-pose edge `index` (same nodes, same structure:
  /// structure_version() does not change, so a solver re-solves without re-analysis).
  /// Precondition: index < edge_count() and the edge is kRelativePose.
  void set_edge_measurement(std::size_t index, const Pose& measurement,
                            const Information& information) noexcept {
    edges_[index].measurement = measurement;
    edges_[index].information = information;
  }
  /// New position and information of position-only edge `index`. Precondition: a kPosition edge.
  void set_position_edge_measurement(std::size_t index, const Eigen::Vector2d& position,
                                     const Eigen::Matrix2d& information) noexcept {
    edges_[index].position = position;
    edges_[index].information.setZero();
    edges_[index].information.template topLeftCorner<2, 2>() = information;
  }

 private:
  [[nodiscard]] Status check_nodes(NodeIndex from, NodeIndex to) const noexcept;
  Node& at(NodeIndex node) noexcept { return nodes_[static_cast<std::size_t>(node)]; }
  const Node& at(NodeIndex node) const noexcept { return nodes_[static_cast<std::size_t>(node)]; }

  std::vector<Node> nodes_;  // sized once in init
  std::vector<Edge<Pose>> edges_;
  std::size_t node_count_ = 0;
  std::size_t edge_count_ = 0;
  std::uint64_t structure_version_ = 0;
  std::uint64_t layout_version_ = 0;
};

using Graph2d = Graph<SE2>;
using Graph3d = Graph<SE3>;

/// True when `information` is symmetric (to 1e-9 relative) and positive definite.
template <int kDimension>
[[nodiscard]] bool is_information_valid(
    const Eigen::Matrix<double, kDimension, kDimension>& information) noexcept;

extern template class Graph<SE2>;
extern template class Graph<SE3>;

}  // namespace lcv::pose_graph

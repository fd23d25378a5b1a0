#include "lcv/pose_graph/graph.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <type_traits>

namespace lcv::pose_graph {

namespace {
constexpr std::size_t kMaxCapacity = static_cast<std::size_t>(std::numeric_limits<int>::max());
// Symmetry tolerance of an information matrix, relative to its largest entry: text files carry
// ~6-9 significant digits, and only the upper triangle is stored in g2o files anyway.
constexpr double kSymmetryTolerance = 1e-9;
}  // namespace

template <int kDimension>
bool is_information_valid(
    const Eigen::Matrix<double, kDimension, kDimension>& information) noexcept {
  if (!information.allFinite()) {
    return false;
  }
  const double scale = information.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) {
    return false;
  }
  if ((information - information.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * scale) {
    return false;
  }
  const Eigen::LLT<Eigen::Matrix<double, kDimension, kDimension>> cholesky(information);
  return cholesky.info() == Eigen::Success;
}

template bool is_information_valid<2>(const Eigen::Matrix<double, 2, 2>&) noexcept;
template bool is_information_valid<3>(const Eigen::Matrix<double, 3, 3>&) noexcept;
template bool is_information_valid<6>(const Eigen::Matrix<double, 6, 6>&) noexcept;

template <class Pose>
Status Graph<Pose>::init(std::size_t node_capacity, std::size_t edge_capacity) {
  if (node_capacity == 0 || node_capacity > kMaxCapacity || edge_capacity > kMaxCapacity) {
    return Status::error(StatusCode::kInvalidArgument,
                         "pose graph: capacities %zu nodes, %zu edges: nodes must be in 1..%zu, "
                         "edges in 0..%zu",
                         node_capacity, edge_capacity, kMaxCapacity, kMaxCapacity);
  }
  // Sizes are checked before allocating; the vectors' allocation failure is caught here (the
  // standard library's std::bad_alloc / std::length_error must not escape lib/).
  const std::size_t bytes = storage_bytes(node_capacity, edge_capacity);
  try {
    nodes_.assign(node_capacity, Node{});
    edges_.assign(edge_capacity, Edge<Pose>{});
  } catch (...) {
    nodes_ = std::vector<Node>();
    edges_ = std::vector<Edge<Pose>>();
    clear();
    return Status::error(StatusCode::kCapacityExceeded,
                         "pose graph: cannot allocate %zu nodes and %zu edges (%zu MB)",
                         node_capacity, edge_capacity, bytes >> 20U);
  }
  clear();
  return Status();
}

template <class Pose>
std::size_t Graph<Pose>::storage_bytes(std::size_t node_capacity,
                                       std::size_t edge_capacity) noexcept {
  const std::size_t limit = std::numeric_limits<std::size_t>::max() / 2;
  const std::size_t nodes =
      node_capacity > limit / sizeof(Node) ? limit : node_capacity * sizeof(Node);
  const std::size_t edges =
      edge_capacity > limit / sizeof(Edge<Pose>) ? limit : edge_capacity * sizeof(Edge<Pose>);
  return nodes + edges;
}

template <class Pose>
void Graph<Pose>::clear() noexcept {
  ++layout_version_;
  node_count_ = 0;
  edge_count_ = 0;
  ++structure_version_;
}

template <class Pose>
Result<NodeIndex> Graph<Pose>::add_node(const Pose& estimate, std::int64_t id) noexcept {
  if (node_count_ >= nodes_.size()) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "pose graph: node %lld does not fit, the capacity is %zu nodes",
                         static_cast<long long>(id), nodes_.size());
  }
  Node& node = nodes_[node_count_];
  node.estimate = estimate;
  node.id = id;
  node.fixed = false;
  ++structure_version_;
  return static_cast<NodeIndex>(node_count_++);
}

template <class Pose>
Status Graph<Pose>::check_nodes(NodeIndex from, NodeIndex to) const noexcept {
  const auto count = static_cast<NodeIndex>(node_count_);
  if (from < 0 || from >= count || to < 0 || to >= count) {
    return Status::error(StatusCode::kInvalidArgument,
                         "pose graph: edge %d -> %d names a node outside 0..%d", from, to,
                         count - 1);
  }
  if (from == to) {
    return Status::error(StatusCode::kInvalidArgument,
                         "pose graph: edge %d -> %d connects a node to itself", from, to);
  }
  if (edge_count_ >= edges_.size()) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "pose graph: edge %d -> %d does not fit, the capacity is %zu edges", from,
                         to, edges_.size());
  }
  return Status();
}

template <class Pose>
Status Graph<Pose>::add_edge(NodeIndex from, NodeIndex to, const Pose& measurement,
                             const Information& information, EdgeKind kind) noexcept {
  LCV_RETURN_IF_ERROR(check_nodes(from, to));
  if (!is_information_valid<kDoF>(information)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "pose graph: edge %lld -> %lld: the information matrix is not symmetric "
                         "positive definite",
                         static_cast<long long>(id(from)), static_cast<long long>(id(to)));
  }
  Edge<Pose>& edge = edges_[edge_count_++];
  edge.from = from;
  edge.to = to;
  edge.type = EdgeType::kRelativePose;
  edge.kind = kind;
  edge.measurement = measurement;
  edge.position.setZero();
  edge.information = information;
  ++structure_version_;
  return Status();
}

template <class Pose>
Status Graph<Pose>::add_position_edge(NodeIndex from, NodeIndex to, const Eigen::Vector2d& position,
                                      const Eigen::Matrix2d& information, EdgeKind kind) noexcept {
  if (!std::is_same_v<Pose, SE2>) {
    return Status::error(StatusCode::kInvalidArgument,
                         "pose graph: position-only (x, y) edges exist for SE2 graphs only");
  }
  LCV_RETURN_IF_ERROR(check_nodes(from, to));
  if (!position.allFinite() || !is_information_valid<2>(information)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "pose graph: position edge %lld -> %lld: non-finite position or an "
                         "information matrix that is not symmetric positive definite",
                         static_cast<long long>(id(from)), static_cast<long long>(id(to)));
  }
  Edge<Pose>& edge = edges_[edge_count_++];
  edge.from = from;
  edge.to = to;
  edge.type = EdgeType::kPosition;
  edge.kind = kind;
  edge.measurement = Pose();
  edge.position = position;
  edge.information.setZero();
  edge.information.template topLeftCorner<2, 2>() = information;
  ++structure_version_;
  return Status();
}

template <class Pose>
Status Graph<Pose>::set_fixed(NodeIndex node, bool fixed) noexcept {
  if (node < 0 || static_cast<std::size_t>(node) >= node_count_) {
    return Status::error(StatusCode::kInvalidArgument,
                         "pose graph: cannot fix node index %d, the graph has %zu nodes", node,
                         node_count_);
  }
  if (at(node).fixed != fixed) {
    at(node).fixed = fixed;
    ++structure_version_;
    ++layout_version_;
  }
  return Status();
}

template <class Pose>
Result<NodeIndex> Graph<Pose>::find_node(std::int64_t id) const noexcept {
  for (std::size_t k = 0; k < node_count_; ++k) {
    if (nodes_[k].id == id) {
      return static_cast<NodeIndex>(k);
    }
  }
  return Status::error(StatusCode::kNotFound, "pose graph: no node with id %lld",
                       static_cast<long long>(id));
}

template <class Pose>
void Graph<Pose>::copy_estimates_to(Pose* poses) const noexcept {
  for (std::size_t k = 0; k < node_count_; ++k) {
    poses[k] = nodes_[k].estimate;
  }
}

template <class Pose>
void Graph<Pose>::copy_estimates_from(const Pose* poses) noexcept {
  for (std::size_t k = 0; k < node_count_; ++k) {
    nodes_[k].estimate = poses[k];
  }
}

template class Graph<SE2>;
template class Graph<SE3>;

}  // namespace lcv::pose_graph

#include "lcv/pose_graph/solver.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>

#include "block_cache.hpp"
#include "lcv/pose_graph/residual.hpp"
#include "lcv/pose_graph/suitesparse_allocator.hpp"
#include "supernodal.hpp"

namespace lcv::pose_graph {

namespace detail {

// CHOLMOD's state of one solver: its Common, the factor, the matrix header over the solver's own
// arrays, and the retained blocks of its numeric phase.
struct CholmodState {
  cholmod_common common{};
  cholmod_factor* factor = nullptr;
  cholmod_sparse matrix{};
  BlockCache cache;
  SupernodalFactorization supernodal;
  bool started = false;

  CholmodState() noexcept {
    install_suitesparse_allocator();
    started = cholmod_start(&common) != 0;
    common.print = 0;  // lib/ never prints: errors come back as Status
    common.itype = CHOLMOD_INT;
    common.final_asis = 1;  // leave the factor as computed (no conversion, no reallocation)
  }
  CholmodState(const CholmodState&) = delete;
  CholmodState& operator=(const CholmodState&) = delete;
  ~CholmodState() {
    if (factor != nullptr) {
      cholmod_free_factor(&factor, &common);
    }
    if (started) {
      cholmod_finish(&common);
    }
  }
};

}  // namespace detail

namespace {

// Levenberg-Marquardt: the damping is diag(H) clamped below by kMinDiagonal (as Ceres's
// min_lm_diagonal), and a solve gives up once lambda exceeds kMaxLambda.
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxLambda = 1e16;
// Factorization::kAuto picks the supernodal factorization when flops / nnz(L) reaches this value
// (CHOLMOD's own supernodal_switch is 40). Measured on this machine (docs/pose_graph.md): at 52
// (parking-garage) simplicial LDL' was 15 % faster, at 259 (sphere2500) supernodal was 4x faster;
// every 2D benchmark (17..35) is 3-6x faster simplicial.
constexpr double kSupernodalFlopsPerNonzero = 120.0;

template <class Pose>
using Tangent = typename Pose::Tangent;
template <class Pose>
using Square = Eigen::Matrix<double, Pose::kDoF, Pose::kDoF>;

// The error of one edge, padded to the pose's DoF (position edges use the first two rows; their
// information matrix is zero elsewhere), with optional Jacobians.
template <class Pose>
void edge_error(const Graph<Pose>& graph, const Edge<Pose>& edge, Tangent<Pose>* error,
                Square<Pose>* jacobian_from, Square<Pose>* jacobian_to) noexcept {
  const Pose& from = graph.estimate(edge.from);
  const Pose& to = graph.estimate(edge.to);
  if constexpr (std::is_same_v<Pose, SE2>) {
    if (edge.type == EdgeType::kPosition) {
      Eigen::Vector2d position_error_value;
      error->setZero();
      if (jacobian_from == nullptr) {
        position_error(from, to, edge.position, &position_error_value, nullptr, nullptr);
      } else {
        Eigen::Matrix<double, 2, 3> j_from;
        Eigen::Matrix<double, 2, 3> j_to;
        position_error(from, to, edge.position, &position_error_value, &j_from, &j_to);
        jacobian_from->setZero();
        jacobian_to->setZero();
        jacobian_from->template topRows<2>() = j_from;
        jacobian_to->template topRows<2>() = j_to;
      }
      error->template head<2>() = position_error_value;
      return;
    }
  }
  relative_pose_error(from, to, edge.measurement, error, jacobian_from, jacobian_to);
}

bool kernel_applies(const Options& options, const EdgeKind kind) noexcept {
  return options.kernel != RobustKernel::kNone &&
         (kind == EdgeKind::kLoop || options.kernel_on_odometry);
}

int ordering_method(Ordering ordering) noexcept {
  switch (ordering) {
    case Ordering::kAmd:
      return CHOLMOD_AMD;
    case Ordering::kNestedDissection:
      return CHOLMOD_METIS;
    case Ordering::kAutomatic:
      break;
  }
  return CHOLMOD_AMD;
}

}  // namespace

bool is_converged(TerminationReason reason) noexcept {
  return reason == TerminationReason::kNoFreeNodes ||
         reason == TerminationReason::kGradientTolerance ||
         reason == TerminationReason::kFunctionTolerance ||
         reason == TerminationReason::kStepTolerance;
}

const char* termination_name(TerminationReason reason) noexcept {
  switch (reason) {
    case TerminationReason::kNotRun:
      return "not run";
    case TerminationReason::kNoFreeNodes:
      return "no free nodes";
    case TerminationReason::kGradientTolerance:
      return "gradient tolerance";
    case TerminationReason::kFunctionTolerance:
      return "function tolerance";
    case TerminationReason::kStepTolerance:
      return "step tolerance";
    case TerminationReason::kMaxIterations:
      return "max iterations";
    case TerminationReason::kDampingExhausted:
      return "damping exhausted";
    case TerminationReason::kNumericalFailure:
      return "numerical failure";
  }
  return "unknown";
}

template <class Pose>
Solver<Pose>::Solver() noexcept = default;

template <class Pose>
Solver<Pose>::~Solver() = default;

template <class Pose>
std::uint64_t Solver<Pose>::now() const noexcept {
  return options_.clock();
}

template <class Pose>
typename Solver<Pose>::Cost Solver<Pose>::evaluate(const Graph<Pose>& graph,
                                                   const Options& options) noexcept {
  Cost total;
  Tangent<Pose> error;
  for (std::size_t k = 0; k < graph.edge_count(); ++k) {
    const Edge<Pose>& edge = graph.edge(k);
    edge_error<Pose>(graph, edge, &error, nullptr, nullptr);
    const double chi2 = error.dot(edge.information * error);
    total.chi2 += chi2;
    total.cost += kernel_applies(options, edge.kind)
                      ? evaluate_kernel(options.kernel, options.kernel_width, chi2).cost
                      : chi2;
  }
  return total;
}

template <class Pose>
Status Solver<Pose>::init(const Graph<Pose>& graph, const Options& options) {
  if (options.max_iterations < 0 || !(options.function_tolerance >= 0.0) ||
      !(options.gradient_tolerance >= 0.0) || !(options.step_tolerance >= 0.0) ||
      !(options.initial_lambda > 0.0) || !(options.kernel_width > 0.0) ||
      options.reserve_loop_band < 0 || options.reserve_loop_band > Options::kMaxReserveLoopBand ||
      options.reserve_nodes > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ||
      options.reserve_loop_length >
          static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return Status::error(StatusCode::kInvalidArgument,
                         "pose graph solver: options out of range (max_iterations >= 0, "
                         "tolerances >= 0, initial_lambda > 0, kernel_width > 0, "
                         "reserve_loop_band 0..%d, reserve_nodes and reserve_loop_length < 2^31)",
                         Options::kMaxReserveLoopBand);
  }
  options_ = options;
  initialised_ = false;
  cholmod_ = std::make_unique<detail::CholmodState>();
  if (!cholmod_->started) {
    return Status::error(StatusCode::kInternal, "pose graph solver: cholmod_start failed");
  }
  init_times_ = StageTimes{};
  const std::uint64_t start = now();
  LCV_RETURN_IF_ERROR(build(graph, &init_times_));
  init_times_.total_us = now() - start;
  initialised_ = true;
  return Status();
}

template <class Pose>
void Solver<Pose>::find_unanchored_part(const Graph<Pose>& graph) noexcept {
  // Union-find over every edge: a connected part without a fixed node has a free gauge (H is
  // singular there). Gauss-Newton's factorization fails on it; Levenberg-Marquardt's damping
  // would hide it and "solve" by moving the part arbitrarily, so solve() refuses it for both.
  // Precondition: parent_ and anchored_ hold at least node_count() entries (build sizes them).
  const std::size_t node_count = graph.node_count();
  std::int32_t* const parent = parent_.data();
  char* const anchored = anchored_.data();
  for (std::size_t node = 0; node < node_count; ++node) {
    parent[node] = static_cast<std::int32_t>(node);
    anchored[node] = 0;
  }
  const auto root = [parent](std::int32_t node) {
    while (parent[node] != node) {
      parent[node] = parent[parent[node]];
      node = parent[node];
    }
    return node;
  };
  for (std::size_t k = 0; k < graph.edge_count(); ++k) {
    const Edge<Pose>& edge = graph.edge(k);
    const std::int32_t a = root(edge.from);
    const std::int32_t b = root(edge.to);
    if (a != b) {
      parent[std::max(a, b)] = std::min(a, b);
    }
  }
  for (std::size_t node = 0; node < node_count; ++node) {
    if (graph.fixed(static_cast<NodeIndex>(node))) {
      anchored[root(static_cast<std::int32_t>(node))] = 1;
    }
  }
  unanchored_node_ = -1;
  unanchored_part_size_ = 0;
  for (std::size_t node = 0; node < node_count; ++node) {
    const std::int32_t part = root(static_cast<std::int32_t>(node));
    if (anchored[part] == 0) {
      if (unanchored_node_ < 0) {
        unanchored_node_ = static_cast<NodeIndex>(node);
      }
      if (part == root(static_cast<std::int32_t>(unanchored_node_))) {
        ++unanchored_part_size_;
      }
    }
  }
}

template <class Pose>
Status Solver<Pose>::build(const Graph<Pose>& graph, StageTimes* times) {
  const std::uint64_t structure_start = now();
  cholmod_common& common = cholmod_->common;
  if (cholmod_->factor != nullptr) {
    cholmod_free_factor(&cholmod_->factor, &common);
  }
  cholmod_->cache.release();
  analysed_graph_ = &graph;
  analysed_version_ = graph.structure_version();
  analysed_layout_ = graph.layout_version();

  // The analysed nodes: the graph's, then the reserved ones (free, joined to their predecessor).
  const std::size_t node_count = graph.node_count();
  const std::size_t reserve = std::min(
      options_.reserve_nodes, graph.node_capacity() - std::min(graph.node_capacity(), node_count));
  const std::size_t pattern_nodes = node_count + reserve;
  analysed_nodes_ = node_count;
  pattern_nodes_ = pattern_nodes;
  block_of_node_.assign(pattern_nodes, -1);
  std::vector<std::int32_t> free_index(pattern_nodes, -1);
  std::size_t free_count = 0;
  for (std::size_t node = 0; node < pattern_nodes; ++node) {
    if (node >= node_count || !graph.fixed(static_cast<NodeIndex>(node))) {
      free_index[node] = static_cast<std::int32_t>(free_count++);
    }
  }
  block_count_ = free_count;
  graph_free_blocks_ = free_count - reserve;
  parent_.assign(pattern_nodes, 0);
  anchored_.assign(pattern_nodes, 0);
  find_unanchored_part(graph);
  backup_.assign(pattern_nodes, Pose());
  if (free_count == 0) {
    node_of_block_.clear();
    entries_.clear();
    block_start_.assign(1, 0);
    column_pointers_.assign(1, 0);
    row_indices_.clear();
    values_.clear();
    gradient_.clear();
    step_.clear();
    saved_diagonal_.clear();
    scalar_diagonal_.clear();
    diagonal_index_.clear();
    off_diagonal_index_.assign(graph.edge_count() * kDoF * kDoF, -1);
    analysed_edges_ = graph.edge_count();
    times->structure_us += now() - structure_start;
    return Status();
  }

  // Node-graph adjacency of the free nodes (unpermuted), as sorted unique pairs (low, high): the
  // graph's edges, the reserved nodes' chain, the neighbourhoods of the loop edges.
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  const int band = options_.reserve_loop_band;
  pairs.reserve(graph.edge_count() + reserve);
  const auto add_pair = [&](std::size_t from, std::size_t to) {
    const std::int32_t a = free_index[from];
    const std::int32_t b = free_index[to];
    if (a >= 0 && b >= 0 && a != b) {
      pairs.emplace_back(std::min(a, b), std::max(a, b));
    }
  };
  // A loop (lo, hi) predicts that its revisit goes on: the blocks (hi + k, lo + k) (same
  // direction) and (hi + k, lo - k) (opposite direction) for k up to min(reserve,
  // reserve_loop_length) + band, each line widened to the offsets within +-band. Lines as (kind,
  // offset, first hi, last hi) segments, merged, so that a revisit of many loops costs its line
  // once.
  struct Segment {
    int kind;  // 0: hi - lo = key (same direction); 1: hi + lo = key (opposite)
    std::ptrdiff_t key;
    std::ptrdiff_t first;
    std::ptrdiff_t last;
    bool operator<(const Segment& other) const noexcept {
      return std::tie(kind, key, first, last) <
             std::tie(other.kind, other.key, other.first, other.last);
    }
  };
  std::vector<Segment> segments;
  for (std::size_t k = 0; k < graph.edge_count(); ++k) {
    const Edge<Pose>& edge = graph.edge(k);
    add_pair(static_cast<std::size_t>(edge.from), static_cast<std::size_t>(edge.to));
    if (band > 0 && edge.kind == EdgeKind::kLoop) {
      const auto lo = static_cast<std::ptrdiff_t>(std::min(edge.from, edge.to));
      const auto hi = static_cast<std::ptrdiff_t>(std::max(edge.from, edge.to));
      // Only where the next loops can appear: at the newest nodes and the reserved ones (an
      // online map's loops join the frame being processed to an older one). A line that ended
      // before them is not continued.
      const std::ptrdiff_t first = std::max(hi - band, static_cast<std::ptrdiff_t>(node_count) -
                                                           static_cast<std::ptrdiff_t>(band) - 1);
      const std::ptrdiff_t last =
          hi + static_cast<std::ptrdiff_t>(std::min(reserve, options_.reserve_loop_length)) + band;
      if (first > last) {
        continue;
      }
      for (std::ptrdiff_t offset = -band; offset <= band; ++offset) {
        segments.push_back(Segment{0, hi - lo + offset, first, last});
        segments.push_back(Segment{1, hi + lo + offset, first, last});
      }
    }
  }
  std::sort(segments.begin(), segments.end());
  const auto limit = static_cast<std::ptrdiff_t>(pattern_nodes);
  for (std::size_t first = 0; first < segments.size();) {
    Segment merged = segments[first];
    std::size_t next = first + 1;
    while (next < segments.size() && segments[next].kind == merged.kind &&
           segments[next].key == merged.key && segments[next].first <= merged.last + 1) {
      merged.last = std::max(merged.last, segments[next].last);
      ++next;
    }
    for (std::ptrdiff_t high = std::max<std::ptrdiff_t>(merged.first, 0);
         high <= merged.last && high < limit; ++high) {
      const std::ptrdiff_t low = merged.kind == 0 ? high - merged.key : merged.key - high;
      if (low >= 0 && low < limit) {
        add_pair(static_cast<std::size_t>(high), static_cast<std::size_t>(low));
      }
    }
    first = next;
  }
  for (std::size_t node = std::max<std::size_t>(node_count, 1); node < pattern_nodes; ++node) {
    add_pair(node - 1, node);
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  times->structure_us += now() - structure_start;

  // Fill-reducing ordering of the node graph (CHOLMOD analysis of the block pattern, postordered).
  const std::uint64_t ordering_start = now();
  const auto block_count_int = static_cast<std::int32_t>(free_count);
  cholmod_sparse* block_pattern = cholmod_allocate_sparse(
      free_count, free_count, pairs.size() + free_count, 1, 1, 1, CHOLMOD_PATTERN, &common);
  if (block_pattern == nullptr) {
    return Status::error(StatusCode::kInternal,
                         "pose graph solver: CHOLMOD could not allocate the node pattern (%zu "
                         "nodes)",
                         free_count);
  }
  {
    // Upper triangle by columns: pairs sorted by (low, high) -> count per high column.
    auto* column_start = static_cast<std::int32_t*>(block_pattern->p);
    auto* rows = static_cast<std::int32_t*>(block_pattern->i);
    std::vector<std::int32_t> counts(free_count + 1, 0);
    for (const auto& pair : pairs) {
      ++counts[static_cast<std::size_t>(pair.second)];
    }
    column_start[0] = 0;
    for (std::size_t column = 0; column < free_count; ++column) {
      column_start[column + 1] = column_start[column] + counts[column] + 1;
    }
    std::vector<std::int32_t> fill(column_start, column_start + free_count);
    for (const auto& pair : pairs) {
      rows[fill[static_cast<std::size_t>(pair.second)]++] = pair.first;
    }
    for (std::int32_t column = 0; column < block_count_int; ++column) {
      rows[fill[static_cast<std::size_t>(column)]++] = column;  // diagonal last: rows sorted
    }
  }
  common.supernodal = CHOLMOD_SIMPLICIAL;
  common.postorder = 1;
  if (options_.ordering == Ordering::kAutomatic) {
    common.nmethods = 0;
  } else {
    common.nmethods = 1;
    common.method[0].ordering = ordering_method(options_.ordering);
  }
  cholmod_factor* block_factor = cholmod_analyze(block_pattern, &common);
  cholmod_free_sparse(&block_pattern, &common);
  if (block_factor == nullptr || common.status < CHOLMOD_OK) {
    if (block_factor != nullptr) {
      cholmod_free_factor(&block_factor, &common);
    }
    return Status::error(StatusCode::kInternal,
                         "pose graph solver: CHOLMOD could not order the node graph (status %d)",
                         common.status);
  }
  const double block_flops = common.fl;
  const double block_nonzeros = common.lnz;
  node_of_block_.assign(free_count, -1);
  {
    std::vector<std::int32_t> node_of_free(free_count, -1);
    for (std::size_t node = 0; node < pattern_nodes; ++node) {
      if (free_index[node] >= 0) {
        node_of_free[static_cast<std::size_t>(free_index[node])] = static_cast<std::int32_t>(node);
      }
    }
    const auto* permutation = static_cast<const std::int32_t*>(block_factor->Perm);
    for (std::size_t position = 0; position < free_count; ++position) {
      const std::int32_t node = node_of_free[static_cast<std::size_t>(permutation[position])];
      node_of_block_[position] = node;
      block_of_node_[static_cast<std::size_t>(node)] = static_cast<std::int32_t>(position);
    }
    // The pairs in permuted blocks, (low, high).
    for (auto& pair : pairs) {
      const std::int32_t a = block_of_node_[static_cast<std::size_t>(
          node_of_free[static_cast<std::size_t>(pair.first)])];
      const std::int32_t b = block_of_node_[static_cast<std::size_t>(
          node_of_free[static_cast<std::size_t>(pair.second)])];
      pair = {std::min(a, b), std::max(a, b)};
    }
  }
  cholmod_free_factor(&block_factor, &common);
  times->ordering_us += now() - ordering_start;

  // Supernodal or simplicial: flops / nnz(L) >= kSupernodalFlopsPerNonzero, estimated from the
  // node-level analysis: a D x D block multiplies flops by D^3 and nonzeros by D^2.
  bool supernodal = false;
  switch (options_.factorization) {
    case Factorization::kSupernodal:
      supernodal = true;
      break;
    case Factorization::kSimplicial:
      supernodal = false;
      break;
    case Factorization::kAuto:
      supernodal =
          block_nonzeros > 0.0 &&
          static_cast<double>(kDoF) * block_flops / block_nonzeros >= kSupernodalFlopsPerNonzero;
      break;
  }
  const std::uint64_t pattern_start = now();
  LCV_RETURN_IF_ERROR(build_pattern(graph, pairs, supernodal));
  times->structure_us += now() - pattern_start;
  const std::uint64_t symbolic_start = now();
  LCV_RETURN_IF_ERROR(analyse(supernodal));
  times->symbolic_us += now() - symbolic_start;
  return Status();
}

template <class Pose>
Status Solver<Pose>::build_pattern(const Graph<Pose>& graph,
                                   const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs,
                                   bool lower_triangle) {
  constexpr int kD = kDoF;
  lower_triangle_ = lower_triangle;
  const std::size_t blocks = block_count_;
  // Off-diagonal blocks of each block column of the stored triangle (permuted blocks).
  std::vector<std::pair<std::int32_t, std::int32_t>>& entries = entries_;  // (column, row)
  entries.clear();
  entries.reserve(pairs.size());
  for (const auto& pair : pairs) {
    entries.emplace_back(lower_triangle ? pair.first : pair.second,
                         lower_triangle ? pair.second : pair.first);
  }
  std::sort(entries.begin(), entries.end());
  std::vector<std::int32_t>& block_start = block_start_;  // into entries, per block column
  block_start.assign(blocks + 1, 0);
  for (const auto& entry : entries) {
    ++block_start[static_cast<std::size_t>(entry.first) + 1];
  }
  for (std::size_t column = 0; column < blocks; ++column) {
    block_start[column + 1] += block_start[column];
  }

  const std::size_t variables = blocks * kD;
  column_pointers_.assign(variables + 1, 0);
  for (std::size_t column_block = 0; column_block < blocks; ++column_block) {
    const std::int32_t off_diagonal = block_start[column_block + 1] - block_start[column_block];
    for (int b = 0; b < kD; ++b) {
      const std::size_t column = column_block * kD + static_cast<std::size_t>(b);
      const std::int32_t diagonal_part = lower_triangle ? kD - b : b + 1;
      column_pointers_[column + 1] = column_pointers_[column] + off_diagonal * kD + diagonal_part;
    }
  }
  const auto nonzeros = static_cast<std::size_t>(column_pointers_[variables]);
  row_indices_.assign(nonzeros, 0);
  values_.assign(nonzeros, 0.0);
  for (std::size_t column_block = 0; column_block < blocks; ++column_block) {
    const auto first = static_cast<std::size_t>(block_start[column_block]);
    const auto last = static_cast<std::size_t>(block_start[column_block + 1]);
    const auto base = static_cast<std::int32_t>(column_block) * kD;
    for (int b = 0; b < kD; ++b) {
      auto position = static_cast<std::size_t>(
          column_pointers_[column_block * kD + static_cast<std::size_t>(b)]);
      if (lower_triangle) {
        for (int a = b; a < kD; ++a) {
          row_indices_[position++] = base + a;
        }
      }
      for (std::size_t entry = first; entry < last; ++entry) {
        for (int a = 0; a < kD; ++a) {
          row_indices_[position++] = entries[entry].second * kD + a;
        }
      }
      if (!lower_triangle) {
        for (int a = 0; a <= b; ++a) {
          row_indices_[position++] = base + a;
        }
      }
    }
  }

  // Scatter tables: where each entry of a node's and an edge's blocks lands in values_.
  diagonal_index_.assign(blocks * kD * kD, -1);
  scalar_diagonal_.assign(variables, 0);
  for (std::size_t block = 0; block < blocks; ++block) {
    const std::int32_t off_diagonal = block_start[block + 1] - block_start[block];
    for (int a = 0; a < kD; ++a) {
      for (int b = a; b < kD; ++b) {
        std::int32_t index = 0;
        if (lower_triangle) {
          // H(block a, block b) stored as H(b, a) in column a: rows a..D-1 first.
          index = column_pointers_[block * kD + static_cast<std::size_t>(a)] + (b - a);
        } else {
          index =
              column_pointers_[block * kD + static_cast<std::size_t>(b)] + off_diagonal * kD + a;
        }
        diagonal_index_[(block * kD + static_cast<std::size_t>(a)) * kD +
                        static_cast<std::size_t>(b)] = index;
        if (a == b) {
          scalar_diagonal_[block * kD + static_cast<std::size_t>(a)] = index;
        }
      }
    }
  }
  // A graph that grows into the headroom appends scatter entries up to its edge capacity.
  const bool headroom = options_.reserve_nodes > 0 || options_.reserve_loop_band > 0;
  if (headroom) {
    off_diagonal_index_.reserve(graph.edge_capacity() * kD * kD);
  }
  off_diagonal_index_.assign(graph.edge_count() * kD * kD, -1);
  for (std::size_t k = 0; k < graph.edge_count(); ++k) {
    if (!scatter_edge(graph, k)) {
      return Status::error(StatusCode::kInternal,
                           "pose graph solver: edge %zu is missing from its own pattern", k);
    }
  }
  analysed_edges_ = graph.edge_count();
  gradient_.assign(variables, 0.0);
  step_.assign(variables, 0.0);
  saved_diagonal_.assign(variables, 0.0);

  cholmod_sparse& matrix = cholmod_->matrix;
  matrix = cholmod_sparse{};
  matrix.nrow = variables;
  matrix.ncol = variables;
  matrix.nzmax = nonzeros;
  matrix.p = column_pointers_.data();
  matrix.i = row_indices_.data();
  matrix.nz = nullptr;
  matrix.x = values_.data();
  matrix.z = nullptr;
  matrix.stype = lower_triangle ? -1 : 1;
  matrix.itype = CHOLMOD_INT;
  matrix.xtype = CHOLMOD_REAL;
  matrix.dtype = CHOLMOD_DOUBLE;
  matrix.sorted = 1;
  matrix.packed = 1;
  return Status();
}

template <class Pose>
std::int32_t Solver<Pose>::stored_index(std::int32_t row_block, int a, std::int32_t column_block,
                                        int b) const noexcept {
  // Where H(row_block * D + a, column_block * D + b) is stored, for an off-diagonal block of the
  // stored triangle; -1 when the block is not in the pattern.
  constexpr int kD = kDoF;
  const auto column = static_cast<std::size_t>(column_block);
  const auto begin = entries_.begin() + block_start_[column];
  const auto end = entries_.begin() + block_start_[column + 1];
  const auto found = std::lower_bound(begin, end, std::make_pair(column_block, row_block));
  if (found == end || found->second != row_block) {
    return -1;
  }
  const auto rank = static_cast<std::int32_t>(found - begin);
  const std::int32_t start = column_pointers_[column * kD + static_cast<std::size_t>(b)];
  return lower_triangle_ ? start + (kD - b) + rank * kD + a : start + rank * kD + a;
}

template <class Pose>
bool Solver<Pose>::scatter_edge(const Graph<Pose>& graph, std::size_t k) noexcept {
  constexpr int kD = kDoF;
  const Edge<Pose>& edge = graph.edge(k);
  const std::int32_t bi = block_of_node_[static_cast<std::size_t>(edge.from)];
  const std::int32_t bj = block_of_node_[static_cast<std::size_t>(edge.to)];
  std::int32_t* const index = &off_diagonal_index_[k * kD * kD];
  if (bi < 0 || bj < 0) {
    std::fill(index, index + kD * kD, -1);
    return true;
  }
  // H(bi*D + a, bj*D + b) lives at (bi, bj) when that block is in the stored triangle, else at
  // its mirror (bj*D + b, bi*D + a).
  const bool direct = lower_triangle_ ? bi > bj : bi < bj;
  for (int a = 0; a < kD; ++a) {
    for (int b = 0; b < kD; ++b) {
      const std::int32_t position =
          direct ? stored_index(bi, a, bj, b) : stored_index(bj, b, bi, a);
      if (position < 0) {
        return false;
      }
      index[a * kD + b] = position;
    }
  }
  return true;
}

template <class Pose>
bool Solver<Pose>::extend(const Graph<Pose>& graph) noexcept {
  // Only growth by appending, into the reserved nodes and the analysed blocks.
  constexpr int kD = kDoF;
  const std::size_t node_count = graph.node_count();
  const std::size_t edge_count = graph.edge_count();
  if (&graph != analysed_graph_ || graph.layout_version() != analysed_layout_ ||
      node_count < analysed_nodes_ || node_count > pattern_nodes_ || edge_count < analysed_edges_ ||
      edge_count * kD * kD > off_diagonal_index_.capacity()) {
    return false;
  }
  // Appended nodes are free (add_node; fixing one changes layout_version()): each takes the
  // reserved variable it was analysed with.
  const std::size_t filled = analysed_edges_;
  off_diagonal_index_.resize(edge_count * kD * kD);  // within the capacity: no allocation
  for (std::size_t k = filled; k < edge_count; ++k) {
    if (!scatter_edge(graph, k)) {
      off_diagonal_index_.resize(filled * kD * kD);
      return false;
    }
  }
  graph_free_blocks_ += node_count - analysed_nodes_;
  analysed_nodes_ = node_count;
  analysed_edges_ = edge_count;
  analysed_version_ = graph.structure_version();
  find_unanchored_part(graph);
  return true;
}

template <class Pose>
Status Solver<Pose>::analyse(bool supernodal) {
  cholmod_common& common = cholmod_->common;
  // The variables are already in the fill-reducing order: analyse in the natural order, without
  // postordering, so that cholmod_factorize uses our matrix in place (no permuted copy per call).
  common.nmethods = 1;
  common.method[0].ordering = CHOLMOD_NATURAL;
  common.postorder = 0;
  common.supernodal = supernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
  cholmod_->factor = cholmod_analyze(&cholmod_->matrix, &common);
  if (cholmod_->factor == nullptr || common.status < CHOLMOD_OK) {
    return Status::error(StatusCode::kInternal,
                         "pose graph solver: CHOLMOD symbolic analysis failed (status %d, %zu "
                         "variables)",
                         common.status, gradient_.size());
  }
  const cholmod_factor& factor = *cholmod_->factor;
  if (factor.ordering != CHOLMOD_NATURAL || (factor.is_super != 0) != supernodal) {
    return Status::error(StatusCode::kInternal,
                         "pose graph solver: CHOLMOD returned ordering %d, supernodal %d; "
                         "expected the natural ordering",
                         factor.ordering, factor.is_super);
  }
  supernodal_ = supernodal;
  // First factorization: an identity with the pattern of H creates CHOLMOD's numeric factor and
  // workspaces, and leaves the per-call temporary in the retained blocks.
  std::fill(values_.begin(), values_.end(), 0.0);
  for (const std::int32_t index : scalar_diagonal_) {
    values_[static_cast<std::size_t>(index)] = 1.0;
  }
  // The first factorization is CHOLMOD's own (it creates the numeric storage of the factor);
  // later supernodal ones are lcv's (supernodal.hpp), over the same storage.
  bool positive_definite = false;
  use_own_supernodal_ = false;
  LCV_RETURN_IF_ERROR(factorize(&positive_definite));
  if (supernodal) {
    cholmod_->supernodal.prepare(*cholmod_->factor);
    use_own_supernodal_ = true;
    LCV_RETURN_IF_ERROR(factorize(&positive_definite));
  }
  if (!positive_definite) {
    return Status::error(StatusCode::kInternal,
                         "pose graph solver: CHOLMOD rejected the identity as not positive "
                         "definite");
  }
  return Status();
}

template <class Pose>
Status Solver<Pose>::factorize(bool* positive_definite) {
  cholmod_common& common = cholmod_->common;
  if (use_own_supernodal_) {
    const std::int64_t failed = cholmod_->supernodal.factorize(cholmod_->matrix, cholmod_->factor);
    *positive_definite = failed < 0;
    last_failed_node_ = -1;
    if (failed >= 0) {
      const auto block = static_cast<std::size_t>(failed) / static_cast<std::size_t>(kDoF);
      last_failed_node_ = block < node_of_block_.size() ? node_of_block_[block] : -1;
    }
    return Status();
  }
  int ok = 0;
  {
    const detail::BlockCacheScope scope(cholmod_->cache);
    ok = cholmod_factorize(&cholmod_->matrix, cholmod_->factor, &common);
  }
  const cholmod_factor& factor = *cholmod_->factor;
  std::int64_t failed_column = -1;
  if (common.status == CHOLMOD_NOT_POSDEF) {
    failed_column = static_cast<std::int64_t>(factor.minor);
  } else if (ok == 0 || common.status < CHOLMOD_OK) {
    return Status::error(StatusCode::kInternal,
                         "pose graph solver: CHOLMOD numeric factorization failed (status %d)",
                         common.status);
  } else if (factor.is_super == 0) {
    // Simplicial LDL' (or LL'): CHOLMOD accepts any non-zero pivot; H must be positive definite.
    const auto* column_start = static_cast<const std::int32_t*>(factor.p);
    const auto* values = static_cast<const double*>(factor.x);
    for (std::size_t column = 0; column < factor.n; ++column) {
      const double pivot = values[column_start[column]];
      if (!(pivot > 0.0) || !std::isfinite(pivot)) {
        failed_column = static_cast<std::int64_t>(column);
        break;
      }
    }
  }
  *positive_definite = failed_column < 0;
  last_failed_node_ = -1;
  if (failed_column >= 0) {
    const auto block = static_cast<std::size_t>(failed_column) / static_cast<std::size_t>(kDoF);
    last_failed_node_ = block < node_of_block_.size() ? node_of_block_[block] : -1;
  }
  return Status();
}

template <class Pose>
void Solver<Pose>::linearize(const Graph<Pose>& graph, Cost* cost) noexcept {
  constexpr int kD = kDoF;
  std::fill(values_.begin(), values_.end(), 0.0);
  std::fill(gradient_.begin(), gradient_.end(), 0.0);
  Cost total;
  Tangent<Pose> error;
  Square<Pose> jacobian_from;
  Square<Pose> jacobian_to;
  double* const values = values_.data();
  double* const gradient = gradient_.data();
  if (graph_free_blocks_ < block_count_) {
    // Reserved nodes not yet in the graph: H = I there (their blocks to others stay 0), g = 0.
    const auto node_count = static_cast<std::int32_t>(graph.node_count());
    for (std::size_t block = 0; block < block_count_; ++block) {
      if (node_of_block_[block] >= node_count) {
        for (int a = 0; a < kD; ++a) {
          values[scalar_diagonal_[block * kD + static_cast<std::size_t>(a)]] = 1.0;
        }
      }
    }
  }
  for (std::size_t k = 0; k < graph.edge_count(); ++k) {
    const Edge<Pose>& edge = graph.edge(k);
    const std::int32_t bi = block_of_node_[static_cast<std::size_t>(edge.from)];
    const std::int32_t bj = block_of_node_[static_cast<std::size_t>(edge.to)];
    if (bi < 0 && bj < 0) {
      edge_error<Pose>(graph, edge, &error, nullptr, nullptr);
      const double chi2 = error.dot(edge.information * error);
      total.chi2 += chi2;
      total.cost += kernel_applies(options_, edge.kind)
                        ? evaluate_kernel(options_.kernel, options_.kernel_width, chi2).cost
                        : chi2;
      continue;
    }
    edge_error<Pose>(graph, edge, &error, &jacobian_from, &jacobian_to);
    const Tangent<Pose> weighted_error = edge.information * error;
    const double chi2 = error.dot(weighted_error);
    double weight = 1.0;
    total.chi2 += chi2;
    if (kernel_applies(options_, edge.kind)) {
      const KernelValue kernel = evaluate_kernel(options_.kernel, options_.kernel_width, chi2);
      total.cost += kernel.cost;
      weight = kernel.weight;
    } else {
      total.cost += chi2;
    }
    const Square<Pose> information = weight * edge.information;
    const Tangent<Pose> rhs = weight * weighted_error;
    if (bi >= 0) {
      const Square<Pose> information_j = information * jacobian_from;
      const Square<Pose> block = jacobian_from.transpose() * information_j;
      const std::int32_t* index = &diagonal_index_[static_cast<std::size_t>(bi) * kD * kD];
      for (int a = 0; a < kD; ++a) {
        for (int b = a; b < kD; ++b) {
          values[index[a * kD + b]] += block(a, b);
        }
      }
      const Tangent<Pose> g = jacobian_from.transpose() * rhs;
      for (int a = 0; a < kD; ++a) {
        gradient[bi * kD + a] -= g(a);
      }
      if (bj >= 0) {
        const Square<Pose> cross = information_j.transpose() * jacobian_to;  // J_i^T W J_j
        const std::int32_t* cross_index = &off_diagonal_index_[k * kD * kD];
        for (int a = 0; a < kD; ++a) {
          for (int b = 0; b < kD; ++b) {
            values[cross_index[a * kD + b]] += cross(a, b);
          }
        }
      }
    }
    if (bj >= 0) {
      const Square<Pose> block = jacobian_to.transpose() * information * jacobian_to;
      const std::int32_t* index = &diagonal_index_[static_cast<std::size_t>(bj) * kD * kD];
      for (int a = 0; a < kD; ++a) {
        for (int b = a; b < kD; ++b) {
          values[index[a * kD + b]] += block(a, b);
        }
      }
      const Tangent<Pose> g = jacobian_to.transpose() * rhs;
      for (int a = 0; a < kD; ++a) {
        gradient[bj * kD + a] -= g(a);
      }
    }
  }
  *cost = total;
}

template <class Pose>
void Solver<Pose>::solve_factor() noexcept {
  const cholmod_factor& factor = *cholmod_->factor;
  double* const x = step_.data();
  std::copy(gradient_.begin(), gradient_.end(), step_.begin());
  const auto* values = static_cast<const double*>(factor.x);
  if (factor.is_super != 0) {
    // Supernodal LL': supernode s holds columns super[s]..super[s+1]-1, its rows s[pi[s]..], its
    // values column-major (nsrow x nscol) at x[px[s]].
    const auto* super = static_cast<const std::int32_t*>(factor.super);
    const auto* row_start = static_cast<const std::int32_t*>(factor.pi);
    const auto* value_start = static_cast<const std::int32_t*>(factor.px);
    const auto* rows = static_cast<const std::int32_t*>(factor.s);
    const auto supernodes = static_cast<std::int32_t>(factor.nsuper);
    for (std::int32_t s = 0; s < supernodes; ++s) {
      const std::int32_t first = super[s];
      const std::int32_t columns = super[s + 1] - first;
      const std::int32_t height = row_start[s + 1] - row_start[s];
      const std::int32_t* supernode_rows = rows + row_start[s];
      const double* block = values + value_start[s];
      for (std::int32_t j = 0; j < columns; ++j) {
        const double* column = block + static_cast<std::ptrdiff_t>(j) * height;
        const double xj = x[first + j] / column[j];
        x[first + j] = xj;
        for (std::int32_t i = j + 1; i < height; ++i) {
          x[supernode_rows[i]] -= column[i] * xj;
        }
      }
    }
    for (std::int32_t s = supernodes - 1; s >= 0; --s) {
      const std::int32_t first = super[s];
      const std::int32_t columns = super[s + 1] - first;
      const std::int32_t height = row_start[s + 1] - row_start[s];
      const std::int32_t* supernode_rows = rows + row_start[s];
      const double* block = values + value_start[s];
      for (std::int32_t j = columns - 1; j >= 0; --j) {
        const double* column = block + static_cast<std::ptrdiff_t>(j) * height;
        double sum = x[first + j];
        for (std::int32_t i = j + 1; i < height; ++i) {
          sum -= column[i] * x[supernode_rows[i]];
        }
        x[first + j] = sum / column[j];
      }
    }
    return;
  }
  // Simplicial: column j holds its diagonal first (D(j) for LDL', L(j,j) for LL'), then nz[j]-1
  // entries below it.
  const auto* column_start = static_cast<const std::int32_t*>(factor.p);
  const auto* rows = static_cast<const std::int32_t*>(factor.i);
  const auto* counts = static_cast<const std::int32_t*>(factor.nz);
  const auto n = static_cast<std::int32_t>(factor.n);
  const bool ll = factor.is_ll != 0;
  for (std::int32_t j = 0; j < n; ++j) {
    const std::int32_t first = column_start[j];
    const std::int32_t last = first + counts[j];
    if (ll) {
      x[j] /= values[first];
    }
    const double xj = x[j];
    for (std::int32_t p = first + 1; p < last; ++p) {
      x[rows[p]] -= values[p] * xj;
    }
  }
  if (!ll) {
    for (std::int32_t j = 0; j < n; ++j) {
      x[j] /= values[column_start[j]];
    }
  }
  for (std::int32_t j = n - 1; j >= 0; --j) {
    const std::int32_t first = column_start[j];
    const std::int32_t last = first + counts[j];
    double sum = x[j];
    for (std::int32_t p = first + 1; p < last; ++p) {
      sum -= values[p] * x[rows[p]];
    }
    x[j] = ll ? sum / values[first] : sum;
  }
}

template <class Pose>
void Solver<Pose>::apply_step(Graph<Pose>& graph) noexcept {
  const auto node_count = static_cast<NodeIndex>(graph.node_count());
  for (std::size_t block = 0; block < block_count_; ++block) {
    const NodeIndex node = node_of_block_[block];
    if (node >= node_count) {
      continue;  // a reserved node (its step is 0)
    }
    const Eigen::Map<const Tangent<Pose>> delta(step_.data() + block * kDoF);
    graph.set_estimate(node, retract(graph.estimate(node), Tangent<Pose>(delta)));
  }
}

template <class Pose>
Status Solver<Pose>::solve(Graph<Pose>& graph, Summary* summary_out) {
  Summary summary;
  const std::uint64_t start = now();
  Status status;
  if (!initialised_) {
    status = Status::error(StatusCode::kFailedPrecondition,
                           "pose graph solver: solve() called before a successful init()");
    if (summary_out != nullptr) {
      *summary_out = summary;
    }
    return status;
  }
  if (&graph != analysed_graph_ || graph.structure_version() != analysed_version_) {
    const std::uint64_t structure_start = now();
    summary.pattern_extended = extend(graph);
    summary.times.structure_us += now() - structure_start;
  }
  if (&graph != analysed_graph_ || graph.structure_version() != analysed_version_) {
    summary.pattern_rebuilt = true;
    status = build(graph, &summary.times);
    if (!status.ok()) {
      initialised_ = false;
      if (summary_out != nullptr) {
        *summary_out = summary;
      }
      return status;
    }
  }
  if (unanchored_node_ >= 0 && graph_free_blocks_ > 0) {
    summary.termination = TerminationReason::kNumericalFailure;
    summary.times.total_us = now() - start;
    if (summary_out != nullptr) {
      *summary_out = summary;
    }
    return Status::error(StatusCode::kNumericalFailure,
                         "pose graph solver: the normal equations are not positive definite at "
                         "node id %lld: its connected part (%zu nodes) has no fixed node, so its "
                         "position is free (fix one node per connected part; refused by "
                         "Gauss-Newton and Levenberg-Marquardt alike)",
                         static_cast<long long>(graph.id(unanchored_node_)), unanchored_part_size_);
  }
  summary.supernodal = supernodal_;
  summary.variables = graph_free_blocks_ * static_cast<std::size_t>(kDoF);
  summary.hessian_nonzeros = values_.size();
  if (cholmod_->factor != nullptr) {
    summary.factor_nonzeros = static_cast<std::size_t>(cholmod_->common.lnz);
    summary.factor_flops = cholmod_->common.fl;
  }

  if (graph_free_blocks_ == 0) {
    const Cost cost = evaluate(graph, options_);
    summary.initial_chi2 = summary.final_chi2 = cost.chi2;
    summary.initial_cost = summary.final_cost = cost.cost;
    summary.termination = TerminationReason::kNoFreeNodes;
    summary.times.total_us = now() - start;
    if (summary_out != nullptr) {
      *summary_out = summary;
    }
    return Status();
  }

  // Gauss-Newton switches to Levenberg-Marquardt damping for the rest of the solve once a step
  // fails to lower the cost (a trust-region safeguard; near the optimum LM's small lambda is
  // Gauss-Newton).
  bool levenberg_marquardt = options_.method == Method::kLevenbergMarquardt;
  std::uint64_t mark = now();
  Cost cost;
  linearize(graph, &cost);
  summary.times.linearize_us += now() - mark;
  summary.initial_chi2 = cost.chi2;
  summary.initial_cost = cost.cost;
  double lambda = options_.initial_lambda;
  double lambda_growth = 2.0;
  TerminationReason reason = TerminationReason::kMaxIterations;
  if (!std::isfinite(cost.cost)) {
    reason = TerminationReason::kNumericalFailure;
    status = Status::error(StatusCode::kNumericalFailure,
                           "pose graph solver: the initial cost is not finite (a NaN or infinite "
                           "estimate or measurement)");
  }
  for (int attempt = 0; status.ok() && attempt < options_.max_iterations; ++attempt) {
    double max_gradient = 0.0;
    for (const double value : gradient_) {
      max_gradient = std::max(max_gradient, std::abs(value));
    }
    if (max_gradient <= options_.gradient_tolerance) {
      reason = TerminationReason::kGradientTolerance;
      break;
    }
    if (levenberg_marquardt) {
      for (std::size_t i = 0; i < scalar_diagonal_.size(); ++i) {
        double& diagonal = values_[static_cast<std::size_t>(scalar_diagonal_[i])];
        saved_diagonal_[i] = diagonal;
        diagonal += lambda * std::max(diagonal, kMinDiagonal);
      }
    }
    mark = now();
    bool positive_definite = false;
    status = factorize(&positive_definite);
    summary.times.factorize_us += now() - mark;
    if (levenberg_marquardt) {
      for (std::size_t i = 0; i < scalar_diagonal_.size(); ++i) {
        values_[static_cast<std::size_t>(scalar_diagonal_[i])] = saved_diagonal_[i];
      }
    }
    if (!status.ok()) {
      reason = TerminationReason::kNumericalFailure;
      break;
    }
    if (!positive_definite) {
      if (!levenberg_marquardt) {
        reason = TerminationReason::kNumericalFailure;
        const long long id =
            last_failed_node_ >= 0 ? static_cast<long long>(graph.id(last_failed_node_)) : -1;
        status = Status::error(StatusCode::kNumericalFailure,
                               "pose graph solver: the normal equations are not positive definite "
                               "at node id %lld: is every connected part of the graph anchored "
                               "by a fixed node?",
                               id);
        break;
      }
      ++summary.rejected_steps;
      lambda *= lambda_growth;
      lambda_growth *= 2.0;
      if (lambda > kMaxLambda) {
        reason = TerminationReason::kDampingExhausted;
        break;
      }
      continue;
    }
    mark = now();
    solve_factor();
    summary.times.solve_us += now() - mark;
    double max_step = 0.0;
    double predicted_decrease = 0.0;  // of the quadratic model: dx^T (b + lambda D dx)
    for (std::size_t i = 0; i < step_.size(); ++i) {
      max_step = std::max(max_step, std::abs(step_[i]));
      predicted_decrease += step_[i] * gradient_[i];
      if (levenberg_marquardt) {
        predicted_decrease +=
            lambda * std::max(saved_diagonal_[i], kMinDiagonal) * step_[i] * step_[i];
      }
    }
    mark = now();
    graph.copy_estimates_to(backup_.data());
    apply_step(graph);
    summary.times.update_us += now() - mark;
    mark = now();
    Cost next;
    linearize(graph, &next);
    summary.times.linearize_us += now() - mark;
    const double decrease = cost.cost - next.cost;
    const bool finite = std::isfinite(next.cost);
    if (!finite || decrease < 0.0) {
      // The step made things worse: undo it.
      mark = now();
      graph.copy_estimates_from(backup_.data());
      summary.times.update_us += now() - mark;
      if (!levenberg_marquardt && finite && -decrease <= options_.function_tolerance * cost.cost) {
        reason = TerminationReason::kFunctionTolerance;  // converged: rounding-level increase
        break;
      }
      ++summary.rejected_steps;
      mark = now();
      linearize(graph, &cost);
      summary.times.linearize_us += now() - mark;
      if (!levenberg_marquardt) {
        levenberg_marquardt = true;  // from now on damped, starting from initial_lambda
        continue;
      }
      lambda *= lambda_growth;
      lambda_growth *= 2.0;
      if (lambda > kMaxLambda) {
        reason = TerminationReason::kDampingExhausted;
        break;
      }
      continue;
    }
    if (levenberg_marquardt) {
      const double ratio = predicted_decrease > 0.0 ? decrease / predicted_decrease : 1.0;
      const double cube = (2.0 * ratio - 1.0) * (2.0 * ratio - 1.0) * (2.0 * ratio - 1.0);
      lambda *= std::max(1.0 / 3.0, 1.0 - cube);
      lambda_growth = 2.0;
    }
    ++summary.iterations;
    const double previous = cost.cost;
    cost = next;
    if (decrease <= options_.function_tolerance * previous) {
      reason = TerminationReason::kFunctionTolerance;
      break;
    }
    if (max_step <= options_.step_tolerance) {
      reason = TerminationReason::kStepTolerance;
      break;
    }
  }
  if (!status.ok() && reason != TerminationReason::kNumericalFailure) {
    reason = TerminationReason::kNumericalFailure;
  }
  // `cost` always describes the estimates the graph holds now (undone steps restore both).
  summary.final_chi2 = cost.chi2;
  summary.final_cost = cost.cost;
  summary.final_lambda = levenberg_marquardt ? lambda : 0.0;
  summary.damped = levenberg_marquardt;
  summary.termination = reason;
  summary.times.total_us = now() - start;
  if (summary_out != nullptr) {
    *summary_out = summary;
  }
  return status;
}

template class Solver<SE2>;
template class Solver<SE3>;

}  // namespace lcv::pose_graph

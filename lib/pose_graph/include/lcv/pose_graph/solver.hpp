// Solver<Pose>: Gauss-Newton (optionally Levenberg-Marquardt) on a pose graph, with the normal
// equations assembled straight into a compressed-column pattern built once and factorized by
// CHOLMOD, whose symbolic analysis is done once per sparsity pattern.
//
// Contract
// - Minimises sum_k rho(e_k^T Omega_k e_k) over the estimates of the free nodes, with g2o's edge
//   errors (residual.hpp) and the robust kernel of Options (robust_kernel.hpp) on loop edges.
//   Each iteration solves H dx = -g with H = sum J^T w Omega J, g = sum J^T w Omega e (Gauss-Newton
//   for the IRLS-weighted problem; Nocedal & Wright, "Numerical Optimization", eq. 10.23), or
//   (H + lambda diag(H)) dx = -g for Levenberg-Marquardt with Nielsen's damping update (Madsen,
//   Nielsen, Tingleff, "Methods for non-linear least squares problems", 2004, eq. 3.14-3.16).
//   Gauss-Newton undoes a step that raised the cost and continues damped, as Levenberg-Marquardt
//   (Summary::damped), so that a poor initial guess or gross outliers cannot make it diverge.
// - Fixed nodes (Graph::set_fixed) are the gauge: they are not variables. solve() refuses a graph
//   with a connected part that holds no fixed node (kNumericalFailure naming a node id of it), for
//   Gauss-Newton and Levenberg-Marquardt alike (LM's damping would otherwise move the part
//   arbitrarily). Without any fixed node
//   H is singular (a free gauge) and the factorization fails: fix at least one node per connected
//   component.
// - init(graph) allocates: the pattern (about (D^2 + D) / 2 + D^2 per edge nonzeros, as int row
//   indices and double values), the per-edge scatter table (D^2 ints per edge), the CHOLMOD
//   symbolic factor and its numeric storage, and vectors of the variable count. It computes a
//   fill-reducing ordering on the node graph (AMD or METIS nested dissection, Options::ordering),
//   permutes the variables by it, runs CHOLMOD's symbolic analysis on the permuted pattern in the
//   natural order, and factorizes once to create every numeric workspace.
// - solve(graph) on a graph whose structure_version() is unchanged since init allocates nothing:
//   no triplets, no transposes (the pattern is already in CHOLMOD's order and layout), the
//   simplicial factorization is cholmod_factorize on workspaces created in init, the supernodal one
//   is lcv's own numeric pass over CHOLMOD's symbolic supernodes (src/supernodal.hpp, BLAS/LAPACK;
//   CHOLMOD's own makes libgomp allocate), and the triangular solves are lcv's own.
//   tests/pose_graph proves it with the allocation guard. When the structure did change (edges or
//   nodes added, a node fixed), solve first repeats init's work for the new pattern (allocating,
//   reported in Summary::pattern_rebuilt) and is allocation-free again from the next call on.
// - Headroom for a growing graph (an online map: nodes appended as the robot drives, loops as they
//   are verified): with Options::reserve_nodes > 0 the analysed pattern also holds that many nodes
//   beyond the graph's (capped by its node capacity), each joined to its predecessor as odometry
//   would join it, and for every loop edge (lo, hi) the blocks where its revisit's next loops
//   fall: (hi + k, lo + k) (same direction) and (hi + k, lo - k) (opposite direction) for k up to
//   L + band, L = min(reserve_nodes, reserve_loop_length), each line widened to the node offsets
//   within +-band (band = Options::reserve_loop_band; merged per line, so a revisit costs its
//   line once). Lines are kept only from the newest nodes on (hi >= node_count - band - 1): an
//   online map's next loop joins the frame being processed to an older one. A graph that since
//   the analysis only grew by appending (layout_version() unchanged: no node fixed or released)
//   and whose new edges all lie in that pattern is solved on the same analysis: the new nodes
//   take their reserved variables, the new edges their scatter entries, and the call stays
//   allocation-free (Summary::pattern_extended). Anything else re-analyses (pattern_rebuilt),
//   again with the headroom. A reserved node not yet in the graph is a variable with H = I and
//   g = 0, uncoupled (its blocks are zero), so its step is exactly 0 and the solution is that of
//   the graph alone; its cost is O(reserve) per factorization.
// - Cost per iteration: one pass over the edges (O(E D^3)), one numeric Cholesky (CHOLMOD,
//   supernodal or simplicial by Options::factorization; CHOLMOD's flop count is in Summary), two
//   triangular solves O(nnz(L)). Levenberg-Marquardt adds one pass over the edges per rejected
//   step.
// - Time per stage comes from Options::clock, a clock supplied by the caller (lib/ never reads a
//   clock); without it every time in the Summary is 0.
// - Not thread-safe: one solver per thread. Several solvers may live in one process.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "lcv/core/clock.hpp"
#include "lcv/core/status.hpp"
#include "lcv/pose_graph/graph.hpp"
#include "lcv/pose_graph/robust_kernel.hpp"

namespace lcv::pose_graph {

enum class Method : std::uint8_t {
  kGaussNewton,         ///< undamped steps; after a step that raises the cost, damped as LM
  kLevenbergMarquardt,  ///< damped steps, rejected steps raise the damping
};

enum class Factorization : std::uint8_t {
  kAuto,        ///< supernodal when flops / nnz(L) >= 120 (measured crossover, solver.cpp)
  kSupernodal,  ///< supernodal LL' on BLAS (best for dense fill: 3D graphs)
  kSimplicial,  ///< simplicial LDL' (best for sparse fill: 2D graphs)
};

enum class Ordering : std::uint8_t {
  kAutomatic,         ///< CHOLMOD's default strategy: AMD, then METIS if AMD's fill is poor
  kAmd,               ///< approximate minimum degree on the node graph
  kNestedDissection,  ///< METIS nested dissection on the node graph
};

/// Why a solve stopped. Exactly one applies; checked in this order after each iteration.
enum class TerminationReason : std::uint8_t {
  kNotRun,             ///< solve() has not run, or failed before iterating
  kNoFreeNodes,        ///< every node is fixed: nothing to optimise
  kGradientTolerance,  ///< max |g_i| <= Options::gradient_tolerance (before a step)
  kFunctionTolerance,  ///< cost decrease <= Options::function_tolerance * previous cost
  kStepTolerance,      ///< max |dx_i| <= Options::step_tolerance
  kMaxIterations,      ///< Options::max_iterations iterations done
  kDampingExhausted,   ///< Levenberg-Marquardt: lambda exceeded kMaxLambda without a good step
  kNumericalFailure,   ///< H not positive definite, or a non-finite cost (Status says where)
};

/// Short lower-case name, e.g. "function tolerance".
[[nodiscard]] const char* termination_name(TerminationReason reason) noexcept;

/// True when the solve reached a tolerance (gradient, function, step) or had nothing to do (no
/// free nodes); false when it stopped at the iteration cap, exhausted LM's damping, failed or
/// did not run: such an estimate is not a converged solution.
[[nodiscard]] bool is_converged(TerminationReason reason) noexcept;

struct Options {
  Method method = Method::kGaussNewton;
  /// Iteration cap (iterations that changed the estimate, plus rejected LM steps).
  int max_iterations = 100;
  /// Stop when (previous cost - cost) <= function_tolerance * previous cost.
  double function_tolerance = 1e-10;
  /// Stop when max |g_i| <= gradient_tolerance before a step.
  double gradient_tolerance = 1e-12;
  /// Stop when max |dx_i| <= step_tolerance.
  double step_tolerance = 1e-12;
  /// Levenberg-Marquardt: initial lambda (relative to diag(H)).
  double initial_lambda = 1e-5;

  RobustKernel kernel = RobustKernel::kNone;
  /// The kernel's width (Huber delta, Cauchy c, DCS phi), in units of sqrt(chi2) for Huber and
  /// Cauchy and of chi2 for DCS (Agarwal et al.'s phi = 1).
  double kernel_width = 1.0;
  /// Apply the kernel to odometry edges too (default: loop edges only).
  bool kernel_on_odometry = false;

  Factorization factorization = Factorization::kAuto;
  Ordering ordering = Ordering::kAutomatic;

  /// Headroom of the analysis for a graph that grows by appending (see the contract): nodes
  /// beyond the graph's, and the half-width (nodes) of the continuation kept along each loop
  /// edge's revisit (0 ... kMaxReserveLoopBand; 0: none). Both 0: the analysis covers exactly the
  /// graph's pattern.
  std::size_t reserve_nodes = 0;
  int reserve_loop_band = 0;
  /// How far (nodes) each loop's revisit line is continued beyond it (at most reserve_nodes).
  std::size_t reserve_loop_length = 16;
  static constexpr int kMaxReserveLoopBand = 8;

  /// Monotonic microseconds, supplied by the caller (e.g. lcv::port::MonotonicClock::view());
  /// invalid (the default): no timing.
  ClockView clock;
};

/// Microseconds per stage, summed over the solve (0 without Options::clock).
struct StageTimes {
  std::uint64_t structure_us = 0;  ///< pattern and scatter tables (init or rebuild)
  std::uint64_t ordering_us = 0;   ///< fill-reducing ordering of the node graph
  std::uint64_t symbolic_us = 0;   ///< CHOLMOD symbolic analysis + first factorization
  std::uint64_t linearize_us = 0;  ///< errors, Jacobians, assembly of H and g
  std::uint64_t factorize_us = 0;  ///< CHOLMOD numeric factorization
  std::uint64_t solve_us = 0;      ///< triangular solves
  std::uint64_t update_us = 0;     ///< applying the step (and undoing it)
  std::uint64_t total_us = 0;      ///< the whole call
};

struct Summary {
  double initial_chi2 = 0.0;  ///< sum e^T Omega e over all edges, before
  double final_chi2 = 0.0;    ///< the same, after
  double initial_cost = 0.0;  ///< sum rho(e^T Omega e) (= chi2 without a kernel), before
  double final_cost = 0.0;    ///< the same, after
  int iterations = 0;         ///< accepted steps
  int rejected_steps = 0;     ///< Levenberg-Marquardt steps undone
  double final_lambda = 0.0;  ///< Levenberg-Marquardt damping at the end
  bool damped = false;        ///< LM damping was used (always for kLevenbergMarquardt; for
                              ///< kGaussNewton after a step raised the cost)
  TerminationReason termination = TerminationReason::kNotRun;
  bool pattern_rebuilt = false;  ///< the structure changed since init: pattern and analysis redone
  /// The structure grew inside the analysed headroom: the analysis was re-used (no allocation).
  bool pattern_extended = false;
  bool supernodal = false;           ///< CHOLMOD's factor is supernodal
  std::size_t variables = 0;         ///< scalar unknowns (free nodes * DoF)
  std::size_t hessian_nonzeros = 0;  ///< stored triangle of H
  std::size_t factor_nonzeros = 0;   ///< nnz(L), CHOLMOD's count
  double factor_flops = 0.0;         ///< flops of one numeric factorization, CHOLMOD's count
  StageTimes times;
};

namespace detail {
struct CholmodState;
}

template <class Pose>
class Solver {
 public:
  static constexpr int kDoF = Pose::kDoF;

  Solver() noexcept;
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Builds the pattern for `graph`'s current structure and analyses it (allocates, see contract).
  /// Fails with kInvalidArgument for bad options, kNumericalFailure / kInternal when CHOLMOD fails.
  [[nodiscard]] Status init(const Graph<Pose>& graph, const Options& options);

  /// Optimises `graph`'s free estimates in place. Precondition: init succeeded (else
  /// kFailedPrecondition). Returns kNumericalFailure, naming the node, when H is not positive
  /// definite (Gauss-Newton) or the cost is not finite; the graph then holds the best estimate
  /// found. The summary is filled in every case.
  [[nodiscard]] Status solve(Graph<Pose>& graph, Summary* summary);

  /// The chi2 and robust cost of `graph` under `options` (one pass over the edges, no allocation).
  struct Cost {
    double chi2 = 0.0;
    double cost = 0.0;
  };
  [[nodiscard]] static Cost evaluate(const Graph<Pose>& graph, const Options& options) noexcept;

  [[nodiscard]] const Options& options() const noexcept { return options_; }
  /// Time per stage of the last init() (0 without Options::clock).
  [[nodiscard]] const StageTimes& init_times() const noexcept { return init_times_; }

 private:
  [[nodiscard]] Status build(const Graph<Pose>& graph, StageTimes* times);
  /// Re-uses the analysis for a graph that grew inside the headroom; false: re-analyse.
  [[nodiscard]] bool extend(const Graph<Pose>& graph) noexcept;
  void find_unanchored_part(const Graph<Pose>& graph) noexcept;
  [[nodiscard]] Status build_pattern(
      const Graph<Pose>& graph, const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs,
      bool lower_triangle);
  /// Fills edge k's scatter entries; false when its block is not in the analysed pattern.
  [[nodiscard]] bool scatter_edge(const Graph<Pose>& graph, std::size_t k) noexcept;
  [[nodiscard]] std::int32_t stored_index(std::int32_t row_block, int a, std::int32_t column_block,
                                          int b) const noexcept;
  [[nodiscard]] Status analyse(bool supernodal);
  [[nodiscard]] Status factorize(bool* positive_definite);
  void linearize(const Graph<Pose>& graph, Cost* cost) noexcept;
  void solve_factor() noexcept;
  void apply_step(Graph<Pose>& graph) noexcept;
  [[nodiscard]] std::uint64_t now() const noexcept;

  Options options_;
  StageTimes init_times_;
  std::unique_ptr<detail::CholmodState> cholmod_;
  bool initialised_ = false;
  const Graph<Pose>* analysed_graph_ = nullptr;
  std::uint64_t analysed_version_ = 0;
  std::uint64_t analysed_layout_ = 0;
  std::size_t analysed_nodes_ = 0;     // graph nodes at the analysis
  std::size_t analysed_edges_ = 0;     // graph edges whose scatter entries are filled
  std::size_t pattern_nodes_ = 0;      // analysed_nodes_ + the reserved nodes
  std::size_t graph_free_blocks_ = 0;  // blocks of free nodes in the graph (not reserved ones)
  bool supernodal_ = false;
  bool lower_triangle_ = false;
  bool use_own_supernodal_ = false;  // supernodal numeric factorization by lcv (supernodal.hpp)
  NodeIndex last_failed_node_ = -1;  // node of the column where the last factorization failed

  std::size_t block_count_ = 0;              // free nodes, the reserved ones included
  std::vector<std::int32_t> block_of_node_;  // permuted block of each node, -1 when fixed
  std::vector<std::int32_t> node_of_block_;  // a node index >= node_count(): reserved
  // Off-diagonal blocks (column, row) of the stored triangle, sorted; per block column its first.
  std::vector<std::pair<std::int32_t, std::int32_t>> entries_;
  std::vector<std::int32_t> block_start_;
  std::vector<std::int32_t> parent_;  // union-find of find_unanchored_part
  std::vector<char> anchored_;
  // H: the stored triangle (upper for simplicial, lower for supernodal) in compressed columns.
  std::vector<std::int32_t> column_pointers_;
  std::vector<std::int32_t> row_indices_;
  std::vector<double> values_;
  std::vector<std::int32_t> diagonal_index_;      // D*D per block: (a, b) with a <= b -> value
  std::vector<std::int32_t> off_diagonal_index_;  // D*D per edge: (a, b) -> value, or -1
  std::vector<std::int32_t> scalar_diagonal_;     // per variable: index of H(i, i)
  std::vector<double> gradient_;                  // -g, right-hand side
  std::vector<double> step_;
  std::vector<double> saved_diagonal_;
  std::vector<Pose> backup_;
  NodeIndex unanchored_node_ = -1;  // a node of a connected part without a fixed node, or -1
  std::size_t unanchored_part_size_ = 0;
};

using Solver2d = Solver<SE2>;
using Solver3d = Solver<SE3>;

extern template class Solver<SE2>;
extern template class Solver<SE3>;

}  // namespace lcv::pose_graph

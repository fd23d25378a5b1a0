// SuiteSparse's allocator, routed through lcv: how the solver keeps CHOLMOD allocation-free after
// the first factorization of a pattern, and how tests observe it.
//
// Contract
// - install_suitesparse_allocator() points SuiteSparse_config's malloc/calloc/realloc/free at
//   lcv's hook functions (idempotent; the Solver calls it in init). Outside a solver's numeric
//   phase the hooks forward straight to std::malloc/calloc/realloc/free, so every other CHOLMOD
//   user in the process (e.g. Ceres in the benchmark) is unaffected, and blocks allocated before
//   the hooks were installed can still be freed through them.
// - Why the hooks exist: CHOLMOD's supernodal numeric factorization (cholmod_super_numeric) asks
// for
//   one temporary dense block of maxcsize doubles on every call and frees it again. While a solver
//   factorizes, the hooks keep freed blocks in that solver's small fixed table (8 entries) instead
//   of returning them to the heap and hand them back on the next request of a size that fits. So
//   after the first factorization of a pattern, a re-factorization takes no memory from the heap.
// - Counters are process-wide atomics (relaxed): the test reads them around a re-solve.
#pragma once

#include <cstdint>

namespace lcv::pose_graph {

struct SuiteSparseAllocationCounts {
  std::uint64_t requests = 0;          ///< malloc/calloc/realloc calls made by SuiteSparse
  std::uint64_t heap_allocations = 0;  ///< of those, served by the heap (std::malloc/realloc)
  std::uint64_t cache_hits = 0;        ///< of those, served from a solver's retained blocks
  std::uint64_t frees = 0;             ///< free calls of non-null blocks
};

/// Routes SuiteSparse_config's allocation functions through lcv's hooks. Idempotent.
void install_suitesparse_allocator() noexcept;

/// True once install_suitesparse_allocator() has run and SuiteSparse_config still points at the
/// hooks.
[[nodiscard]] bool suitesparse_allocator_installed() noexcept;

/// Counters since the process started.
[[nodiscard]] SuiteSparseAllocationCounts suitesparse_allocation_counts() noexcept;

/// Makes CHOLMOD single-threaded for the whole process, as cv::setNumThreads(1) does for OpenCV
/// (docs/MISSION.md: single-threaded by default, deterministic). Debian's CHOLMOD opens OpenMP
/// parallel regions with a hard-coded num_threads(4) (CHOLMOD_OMP_NUM_THREADS) inside every
/// supernodal factorization; on a loaded 2-core machine that made factorizations 1.5-2x slower.
/// This sets OpenMP's max-active-levels to 0 (every parallel region then runs on the calling
/// thread), found with dlsym so that lcv does not link OpenMP itself. Returns false when the
/// process has no OpenMP runtime (nothing to do). Call it once at start-up, from the application.
bool use_single_threaded_cholmod() noexcept;

}  // namespace lcv::pose_graph

// Internal: lcv's numeric supernodal Cholesky over CHOLMOD's symbolic supernodal factor.
//
// Why: Debian's CHOLMOD opens OpenMP parallel regions inside cholmod_super_numeric, and libgomp
// allocates a team on the heap for every region that runs single-threaded — so CHOLMOD's
// supernodal re-factorization is never allocation-free. This is the same left-looking supernodal
// algorithm (Ng & Peyton, "Block sparse Cholesky algorithms on advanced uniprocessor computers",
// SIAM J. Sci. Comput. 14(5), 1993; CHOLMOD's t_cholmod_super_numeric.c): for each supernode,
// assemble A, subtract the updates of its descendants (BLAS dsyrk + dgemm into one buffer of
// CHOLMOD's maxcsize), factor the diagonal block (LAPACK dpotrf) and solve the rows below it
// (dtrsm). Every workspace is sized in prepare(); factorize() allocates nothing (BLAS/LAPACK
// work in place).
#pragma once

#include <cholmod.h>

#include <cstdint>
#include <vector>

namespace lcv::pose_graph::detail {

class SupernodalFactorization {
 public:
  /// Sizes the workspaces for `factor` (supernodal, natural ordering, numeric storage present).
  void prepare(const cholmod_factor& factor);
  /// Factorizes the lower-triangular CSC matrix `matrix` (stype < 0, the pattern analysed into
  /// `factor`) into factor.x. Returns -1 on success, else the column where the matrix is not
  /// positive definite.
  std::int64_t factorize(const cholmod_sparse& matrix, cholmod_factor* factor) noexcept;

 private:
  std::vector<std::int32_t> supernode_of_column_;
  std::vector<std::int32_t> relative_row_;  // row -> position in the current supernode
  std::vector<std::int32_t> head_;          // descendants waiting to update a supernode
  std::vector<std::int32_t> next_;
  std::vector<std::int32_t> next_row_;  // per supernode: offset of its next row to apply
  std::vector<double> update_;          // C: maxcsize
};

}  // namespace lcv::pose_graph::detail

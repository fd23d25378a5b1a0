#include "supernodal.hpp"

#include <algorithm>

// Fortran BLAS/LAPACK (the same libraries CHOLMOD links: OpenBLAS on Debian 12).
extern "C" {
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* beta, double* c, const int* ldc);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
            const double* beta, double* c, const int* ldc);
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m,
            const int* n, const double* alpha, const double* a, const int* lda, double* b,
            const int* ldb);
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
}

namespace lcv::pose_graph::detail {

void SupernodalFactorization::prepare(const cholmod_factor& factor) {
  const auto n = static_cast<std::size_t>(factor.n);
  const auto supernodes = static_cast<std::size_t>(factor.nsuper);
  const auto* super = static_cast<const std::int32_t*>(factor.super);
  supernode_of_column_.assign(n, 0);
  for (std::size_t s = 0; s < supernodes; ++s) {
    for (std::int32_t column = super[s]; column < super[s + 1]; ++column) {
      supernode_of_column_[static_cast<std::size_t>(column)] = static_cast<std::int32_t>(s);
    }
  }
  relative_row_.assign(n, 0);
  head_.assign(supernodes, -1);
  next_.assign(supernodes, -1);
  next_row_.assign(supernodes, 0);
  update_.assign(std::max<std::size_t>(factor.maxcsize, 1), 0.0);
}

std::int64_t SupernodalFactorization::factorize(const cholmod_sparse& matrix,
                                                cholmod_factor* factor) noexcept {
  const auto* super = static_cast<const std::int32_t*>(factor->super);
  const auto* row_start = static_cast<const std::int32_t*>(factor->pi);
  const auto* value_start = static_cast<const std::int32_t*>(factor->px);
  const auto* rows = static_cast<const std::int32_t*>(factor->s);
  auto* values = static_cast<double*>(factor->x);
  const auto* column_start = static_cast<const std::int32_t*>(matrix.p);
  const auto* matrix_rows = static_cast<const std::int32_t*>(matrix.i);
  const auto* matrix_values = static_cast<const double*>(matrix.x);
  const auto supernodes = static_cast<std::int32_t>(factor->nsuper);
  std::fill(head_.begin(), head_.end(), -1);
  double* const update = update_.data();
  const double one = 1.0;
  const double zero = 0.0;

  for (std::int32_t s = 0; s < supernodes; ++s) {
    const std::int32_t first_column = super[s];
    const std::int32_t end_column = super[s + 1];
    const std::int32_t columns = end_column - first_column;
    const std::int32_t first_row = row_start[s];
    const std::int32_t height = row_start[s + 1] - first_row;
    double* const block = values + value_start[s];
    for (std::int32_t i = 0; i < height; ++i) {
      relative_row_[static_cast<std::size_t>(rows[first_row + i])] = i;
    }
    std::fill(block, block + static_cast<std::ptrdiff_t>(height) * columns, 0.0);
    // Assemble A's columns (lower triangle: rows >= column).
    for (std::int32_t column = first_column; column < end_column; ++column) {
      double* const target = block + static_cast<std::ptrdiff_t>(column - first_column) * height;
      for (std::int32_t p = column_start[column]; p < column_start[column + 1]; ++p) {
        target[relative_row_[static_cast<std::size_t>(matrix_rows[p])]] = matrix_values[p];
      }
    }
    // Updates of the descendants d whose next rows fall into s.
    std::int32_t d = head_[static_cast<std::size_t>(s)];
    while (d >= 0) {
      const auto du = static_cast<std::size_t>(d);
      const std::int32_t d_next = next_[du];
      const std::int32_t d_columns = super[d + 1] - super[d];
      const std::int32_t d_first_row = row_start[d];
      const std::int32_t d_height = row_start[d + 1] - d_first_row;
      const std::int32_t offset = next_row_[du];
      const std::int32_t* d_rows = rows + d_first_row + offset;
      const std::int32_t remaining = d_height - offset;  // rows from the first one in s
      std::int32_t inside = 0;                           // rows in s's columns
      while (inside < remaining && d_rows[inside] < end_column) {
        ++inside;
      }
      const double* const d_block = values + value_start[d] + offset;
      // C (remaining x inside) = L_d(rows, :) * L_d(rows in s, :)^T.
      dsyrk_("L", "N", &inside, &d_columns, &one, d_block, &d_height, &zero, update, &remaining);
      const std::int32_t below = remaining - inside;
      if (below > 0) {
        dgemm_("N", "T", &below, &inside, &d_columns, &one, d_block + inside, &d_height, d_block,
               &d_height, &zero, update + inside, &remaining);
      }
      for (std::int32_t j = 0; j < inside; ++j) {
        double* const target =
            block + static_cast<std::ptrdiff_t>(d_rows[j] - first_column) * height;
        const double* const source = update + static_cast<std::ptrdiff_t>(j) * remaining;
        for (std::int32_t i = j; i < remaining; ++i) {
          target[relative_row_[static_cast<std::size_t>(d_rows[i])]] -= source[i];
        }
      }
      next_row_[du] = offset + inside;
      if (inside < remaining) {
        const auto parent = static_cast<std::size_t>(
            supernode_of_column_[static_cast<std::size_t>(d_rows[inside])]);
        next_[du] = head_[parent];
        head_[parent] = d;
      }
      d = d_next;
    }
    // Factor the diagonal block, then the rows below it.
    int info = 0;
    dpotrf_("L", &columns, block, &height, &info);
    if (info != 0) {
      return first_column + info - 1;
    }
    const std::int32_t below = height - columns;
    if (below > 0) {
      dtrsm_("R", "L", "T", "N", &below, &columns, &one, block, &height, block + columns, &height);
      next_row_[static_cast<std::size_t>(s)] = columns;
      const auto parent = static_cast<std::size_t>(
          supernode_of_column_[static_cast<std::size_t>(rows[first_row + columns])]);
      next_[static_cast<std::size_t>(s)] = head_[parent];
      head_[parent] = s;
    }
  }
  return -1;
}

}  // namespace lcv::pose_graph::detail

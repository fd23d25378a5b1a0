// The grid bucketing both ORB extractors apply to their candidates (internal to lib/features):
// candidates in decreasing strength, a first pass keeps at most ceil(max_features / cells) per
// cell of the image grid, a second pass fills up to max_features with the strongest left.
#pragma once

#include <algorithm>
#include <cstdint>

namespace lcv::detail {

struct CellQuotaResult {
  std::uint32_t kept = 0;        ///< candidates taken (<= max_features)
  std::uint32_t full_cells = 0;  ///< cells at the quota after the first pass (none gains later)
};

/// Candidates k = 0 .. count - 1 in decreasing strength, cell_of(k) < cells their grid cell:
/// taken[k] = 1 for the kept ones, 0 otherwise. cell_counts has `cells` entries (work space).
/// A cell below the quota after the first pass has no candidate left, and the second pass runs
/// only if the first one kept fewer than max_features: so full_cells is also the count of cells
/// holding at least the quota at the end. O(count + cells), no allocation.
template <typename CellOf>
CellQuotaResult take_by_cell_quota(std::uint32_t count, std::uint32_t cells,
                                   std::uint32_t max_features, const CellOf& cell_of,
                                   std::uint32_t* cell_counts, std::uint8_t* taken) noexcept {
  CellQuotaResult result;
  const std::uint32_t quota = (max_features + cells - 1U) / cells;
  std::fill(cell_counts, cell_counts + cells, 0U);
  std::fill(taken, taken + count, std::uint8_t{0});
  for (std::uint32_t k = 0; k < count && result.kept < max_features; ++k) {
    std::uint32_t& in_cell = cell_counts[cell_of(k)];
    if (in_cell < quota) {
      ++in_cell;
      taken[k] = 1;
      ++result.kept;
    }
  }
  result.full_cells =
      static_cast<std::uint32_t>(std::count(cell_counts, cell_counts + cells, quota));
  for (std::uint32_t k = 0; k < count && result.kept < max_features; ++k) {
    if (taken[k] == 0) {
      taken[k] = 1;
      ++result.kept;
    }
  }
  return result;
}

}  // namespace lcv::detail

#include "lcv/features/hamming_matcher.hpp"

#include <algorithm>
#include <new>

namespace lcv {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
// One build with the POPCNT instruction (every x86-64 CPU since 2008), one portable; the loader
// picks one on the first call (GNU ifunc). Skipped under the sanitizers, whose runtime runs
// before ifunc resolvers can be trusted.
#define LCV_POPCOUNT_CLONES __attribute__((target_clones("popcnt", "default")))
#else
#define LCV_POPCOUNT_CLONES
#endif

LCV_POPCOUNT_CLONES
void hamming_distance_row(const Descriptor256& descriptor, const Descriptor256* others,
                          std::uint32_t count, std::uint16_t* distances) noexcept {
  const std::uint64_t w0 = descriptor.words[0];
  const std::uint64_t w1 = descriptor.words[1];
  const std::uint64_t w2 = descriptor.words[2];
  const std::uint64_t w3 = descriptor.words[3];
  for (std::uint32_t j = 0; j < count; ++j) {
    const std::uint64_t* other = others[j].words;
    const auto distance = __builtin_popcountll(w0 ^ other[0]) +
                          __builtin_popcountll(w1 ^ other[1]) +
                          __builtin_popcountll(w2 ^ other[2]) + __builtin_popcountll(w3 ^ other[3]);
    distances[j] = static_cast<std::uint16_t>(distance);
  }
}

Status HammingMatcher::init(std::size_t max_descriptors, const HammingMatchOptions& options) {
  if (max_descriptors == 0 || max_descriptors > UINT32_MAX) {
    return Status::error(StatusCode::kInvalidArgument,
                         "HammingMatcher: max_descriptors %zu is not in [1, 2^32 - 1]",
                         max_descriptors);
  }
  if (!(options.ratio > 0.0F && options.ratio <= 1.0F)) {
    return Status::error(StatusCode::kOutOfRange, "HammingMatcher: ratio %g is not in (0, 1]",
                         static_cast<double>(options.ratio));
  }
  if (options.max_distance > static_cast<std::uint32_t>(Descriptor256::kBits)) {
    return Status::error(StatusCode::kOutOfRange,
                         "HammingMatcher: max_distance %u is above %d bits", options.max_distance,
                         Descriptor256::kBits);
  }
  row_distances_.reset(new (std::nothrow) std::uint16_t[max_descriptors]);
  column_best_distance_.reset(new (std::nothrow) std::uint16_t[max_descriptors]);
  column_best_index_.reset(new (std::nothrow) std::uint32_t[max_descriptors]);
  if (!row_distances_ || !column_best_distance_ || !column_best_index_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "HammingMatcher: cannot allocate work arrays for %zu descriptors",
                         max_descriptors);
  }
  max_descriptors_ = max_descriptors;
  options_ = options;
  return Status();
}

std::uint32_t HammingMatcher::match(const Descriptor256* first, std::uint32_t first_count,
                                    const Descriptor256* second, std::uint32_t second_count,
                                    DescriptorMatch* matches) noexcept {
  const auto limit = static_cast<std::uint32_t>(max_descriptors_);
  first_count = std::min(first_count, limit);
  second_count = std::min(second_count, limit);
  if (first_count == 0 || second_count == 0) {
    return 0;
  }
  constexpr std::uint16_t kUnset = 0xFFFF;
  std::uint16_t* const row = row_distances_.get();
  std::uint16_t* const column_best = column_best_distance_.get();
  std::uint32_t* const column_index = column_best_index_.get();
  std::fill(column_best, column_best + second_count, kUnset);
  std::fill(column_index, column_index + second_count, 0U);

  // Pass over the rows: the nearest and second-nearest neighbour of every first descriptor, and
  // (by the way) the nearest first descriptor of every second descriptor. Candidate matches are
  // written first and filtered by the mutual check afterwards, in place.
  std::uint32_t candidate_count = 0;
  for (std::uint32_t i = 0; i < first_count; ++i) {
    hamming_distance_row(first[i], second, second_count, row);
    std::uint32_t best = kUnset;
    std::uint32_t second_best = kUnset;
    std::uint32_t best_index = 0;
    for (std::uint32_t j = 0; j < second_count; ++j) {
      const std::uint32_t distance = row[j];
      if (distance < best) {
        second_best = best;
        best = distance;
        best_index = j;
      } else if (distance < second_best) {
        second_best = distance;
      }
      if (distance < column_best[j]) {
        column_best[j] = static_cast<std::uint16_t>(distance);
        column_index[j] = i;
      }
    }
    if (best > options_.max_distance) {
      continue;
    }
    if (second_count > 1 &&
        !(static_cast<float>(best) < options_.ratio * static_cast<float>(second_best))) {
      continue;
    }
    matches[candidate_count++] = DescriptorMatch{i, best_index, best};
  }
  if (!options_.mutual_check) {
    return candidate_count;
  }
  std::uint32_t kept = 0;
  for (std::uint32_t k = 0; k < candidate_count; ++k) {
    const DescriptorMatch candidate = matches[k];
    if (column_index[candidate.second] == candidate.first) {
      matches[kept++] = candidate;
    }
  }
  return kept;
}

}  // namespace lcv

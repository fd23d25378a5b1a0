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
  if (max_descriptors == 0 || max_descriptors > kMaxDescriptors) {
    return Status::error(StatusCode::kInvalidArgument,
                         "HammingMatcher: max_descriptors %zu is not in [1, 32767]",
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
  work_row_.reset(new (std::nothrow) std::int16_t[max_descriptors]);
  column_best_distance_.reset(new (std::nothrow) std::int16_t[max_descriptors]);
  column_best_index_.reset(new (std::nothrow) std::int16_t[max_descriptors]);
  column_numbers_.reset(new (std::nothrow) std::int16_t[max_descriptors]);
  padded_second_.reset(new (std::nothrow) Descriptor256[max_descriptors]);
  if (!row_distances_ || !work_row_ || !column_best_distance_ || !column_best_index_ ||
      !column_numbers_ || !padded_second_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "HammingMatcher: cannot allocate work arrays for %zu descriptors",
                         max_descriptors);
  }
  for (std::size_t j = 0; j < max_descriptors; ++j) {
    column_numbers_[j] = static_cast<std::int16_t>(j);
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
  // Added to the distances of padding rows and columns: above any real distance (<= 256) and any
  // max_distance, so padding never wins, never passes, and never changes a real pair's result.
  // All the per-row scans below work on 16-bit signed lanes (distances <= 1280, indices <
  // 32768), which SSE2 and NEON compare, min and blend natively.
  constexpr std::int16_t kPadding = 512;
  constexpr std::int16_t kUnset = INT16_MAX;
  std::uint16_t* const distances = row_distances_.get();
  std::int16_t* const row = work_row_.get();
  std::int16_t* const column_best = column_best_distance_.get();
  std::int16_t* const column_index = column_best_index_.get();
  const std::int16_t* const iota = column_numbers_.get();
  Descriptor256* const padded = padded_second_.get();
  // Fixed cost: the second set is copied into a buffer of the full capacity (zero padding) and
  // every one of the limit x limit distances is computed and scanned, whatever the counts.
  std::copy(second, second + second_count, padded);
  std::fill(padded + second_count, padded + limit, Descriptor256{});
  std::fill(column_best, column_best + limit, kUnset);
  std::fill(column_index, column_index + limit, std::int16_t{0});
  const Descriptor256 padding_row{};

  // Pass over the rows: the nearest and second-nearest neighbour of every first descriptor, and
  // (by the way) the nearest first descriptor of every second descriptor (ties to the lower row).
  // Padding rows come after the real ones and carry the penalty, so they cannot displace a real
  // row. Every scan is a plain min / compare / select over the row without data-dependent
  // branches (vectorised by the compiler), so the time depends on the capacity only. Candidate
  // matches are written first and filtered by the mutual check afterwards, in place.
  std::uint32_t candidate_count = 0;
  for (std::uint32_t i = 0; i < limit; ++i) {
    const bool real_row = i < first_count;
    hamming_distance_row(real_row ? first[i] : padding_row, padded, limit, distances);
    const auto row_penalty = static_cast<std::int16_t>(real_row ? 0 : kPadding);
    const auto row_number = static_cast<std::int16_t>(i);
    std::int16_t best = kUnset;
    for (std::uint32_t j = 0; j < limit; ++j) {
      const auto distance =
          static_cast<std::int16_t>(distances[j] + row_penalty + (j < second_count ? 0 : kPadding));
      row[j] = distance;
      best = std::min(best, distance);
      const bool closer = distance < column_best[j];
      column_best[j] = closer ? distance : column_best[j];
      column_index[j] = closer ? row_number : column_index[j];
    }
    // The first column at the best distance, then the smallest distance of all other columns
    // (equal to best when the best is tied).
    // (Masks instead of conditional expressions, which GCC does not vectorise here.)
    std::int16_t best_column = kUnset;
    for (std::uint32_t j = 0; j < limit; ++j) {
      const auto at_best = static_cast<std::int16_t>(-static_cast<int>(row[j] == best));
      const auto candidate = static_cast<std::int16_t>((iota[j] & at_best) | (kUnset & ~at_best));
      best_column = candidate < best_column ? candidate : best_column;
    }
    std::int16_t second_best = kUnset;
    for (std::uint32_t j = 0; j < limit; ++j) {
      const auto is_best = static_cast<std::int16_t>(-static_cast<int>(iota[j] == best_column));
      const auto candidate = static_cast<std::int16_t>((kUnset & is_best) | (row[j] & ~is_best));
      second_best = candidate < second_best ? candidate : second_best;
    }
    if (!real_row || static_cast<std::uint32_t>(best) > options_.max_distance) {
      continue;
    }
    if (second_count > 1 &&
        !(static_cast<float>(best) < options_.ratio * static_cast<float>(second_best))) {
      continue;
    }
    matches[candidate_count++] = DescriptorMatch{i, static_cast<std::uint32_t>(best_column),
                                                 static_cast<std::uint32_t>(best)};
  }
  if (!options_.mutual_check) {
    return candidate_count;
  }
  std::uint32_t kept = 0;
  for (std::uint32_t k = 0; k < candidate_count; ++k) {
    const DescriptorMatch candidate = matches[k];
    if (static_cast<std::uint32_t>(column_index[candidate.second]) == candidate.first) {
      matches[kept++] = candidate;
    }
  }
  return kept;
}

}  // namespace lcv

// HammingMatcher: brute-force nearest-neighbour matching of 256-bit binary descriptors with Lowe's
// ratio test (D. G. Lowe, "Distinctive image features from scale-invariant keypoints", IJCV 2004,
// section 7.1) and a mutual (cross) check, in one pass over the distance matrix.
//
// Contract
// - init(max_descriptors, options) allocates the work arrays (about 42 bytes per descriptor);
//   match() never allocates.
// - match() has a fixed cost for the configured capacity, whatever the two counts: the second set
//   is copied into a zero-padded buffer of max_descriptors entries and all max_descriptors^2
//   Hamming distances (four 64-bit XOR + POPCNT each) are computed and scanned; padding rows and
//   columns carry a penalty of 512 bits, so they never win, never pass max_distance and leave the
//   result identical to matching the real descriptors alone. The scans of each row (minimum,
//   first index of the minimum, second minimum, column minima) have no data-dependent branch.
//   Only the O(candidates) mutual-check filter depends on the content. (An empty set returns at
//   once.) max_descriptors is at most 32767 (kMaxDescriptors).
//   On x86-64 the distance loop is built twice (with and without the POPCNT instruction) and the
//   first call picks the one the CPU supports (GCC target_clones); elsewhere popcount64 is the
//   compiler's (one NEON CNT + ADDV on aarch64).
// - A pair (i, j) is reported iff j is the nearest neighbour of i in the second set, its distance
//   is <= max_distance, best < ratio * second best (when the second set has more than one
//   descriptor) and, with mutual_check, i is the nearest neighbour of j in the first set. Ties go
//   to the lower index, so results are deterministic.
// - Sets larger than max_descriptors are cut to their first max_descriptors descriptors (the
//   extractor orders features by decreasing response, so the strongest are kept).
// - Matches are written in increasing order of the first index; at most min(first_count,
//   max_descriptors) of them, so `matches` must have room for that many.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/status.hpp"
#include "lcv/features/descriptor.hpp"

namespace lcv {

struct HammingMatchOptions {
  /// Lowe ratio: best distance must be below ratio * second-best distance. ORB-SLAM uses 0.6-0.9
  /// depending on the stage; 0.8 is Lowe's value.
  float ratio = 0.8F;
  /// Largest accepted Hamming distance (of 256 bits). ORB-SLAM's TH_HIGH is 100, TH_LOW 50.
  std::uint32_t max_distance = 80;
  /// Keep only pairs that are each other's nearest neighbour.
  bool mutual_check = true;
};

struct DescriptorMatch {
  std::uint32_t first = 0;     ///< index in the first set
  std::uint32_t second = 0;    ///< index in the second set
  std::uint32_t distance = 0;  ///< Hamming distance
};

class HammingMatcher {
 public:
  /// Largest capacity: the scans work on 16-bit signed lanes (indices included).
  static constexpr std::size_t kMaxDescriptors = 32767;

  HammingMatcher() noexcept = default;
  HammingMatcher(const HammingMatcher&) = delete;
  HammingMatcher& operator=(const HammingMatcher&) = delete;

  [[nodiscard]] Status init(std::size_t max_descriptors, const HammingMatchOptions& options);

  /// Matches `first` against `second`; writes the matches and returns their number.
  std::uint32_t match(const Descriptor256* first, std::uint32_t first_count,
                      const Descriptor256* second, std::uint32_t second_count,
                      DescriptorMatch* matches) noexcept;

  [[nodiscard]] const HammingMatchOptions& options() const noexcept { return options_; }
  [[nodiscard]] std::size_t max_descriptors() const noexcept { return max_descriptors_; }

 private:
  HammingMatchOptions options_;
  std::size_t max_descriptors_ = 0;
  std::unique_ptr<std::uint16_t[]> row_distances_;        // distances of one first descriptor
  std::unique_ptr<std::int16_t[]> work_row_;              // distances + padding penalties
  std::unique_ptr<std::int16_t[]> column_best_distance_;  // per second descriptor
  std::unique_ptr<std::int16_t[]> column_best_index_;     // per second descriptor
  std::unique_ptr<std::int16_t[]> column_numbers_;        // 0, 1, 2, ...
  std::unique_ptr<Descriptor256[]> padded_second_;        // second set, zero-padded to capacity
};

/// Writes the distances from `descriptor` to each of `others[0..count)` into `distances`.
/// The inner loop of the matcher, exposed for the visual odometry and for tests.
void hamming_distance_row(const Descriptor256& descriptor, const Descriptor256* others,
                          std::uint32_t count, std::uint16_t* distances) noexcept;

}  // namespace lcv

// HammingMatcher: brute-force nearest-neighbour matching of 256-bit binary descriptors with Lowe's
// ratio test (D. G. Lowe, "Distinctive image features from scale-invariant keypoints", IJCV 2004,
// section 7.1) and a mutual (cross) check, in one pass over the distance matrix.
//
// Contract
// - init(max_descriptors, options) allocates the work arrays (about 14 bytes per descriptor);
// match()
//   never allocates.
// - match() computes every distance between the first and the second set exactly once:
//   first_count * second_count Hamming distances (four 64-bit XOR + POPCNT each) plus O(first_count
//   + second_count) bookkeeping — a fixed cost for given counts, independent of the content.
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
  std::unique_ptr<std::uint16_t[]> row_distances_;         // distances of one first descriptor
  std::unique_ptr<std::uint16_t[]> column_best_distance_;  // per second descriptor
  std::unique_ptr<std::uint32_t[]> column_best_index_;     // per second descriptor
};

/// Writes the distances from `descriptor` to each of `others[0..count)` into `distances`.
/// The inner loop of the matcher, exposed for the visual odometry and for tests.
void hamming_distance_row(const Descriptor256& descriptor, const Descriptor256* others,
                          std::uint32_t count, std::uint16_t* distances) noexcept;

}  // namespace lcv

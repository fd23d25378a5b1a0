// OrbPatternLearner: lcv's own learner of the binary-test pattern of FastOrbExtractor, the greedy
// rBRIEF selection of E. Rublee et al., "ORB: an efficient alternative to SIFT or SURF", ICCV 2011,
// section 4.3, on oriented patches of the extractor's own features. A development tool (the
// lcv_learn_orb_pattern executable and the tests link it; the firmware never does): its output is
// the committed table lib/features/src/orb_pattern_table.cpp.
//
// Algorithm
//   1. Patches (OrbPatchSet::add_feature): for a feature of FastOrbExtractor's last extract() call,
//      the values its binary tests can read: for every point u of the disc x^2 + y^2 <= radius^2,
//      smoothed(c + rotate_orb_point(bin, u)) on the feature's smoothed level (c its position,
//      bin its angle bin). A test (p, q) of the pattern gives, on the patch, exactly the bit the
//      extractor computes for that feature: value(p) < value(q) (rotate_orb_point rounds each
//      point, as init() does).
//   2. Candidate tests: every pair (i < j) of disc points, in raster order (dy, then dx), whose
//      Chebyshev distance is at least min_separation (5: the paper's tests compare 5x5 windows that
//      do not overlap; the extractor's 9x9 binomial has the sigma of a 5x5 box, sqrt 2); if
//      candidate_tests > 0, a subset of that many drawn by a partial Fisher-Yates shuffle (Pcg32
//      seeded with `seed`), in raster order again.
//   3. Each candidate's bit on every patch; count of ones n_i of N patches. Candidates sorted by
//      |2 n_i - N| (distance of the mean from 1/2), ties by raster order; tests with n_i = 0 or N
//      (no variance) are never chosen.
//   4. Greedy pass at threshold T (per mille): walk the sorted candidates, keep one if its
//      |correlation| with every kept test is below T / 1000, stop at `tests` kept. The correlation
//      of binary tests i, j is (N n_ij - n_i n_j) / sqrt(n_i (N - n_i) n_j (N - n_j)), n_ij the
//      patches where both are 1; the comparison is done exactly in 128-bit integers:
//      (N n_ij - n_i n_j)^2 * 10^6 < T^2 * n_i (N - n_i) * n_j (N - n_j).
//   5. T starts at first_threshold_permille and rises by threshold_step_permille until a pass
//      keeps `tests` tests (the paper: "raise the threshold and try again"); the result is that
//      pass's tests, in the order they were kept.
//   Everything is integer (counts, popcounts, 128-bit products) on integer patch values: the same
//   patches give the same pattern on every machine.
//
// Contract
// - OrbPatchSet stores radius-disc points x patches 16-bit values (709 points for radius 15:
//   1.4 kB per patch). learn_orb_pattern() allocates candidates x ceil(N / 64) words of bits
//   (about 240 k candidates for radius 15 unless candidate_tests limits them) and works in
//   O(candidates x N) for the bits plus, per pass, O(candidates examined x kept x N / 64).
// - Not real-time code (std::vector, unbounded work): a tool and test helper only.
#pragma once

#include <cstdint>
#include <vector>

#include "lcv/core/status.hpp"
#include "lcv/features/fast_orb.hpp"

namespace lcv {

struct OrbPatternLearnerOptions {
  std::int32_t radius = FastOrbExtractor::kPatchRadius;  ///< pattern points: x^2 + y^2 <= r^2
  std::int32_t min_separation = 5;                       ///< max(|px - qx|, |py - qy|) >= this
  std::uint32_t candidate_tests = 0;  ///< seeded subset of the candidates; 0 = every candidate
  std::uint64_t seed = 0x4c43565041545431ULL;  ///< "LCVPATT1": the subset's shuffle
  std::uint32_t tests = FastOrbExtractor::kDescriptorPairs;
  std::uint32_t first_threshold_permille = 100;
  std::uint32_t threshold_step_permille = 10;
  std::uint32_t max_threshold_permille = 1000;
  /// When > 0: only candidates with |mean - 1/2| <= max_bias_permille / 1000 (0: every one).
  std::uint32_t max_bias_permille = 0;
};

/// Oriented training patches (see the header comment, step 1), stored point-major.
class OrbPatchSet {
 public:
  explicit OrbPatchSet(std::int32_t radius = FastOrbExtractor::kPatchRadius);

  /// Adds the patch of feature `index` of `extractor`'s last extract() call; false (nothing
  /// added) if there is no such feature or its patch would leave the smoothed level.
  bool add_feature(const FastOrbExtractor& extractor, std::uint32_t index);

  [[nodiscard]] std::int32_t radius() const noexcept { return radius_; }
  [[nodiscard]] std::uint32_t patch_count() const noexcept { return patches_; }
  /// Disc points (x, y), raster order (y, then x).
  [[nodiscard]] const std::vector<std::int32_t>& point_x() const noexcept { return point_x_; }
  [[nodiscard]] const std::vector<std::int32_t>& point_y() const noexcept { return point_y_; }
  /// Index of point (x, y) in the disc, -1 if outside.
  [[nodiscard]] std::int32_t point_index(std::int32_t x, std::int32_t y) const noexcept;
  /// Value of point `point` on patch `patch`.
  [[nodiscard]] std::uint16_t value(std::uint32_t point, std::uint32_t patch) const noexcept {
    return values_[point][patch];
  }
  /// The values of point `point` on every patch (patch_count() of them).
  [[nodiscard]] const std::uint16_t* values(std::uint32_t point) const noexcept {
    return values_[point].data();
  }
  /// The bit of test (p, q) on patch `patch`: value(p) < value(q). Both points in the disc.
  [[nodiscard]] bool bit(const OrbPatternPair& pair, std::uint32_t patch) const noexcept;

 private:
  std::int32_t radius_;
  std::uint32_t patches_ = 0;
  std::vector<std::int32_t> point_x_;
  std::vector<std::int32_t> point_y_;
  std::vector<std::int32_t> grid_;  // (2r + 1)^2: point index of (x, y), -1 outside the disc
  std::vector<std::vector<std::uint16_t>> values_;  // [point][patch]
};

struct OrbPatternLearned {
  std::vector<OrbPatternPair> pairs;     ///< the chosen tests, in the order they were kept
  std::vector<std::uint32_t> ones;       ///< n_i of each chosen test
  std::uint32_t threshold_permille = 0;  ///< every pairwise |correlation| < this / 1000
  std::uint32_t candidates = 0;          ///< candidate tests evaluated
  std::uint32_t passes = 0;              ///< greedy passes run
  std::uint32_t patches = 0;             ///< N
};

/// Learns the pattern (header comment, steps 2-5). Errors: no patches, options out of range, or no
/// threshold up to max_threshold_permille keeps `tests` tests.
[[nodiscard]] Status learn_orb_pattern(const OrbPatchSet& patches,
                                       const OrbPatternLearnerOptions& options,
                                       OrbPatternLearned* learned);

/// The pattern lcv used before the learned one (kept as the baseline of the learner's report and
/// the tests): 256 pairs of BRIEF's Gaussian sampling G II, Pcg32 seeded with "LCVORB01" and
/// sequence patch_size, coordinates ~ N(0, (patch_size / 5)^2) by the sum of 12 uniforms, rounded,
/// redrawn outside the disc of radius 15, no identical points, no repeated pair.
void random_orb_pattern(std::uint32_t patch_size, OrbPatternPair* pairs) noexcept;

}  // namespace lcv

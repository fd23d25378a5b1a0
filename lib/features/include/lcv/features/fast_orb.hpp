// FastOrbExtractor: lcv's own ORB (oriented FAST + steered BRIEF, E. Rublee et al., "ORB: an
// efficient alternative to SIFT or SURF", ICCV 2011) with a per-cell budget decided during
// detection, in integer arithmetic only, with no allocation per call.
//
// Algorithm (per pyramid level l = 0 .. L-1, L = OrbOptions::pyramid_levels)
//   1. Pyramid: level l has size round(W / s^l) x round(H / s^l) (s = scale_factor, s^l by repeated
//      double multiplication: exact IEEE operations, no libm). Level l is the bilinear resize of
//      level l-1, in fixed point: source coordinate (x + 1/2) * w_src / w_dst - 1/2 in 16.16,
//      weights of 11 bits, one rounding at the end ((sum + 2^21) >> 22). Level 0 is the input image
//      itself. The sum is exact, so it is computed horizontally first (each source row blended
//      once, 8 columns at a time by byte picks where their sources lie within 16 bytes), then
//      vertically.
//   2. FAST-9 (E. Rosten, T. Drummond, ECCV 2006) on the 16-pixel Bresenham circle of radius 3 with
//      threshold t = fast_threshold, inside a border of max(edge_threshold, kMinimumBorder) pixels.
//      A branch-free row pass first tests the 4 compass pixels (an arc of 9 contiguous pixels holds
//      pixel 0 or 8 and pixel 4 or 12); survivors get the full test (bit masks of the brighter and
//      darker pixels, 9 contiguous bits). Score: sum over the arc polarity of (|I_p - I_c| - t),
//      the SAD score of the FAST paper. 3x3 non-maximum suppression runs one row behind detection
//      (strictly larger than the neighbours above/left, at least as large as those below/right).
//      A 32-pixel block with a compass survivor gets the full test of all 32 at once (vector
//      lanes: masks and arcs first, sums only if a lane has an arc; a row's tail 16 at once, then
//      a 16-pixel window overlapping the tested pixels, one by one only in rows narrower than 16),
//      a row with a corner per 6 columns or more the suppression of 16 columns at once; both
//      decide exactly as the one-pixel code (a pixel that fails the compass test has no arc), in
//      the same column order.
//   3. Budget during detection: the detection area of each level is cut into grid_columns x
//      grid_rows cells; each cell owns a fixed-size min-heap of capacity
//      max(1, floor(2 candidates_l / cells)), candidates_l the level's share of candidate_features
//      (ORB's geometric split by s^-l): twice the even share, so that textured cells can take what
//      untextured ones leave. A corner enters its cell's heap while it has room, else replaces
//      the weakest one iff its (score, row, column) key is larger: O(log capacity) per corner.
//   4. Harris response (k = 1/25 = 0.04) of every survivor from central differences on a 7x7
//      window, in 64-bit integers: R = 25 (a b - c^2) - (a + b)^2.
//   5. Selection over all levels at once (the bucketing OrbExtractor applies to cv::ORB's
//      candidates): every level's candidates by decreasing R (ties: finer level, then larger
//      (score, row, column) key: deterministic); a first pass keeps at most
//      ceil(max_features / cells) per cell of the image grid (the level-0 position), a second pass
//      fills up to max_features with the strongest left. (Until 2026-12-18 each level kept its
//      geometric share with its own quota; selecting across levels by response halved the VO
//      drift on the simulated campus: docs/vision.md.)
//   6. Orientation of each kept feature: intensity centroid on the disc of radius kPatchRadius
//      (15), integer moments m10, m01 (per-column sums in 16-bit lanes, one 32-pixel row at a
//      time), angle atan2(m01, m10) by a 24-step integer CORDIC (own, in this module) as a binary
//      angle (2^16 = one turn); Keypoint::angle = angle * 360 / 2^16 (exact).
//   7. Descriptor: 256 intensity comparisons on the level smoothed by the separable 9x9 binomial
//      kernel [1 8 28 56 70 56 28 8 1]^2 (sigma = sqrt 2; integer: the vertical pass divided by
//      256 with truncation, the horizontal one kept as a 16-bit sum), computed on the feature's
//      31x31 patch only (every pattern point lies in it; 500 patches are about 2.4x fewer pixels
//      than the whole pyramid, and stay in L1; until 2026-12-18 every level was smoothed whole,
//      with the same values), with the pattern rotated to the nearest of OrbOptions::angle_bins
//      bins (120 of 3 degrees by default, 30 of 12 until 2026-12-18; any divisor of 360) (tables
//      rotated at init() with Q14 cos/sin constants of whole degrees, no libm:
//      rotate_orb_point()).
//      The pattern is lcv's own, learned (rBRIEF, ORB section 4.3) by lcv's tool
//      lcv_learn_orb_pattern on oriented patches of this extractor's own features on EuRoC and
//      rendered campus frames, and committed as a table (src/orb_pattern_table.cpp, whose header
//      says how to regenerate it; docs/vision.md): 256 pairs of points inside the disc of radius
//      15, no repeated pair, greedily chosen for a mean near 1/2 and a low correlation with each
//      other. Bit i of byte j is comparison 8 j + i (OpenCV's byte order).
//   8. Output by decreasing response (ties by level, row, column). Keypoint::x, y are level-0 pixel
//      coordinates ((x_l + 1/2) * W / w_l - 1/2), octave = l, response = R * 2^-20.
//   Everything on the decision path is integer (or IEEE float/double multiply, divide and
//   conversion, exactly specified): the same image gives the same features bit for bit on x86-64
//   and aarch64. The pixel kernels (resize, patch smoothing, compass test, full test,
//   suppression, moments) use GCC vector extensions on integer lanes only, and on x86-64 are built
//   twice, for AVX2 and for the SSE2 baseline (chosen at load time, GNU ifunc; not under the
//   sanitizers): every build computes the same bits, which the golden digests check on each target.
//
// Contract
// - init(options) allocates everything (pyramid levels 1.. for max_image_width x
//   max_image_height, heaps, candidates, rotated patterns, one angle-bin byte per feature):
//   storage_bytes() reports it, about W * H * (s^-2 + s^-4 + ...) bytes plus the heaps and
//   candidates and the per-level column tables, 1.06 MB for 752x480 with 8 levels of 1.2.
// - last_feature_origin(), last_level() and last_smoothed_patch() read what the last extract()
//   left (no allocation); the levels stay valid until the next extract() or init() (level 0 is
//   the caller's image, as long as the caller keeps it).
// - extract() allocates nothing, throws nothing (noexcept), and its work is bounded by constants
//   of the configuration and the image size, not by its texture (work_bound(), FastOrbWork):
//     pixels tested <= sum_l (w_l - 2 b)(h_l - 2 b)            (every detection pixel, always)
//     full FAST tests, corners offered to a heap <= pixels tested (worst case: each pixel)
//     heap steps <= corners * (1 + log2(cell capacity))
//     Harris evaluations <= candidate_capacity() (the sum of the heap capacities)
//     descriptors <= max_features (one moment disc of ~709 pixels, the 9x9 binomial of a 31x31
//                    patch and 512 samples each)
//   plus the resize of every level (a fixed cost per pixel), and at the first call at an image
//   size (or after a change of size) the column tables of the resize and the grid (a fixed cost
//   per column of every level).
// - Preconditions: CV_8UC1 image with width <= max_image_width, height <= max_image_height and
//   at least 2 * border + 1 pixels per side; feature set capacity >= max_features. Otherwise
//   extract() returns an error and leaves the set empty. Levels smaller than 2 * border + 1 are
//   skipped (their share passes on to the next level, which is smaller still: so the rest).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <opencv2/core.hpp>

#include "lcv/core/status.hpp"
#include "lcv/features/feature_set.hpp"
#include "lcv/features/orb_options.hpp"

namespace lcv {

/// Work of one extract() call (deterministic counters, compared with FastOrbExtractor::work_bound).
struct FastOrbWork {
  std::uint64_t pixels_tested = 0;   ///< compass tests: every pixel of every detection area
  std::uint64_t full_tests = 0;      ///< pixels that passed the compass test
  std::uint64_t corners = 0;         ///< FAST corners after non-maximum suppression
  std::uint64_t heap_steps = 0;      ///< heap insertions, replacements and sift steps
  std::uint64_t harris = 0;          ///< Harris responses computed (the candidates)
  std::uint64_t descriptors = 0;     ///< orientations + descriptors computed
  std::uint64_t pyramid_pixels = 0;  ///< pixels of the levels built (levels >= 1 resized)
};

/// One point pair of the binary test pattern: bit = smoothed(p) < smoothed(q).
struct OrbPatternPair {
  std::int8_t px = 0;
  std::int8_t py = 0;
  std::int8_t qx = 0;
  std::int8_t qy = 0;
};

/// lcv's own learned 256-pair sampling pattern (the committed table of orb_pattern_table.cpp) for
/// patch_size 31; a smaller patch scales each coordinate by patch_size / 31 (rounded half away from
/// zero). Writes kDescriptorPairs pairs. patch_size in [8, 31].
void orb_pattern(std::uint32_t patch_size, OrbPatternPair* pairs) noexcept;

/// The committed table itself (kDescriptorPairs pairs, patch size 31, unrotated).
[[nodiscard]] const OrbPatternPair* learned_orb_pattern() noexcept;

/// (x, y) rotated by bin * 360 / bins degrees (bin < bins, bins a divisor of 360) as init()
/// rotates the pattern: Q14 cos and sin constants of whole degrees, each coordinate rounded half
/// away from zero. Bin 0 is the identity.
void rotate_orb_point(std::uint32_t bins, std::uint32_t bin, std::int32_t x, std::int32_t y,
                      std::int32_t* rotated_x, std::int32_t* rotated_y) noexcept;

/// Where a feature of the last extract() call was described
/// (FastOrbExtractor::last_feature_origin).
struct FastOrbFeatureOrigin {
  std::uint32_t level = 0;
  std::uint32_t x = 0;           ///< column at its level
  std::uint32_t y = 0;           ///< row at its level
  std::uint32_t angle_bin = 0;   ///< the pattern rotation used, in [0, angle_bins)
  std::uint32_t angle_bins = 0;  ///< the extractor's OrbOptions::angle_bins
};

/// Own atan2 in integers: the angle of (x, y) as a binary angle, 2^16 = one turn, in [0, 2^16),
/// rounded to the nearest unit (24 CORDIC steps, error < 1 unit = 0.0055 degree). (0, 0) -> 0.
[[nodiscard]] std::uint32_t binary_angle_atan2(std::int64_t y, std::int64_t x) noexcept;

class FastOrbExtractor {
 public:
  static constexpr std::uint32_t kDescriptorPairs = 256;
  /// OrbOptions::angle_bins at most (1 degree each); it must divide this.
  static constexpr std::uint32_t kMaxAngleBins = 360;
  static constexpr std::int32_t kPatchRadius = 15;  ///< orientation disc and pattern disc
  static constexpr std::uint32_t kPatchSide = 2 * kPatchRadius + 1;  ///< last_smoothed_patch()
  /// Smallest border: pattern disc (15) + rounding of the rotation (1) + smoothing (4) + 1.
  static constexpr std::uint32_t kMinimumBorder = 21;
  static constexpr std::uint32_t kMaxLevels = 16;

  FastOrbExtractor() noexcept;
  ~FastOrbExtractor();
  FastOrbExtractor(const FastOrbExtractor&) = delete;
  FastOrbExtractor& operator=(const FastOrbExtractor&) = delete;

  [[nodiscard]] Status init(const OrbOptions& options);

  /// Detects and describes the features of `image` (see the contract). Allocation-free.
  [[nodiscard]] Status extract(const cv::Mat& image, FeatureSet* features) noexcept;
  /// The same on a raw 8-bit image (stride in bytes).
  [[nodiscard]] Status extract(const std::uint8_t* pixels, std::uint32_t width,
                               std::uint32_t height, std::size_t stride,
                               FeatureSet* features) noexcept;

  [[nodiscard]] const OrbOptions& options() const noexcept { return options_; }
  [[nodiscard]] const FastOrbWork& last_work() const noexcept { return work_; }
  /// Upper bound of every FastOrbWork counter for a width x height image (see the contract).
  [[nodiscard]] FastOrbWork work_bound(std::uint32_t width, std::uint32_t height) const noexcept;
  /// Candidates (heap survivors) of the last call, <= candidate_capacity().
  [[nodiscard]] std::uint32_t last_candidate_count() const noexcept { return last_candidates_; }
  /// Sum of the per-cell heap capacities over all levels.
  [[nodiscard]] std::uint32_t candidate_capacity() const noexcept { return candidate_capacity_; }
  /// Cells of the level-0 grid (all levels mapped to level-0 coordinates) holding at least
  /// ceil(max_features / cells) of the last call's features.
  [[nodiscard]] std::uint32_t last_full_cell_count() const noexcept { return last_full_cells_; }
  /// Per-cell heap capacity at `level`.
  [[nodiscard]] std::uint32_t cell_capacity(std::uint32_t level) const noexcept {
    return level < levels_ ? cell_capacity_[level] : 0U;
  }
  /// Candidates the last call kept in cell (column, row) of `level` (<= cell_capacity(level)).
  [[nodiscard]] std::uint32_t last_cell_fill(std::uint32_t level, std::uint32_t column,
                                             std::uint32_t row) const noexcept;
  /// The pattern (kDescriptorPairs pairs, unrotated).
  [[nodiscard]] const OrbPatternPair* pattern() const noexcept { return rotated_.get(); }
  /// Level, level position and angle bin of output feature `index` of the last extract() call
  /// (for the pattern learner and the tests: the bin the descriptor used).
  /// false if index >= the last call's feature count.
  [[nodiscard]] bool last_feature_origin(std::uint32_t index,
                                         FastOrbFeatureOrigin* origin) const noexcept;
  /// The smoothed patch the binary tests of output feature `index` of the last extract() call
  /// read: patch[(dy + 15) * kPatchSide + dx + 15], dx, dy in [-15, 15], is the 9x9 binomial at
  /// (x + dx, y + dy) of the feature's level (the vertical sum >> 8, then the horizontal sum;
  /// last_feature_origin() gives x, y and the level). Recomputed from the pyramid, which must still
  /// hold the last call's levels (level 0 is the caller's image). False if index is not one of
  /// the last call's features or patch is null. No allocation.
  [[nodiscard]] bool last_smoothed_patch(std::uint32_t index, std::uint16_t* patch) const noexcept;
  /// The pyramid level `level` of the last extract() call (level 0: the caller's image, which must
  /// still be alive), with its row stride in bytes; nullptr if the last call did not build it.
  [[nodiscard]] const std::uint8_t* last_level(std::uint32_t level, std::uint32_t* width,
                                               std::uint32_t* height,
                                               std::size_t* stride) const noexcept;
  [[nodiscard]] std::size_t storage_bytes() const noexcept { return storage_bytes_; }
  [[nodiscard]] std::uint32_t border() const noexcept { return border_; }

 private:
  struct Candidate {
    std::int64_t harris;
    std::uint64_t key;  // score << 40 | y << 20 | x
    std::uint32_t level;
    std::uint32_t cell;
  };
  struct LevelGeometry {
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::size_t stride = 0;
    const std::uint8_t* pixels = nullptr;
    bool usable = false;
  };

  void build_level(std::uint32_t level, const std::uint8_t* source, std::uint32_t source_width,
                   std::uint32_t source_height, std::size_t source_stride) noexcept;
  void build_column_tables(std::uint32_t usable_levels) noexcept;
  void detect_level(std::uint32_t level) noexcept;
  void score_level(std::uint32_t level) noexcept;
  void sort_candidates() noexcept;
  [[nodiscard]] std::uint32_t select_features() noexcept;
  [[nodiscard]] std::uint32_t orientation(const Candidate& candidate) const noexcept;
  // Writes the keypoint and descriptor, returns the angle bin of the pattern used.
  std::uint32_t describe(const Candidate& candidate, Keypoint* keypoint,
                         Descriptor256* descriptor) const noexcept;

  OrbOptions options_;
  bool initialised_ = false;
  std::uint32_t levels_ = 0;
  std::uint32_t cells_ = 0;
  std::uint32_t border_ = 0;
  std::uint32_t max_width_ = 0;
  std::uint32_t max_height_ = 0;
  double level_scale_[kMaxLevels] = {};  // s^l
  std::uint32_t cell_capacity_[kMaxLevels] = {};
  std::uint32_t heap_offset_[kMaxLevels] = {};     // first heap entry of the level
  std::size_t level_offset_[kMaxLevels] = {};      // first pixel of the level in the buffers
  std::size_t column_offset_[kMaxLevels] = {};     // first column of the level in the tables
  std::uint32_t vector_columns_[kMaxLevels] = {};  // resize: columns with vector picks
  std::uint32_t tables_width_ = 0;                 // image size the column tables hold (0: none)
  std::uint32_t tables_height_ = 0;
  LevelGeometry geometry_[kMaxLevels];
  std::uint32_t candidate_capacity_ = 0;

  std::unique_ptr<std::uint8_t[]> pyramid_;    // levels 1..L-1
  std::unique_ptr<std::uint32_t[]> row_work_;  // resize: horizontal blends of two rows
  // Column tables per level (at column_offset_[level]), for the image size tables_width_ x
  // tables_height_ (build_column_tables).
  std::unique_ptr<std::uint32_t[]> resize_x_;        // resize: source column (16.16 start)
  std::unique_ptr<std::uint32_t[]> resize_weights_;  // resize: 2048 - wx, then wx, per column
  std::unique_ptr<std::uint32_t[]> resize_sources_;  // resize: first source column of 8 columns
  std::unique_ptr<std::uint8_t[]> resize_masks_;     // resize: byte picks of 8 columns (32 each)
  std::unique_ptr<std::uint16_t[]> scores_;          // 3 rows of FAST scores
  std::unique_ptr<std::uint16_t[]> corner_columns_;  // 3 rows of corner columns, a row of maxima
  std::unique_ptr<std::uint16_t[]> column_cell_;     // per level: detection column -> grid column
  std::unique_ptr<std::uint64_t[]> heaps_;           // all cells' heaps
  std::unique_ptr<std::uint16_t[]> heap_sizes_;      // per level and cell
  std::unique_ptr<Candidate[]> candidates_;
  std::unique_ptr<std::uint32_t[]> order_;
  std::unique_ptr<std::uint64_t[]> sort_keys_;   // radix sort: keys and their spare
  std::unique_ptr<std::uint32_t[]> sort_spare_;  // radix sort: spare indices
  std::unique_ptr<std::uint8_t[]> taken_;
  std::unique_ptr<std::uint32_t[]> selected_;  // candidate indices of the output
  std::unique_ptr<std::uint16_t[]> bins_;      // angle bin of each output feature
  std::unique_ptr<std::uint32_t[]> cell_counts_;
  std::unique_ptr<OrbPatternPair[]> rotated_;            // angle_bins_ x kDescriptorPairs
  std::unique_ptr<std::uint16_t[]> pattern_offsets_;     // p, q offsets in the smoothed patch
  std::uint16_t disc_masks_[kPatchRadius + 1][32] = {};  // disc lanes of dx = -15..16 per |dy|
  std::uint32_t angle_bins_ = OrbOptions{}.angle_bins;   // init() sets it
  std::uint32_t candidate_count_ = 0;
  std::uint32_t last_candidates_ = 0;
  std::uint32_t last_full_cells_ = 0;
  std::uint32_t last_count_ = 0;   // features of the last call
  std::uint32_t last_levels_ = 0;  // levels the last call built
  std::size_t storage_bytes_ = 0;
  FastOrbWork work_;
};

}  // namespace lcv

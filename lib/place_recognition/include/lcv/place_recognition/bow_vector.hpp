// BowVector: the bag-of-words vector of one image: sparse (word, weight) entries sorted by word,
// weights TF-IDF and L1-normalised (D. Nister and H. Stewenius, "Scalable Recognition with a
// Vocabulary Tree", CVPR 2006, section 4; D. Galvez-Lopez and J. D. Tardos, "Bags of Binary Words
// for Fast Place Recognition in Image Sequences", IEEE T-RO 2012, section IV-A).
//
// Contract
// - init(capacity) allocates the entries and a word scratch array of `capacity` each (8 + 4 bytes
//   per entry): capacity = the most features an image may have. Nothing else allocates: filling the
//   vector (Vocabulary::transform) reuses these arrays.
// - Entries are strictly increasing in word, every weight > 0, and the weights sum to 1 (or the
//   vector is empty). Words whose idf is 0 (seen in every training image) carry no information and
//   are left out.
// - l1_score(a, b) = 1 - |a - b|_1 / 2 = sum over common words of min(a_w, b_w) (weights are
//   positive and L1-normalised), in [0, 1]: O(|a| + |b|).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/status.hpp"

namespace lcv {

/// A vocabulary word: the index of a leaf of the vocabulary tree.
using WordId = std::uint32_t;

struct BowEntry {
  WordId word = 0;
  float weight = 0.0F;
};

class BowVector {
 public:
  BowVector() noexcept = default;
  BowVector(const BowVector&) = delete;
  BowVector& operator=(const BowVector&) = delete;
  BowVector(BowVector&&) noexcept = default;
  BowVector& operator=(BowVector&&) noexcept = default;
  ~BowVector() = default;

  /// Allocates room for `capacity` entries (the only allocation); the vector becomes empty.
  [[nodiscard]] Status init(std::uint32_t capacity);

  [[nodiscard]] std::uint32_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::uint32_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] const BowEntry* entries() const noexcept { return entries_.get(); }
  [[nodiscard]] const BowEntry& operator[](std::uint32_t i) const noexcept { return entries_[i]; }
  void clear() noexcept { size_ = 0; }

  /// Builds the vector from the leaf words of an image's descriptors (`words`, any order, may
  /// repeat; count <= capacity()) and per-word idf weights (`idf`, indexed by word, `word_count`
  /// entries): weight_w = (occurrences of w) * idf_w, then L1-normalised. Sorts a copy of the
  /// words in the scratch array (std::sort, in place). O(count log count), no allocation.
  [[nodiscard]] Status assign_words(const WordId* words, std::uint32_t count, const float* idf,
                                    std::uint32_t word_count) noexcept;

  /// The scratch array of capacity() words, which assign_words may be given as `words` (the
  /// vocabulary writes an image's leaf words there). Its content is overwritten by assign_words.
  [[nodiscard]] WordId* word_scratch() noexcept { return scratch_.get(); }

  /// Sets the entries directly (tests, synthetic benchmarks): they must be strictly increasing in
  /// word with positive weights; they are L1-normalised. count <= capacity().
  [[nodiscard]] Status assign_entries(const BowEntry* entries, std::uint32_t count) noexcept;

 private:
  std::unique_ptr<BowEntry[]> entries_;
  std::unique_ptr<WordId[]> scratch_;
  std::uint32_t capacity_ = 0;
  std::uint32_t size_ = 0;
};

/// L1 similarity of two L1-normalised vectors, in [0, 1] (1: same distribution of words).
[[nodiscard]] float l1_score(const BowVector& a, const BowVector& b) noexcept;

}  // namespace lcv

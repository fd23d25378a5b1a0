// BitSet and BitMatrix: fixed-size sets of flags with population count and "select the k-th set
// bit", so that a sampler can draw uniformly from a set of flags (draw k in [0, count()), take
// select(k)).
//
// Contract
// - Size is fixed at init(), which makes the only allocations. Every other call is allocation-free.
// - BitSet keeps its population count up to date on every set/reset, and a two-level summary of
//   counts (per block of kBitsPerBlock bits and per superblock of kBitsPerSuperblock bits), so that
//     count()   is O(1),
//     select(k) is O(size / kBitsPerSuperblock + kBlocksPerSuperblock + kWordsPerBlock + 6):
//               bounded, about 150 word operations for 2.5 million bits.
// - BitMatrix stores rows contiguously (row-major, each row padded to whole 64-bit words); its
//   row_count and select_in_row are O(columns / 64).
// - Indices are unchecked in release builds (asserted in debug builds).
// Memory: BitSet about size/8 * (1 + 1/32) bytes; BitMatrix rows * ceil(columns/64) * 8 bytes.
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/status.hpp"

namespace lcv {

/// Index of the k-th (0-based) set bit of `word`. Precondition: k < popcount(word).
[[nodiscard]] unsigned select_in_word(std::uint64_t word, unsigned k) noexcept;

/// Number of set bits of `word`.
[[nodiscard]] inline unsigned popcount64(std::uint64_t word) noexcept {
  return static_cast<unsigned>(__builtin_popcountll(word));
}

class BitSet {
 public:
  static constexpr std::size_t kBitsPerWord = 64;
  static constexpr std::size_t kWordsPerBlock = 8;
  static constexpr std::size_t kBitsPerBlock = kBitsPerWord * kWordsPerBlock;  // 512
  static constexpr std::size_t kBlocksPerSuperblock = 64;
  static constexpr std::size_t kBitsPerSuperblock = kBitsPerBlock * kBlocksPerSuperblock;  // 32768
  /// Returned by select() and find_next() when there is no such bit.
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);

  BitSet() noexcept = default;

  /// Allocates `size` bits, all clear. Calling it again re-initialises.
  Status init(std::size_t size);

  [[nodiscard]] bool test(std::size_t index) const noexcept {
    assert(index < size_);
    return (words_[index / kBitsPerWord] >> (index % kBitsPerWord)) & 1U;
  }
  /// Sets bit `index`; returns true when it was clear before.
  bool set(std::size_t index) noexcept;
  /// Clears bit `index`; returns true when it was set before.
  bool reset(std::size_t index) noexcept;
  void assign(std::size_t index, bool value) noexcept {
    if (value) {
      set(index);
    } else {
      reset(index);
    }
  }
  /// Clears every bit. O(size / 64).
  void reset_all() noexcept;

  /// Number of set bits. O(1).
  [[nodiscard]] std::size_t count() const noexcept { return count_; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool any() const noexcept { return count_ > 0; }

  /// Index of the k-th (0-based) set bit, or kNone when k >= count().
  [[nodiscard]] std::size_t select(std::size_t k) const noexcept;
  /// Smallest set index >= from, or kNone.
  [[nodiscard]] std::size_t find_next(std::size_t from) const noexcept;

  /// Bytes held (words and summaries).
  [[nodiscard]] std::size_t storage_bytes() const noexcept;

 private:
  std::unique_ptr<std::uint64_t[]> words_;
  std::unique_ptr<std::uint16_t[]> block_counts_;       // set bits per block, <= 512
  std::unique_ptr<std::uint32_t[]> superblock_counts_;  // set bits per superblock, <= 32768
  std::size_t size_ = 0;
  std::size_t word_count_ = 0;
  std::size_t block_count_ = 0;
  std::size_t superblock_count_ = 0;
  std::size_t count_ = 0;
};

class BitMatrix {
 public:
  static constexpr std::size_t kNone = BitSet::kNone;

  BitMatrix() noexcept = default;

  /// Allocates rows x columns bits, all clear. Calling it again re-initialises.
  Status init(std::size_t rows, std::size_t columns);

  [[nodiscard]] bool test(std::size_t row, std::size_t column) const noexcept {
    return (word(row, column) >> (column % 64)) & 1U;
  }
  void set(std::size_t row, std::size_t column) noexcept {
    word(row, column) |= std::uint64_t{1} << (column % 64);
  }
  void reset(std::size_t row, std::size_t column) noexcept {
    word(row, column) &= ~(std::uint64_t{1} << (column % 64));
  }
  void assign(std::size_t row, std::size_t column, bool value) noexcept {
    if (value) {
      set(row, column);
    } else {
      reset(row, column);
    }
  }
  /// Clears every bit of `row`. O(columns / 64).
  void reset_row(std::size_t row) noexcept;
  /// Clears every bit of `column`. O(rows).
  void reset_column(std::size_t column) noexcept;

  /// Set bits in `row`. O(columns / 64).
  [[nodiscard]] std::size_t row_count(std::size_t row) const noexcept;
  /// Column of the k-th (0-based) set bit in `row`, or kNone. O(columns / 64).
  [[nodiscard]] std::size_t select_in_row(std::size_t row, std::size_t k) const noexcept;

  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }
  [[nodiscard]] std::size_t columns() const noexcept { return columns_; }
  [[nodiscard]] std::size_t storage_bytes() const noexcept { return rows_ * words_per_row_ * 8; }

 private:
  [[nodiscard]] std::uint64_t& word(std::size_t row, std::size_t column) noexcept {
    assert(row < rows_ && column < columns_);
    return words_[row * words_per_row_ + column / 64];
  }
  [[nodiscard]] const std::uint64_t& word(std::size_t row, std::size_t column) const noexcept {
    assert(row < rows_ && column < columns_);
    return words_[row * words_per_row_ + column / 64];
  }

  std::unique_ptr<std::uint64_t[]> words_;
  std::size_t rows_ = 0;
  std::size_t columns_ = 0;
  std::size_t words_per_row_ = 0;
};

}  // namespace lcv

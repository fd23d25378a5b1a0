#include "lcv/core/bit_set.hpp"

#include <algorithm>
#include <new>

namespace lcv {

unsigned select_in_word(std::uint64_t word, unsigned k) noexcept {
  assert(k < popcount64(word));
  // Binary search over halves: six steps whatever the word.
  unsigned position = 0;
  for (unsigned width = 32; width > 0; width /= 2) {
    const std::uint64_t low_mask = (std::uint64_t{1} << width) - 1;
    const unsigned low_count = popcount64(word & low_mask);
    if (k >= low_count) {
      k -= low_count;
      word >>= width;
      position += width;
    } else {
      word &= low_mask;
    }
  }
  return position;
}

namespace {

std::size_t ceil_div(std::size_t a, std::size_t b) noexcept {
  return (a + b - 1) / b;
}

}  // namespace

Status BitSet::init(std::size_t size) {
  size_ = size;
  word_count_ = ceil_div(size, kBitsPerWord);
  block_count_ = ceil_div(word_count_, kWordsPerBlock);
  superblock_count_ = ceil_div(block_count_, kBlocksPerSuperblock);
  // Round the words up to whole blocks so that block scans need no bounds check.
  const std::size_t padded_words = std::max<std::size_t>(1, block_count_ * kWordsPerBlock);
  words_.reset(new (std::nothrow) std::uint64_t[padded_words]());
  block_counts_.reset(new (std::nothrow) std::uint16_t[std::max<std::size_t>(1, block_count_)]());
  superblock_counts_.reset(new (std::nothrow)
                               std::uint32_t[std::max<std::size_t>(1, superblock_count_)]());
  count_ = 0;
  if (!words_ || !block_counts_ || !superblock_counts_) {
    size_ = 0;
    return Status::error(StatusCode::kCapacityExceeded, "BitSet: cannot allocate %zu bits", size);
  }
  return Status();
}

bool BitSet::set(std::size_t index) noexcept {
  assert(index < size_);
  std::uint64_t& word = words_[index / kBitsPerWord];
  const std::uint64_t mask = std::uint64_t{1} << (index % kBitsPerWord);
  if (word & mask) {
    return false;
  }
  word |= mask;
  ++block_counts_[index / kBitsPerBlock];
  ++superblock_counts_[index / kBitsPerSuperblock];
  ++count_;
  return true;
}

bool BitSet::reset(std::size_t index) noexcept {
  assert(index < size_);
  std::uint64_t& word = words_[index / kBitsPerWord];
  const std::uint64_t mask = std::uint64_t{1} << (index % kBitsPerWord);
  if (!(word & mask)) {
    return false;
  }
  word &= ~mask;
  --block_counts_[index / kBitsPerBlock];
  --superblock_counts_[index / kBitsPerSuperblock];
  --count_;
  return true;
}

void BitSet::reset_all() noexcept {
  std::fill_n(words_.get(), block_count_ * kWordsPerBlock, std::uint64_t{0});
  std::fill_n(block_counts_.get(), block_count_, std::uint16_t{0});
  std::fill_n(superblock_counts_.get(), superblock_count_, std::uint32_t{0});
  count_ = 0;
}

std::size_t BitSet::select(std::size_t k) const noexcept {
  if (k >= count_) {
    return kNone;
  }
  std::size_t superblock = 0;
  while (k >= superblock_counts_[superblock]) {
    k -= superblock_counts_[superblock];
    ++superblock;
  }
  std::size_t block = superblock * kBlocksPerSuperblock;
  while (k >= block_counts_[block]) {
    k -= block_counts_[block];
    ++block;
  }
  std::size_t word_index = block * kWordsPerBlock;
  for (;;) {
    const unsigned in_word = popcount64(words_[word_index]);
    if (k < in_word) {
      break;
    }
    k -= in_word;
    ++word_index;
  }
  return word_index * kBitsPerWord + select_in_word(words_[word_index], static_cast<unsigned>(k));
}

std::size_t BitSet::find_next(std::size_t from) const noexcept {
  if (from >= size_) {
    return kNone;
  }
  std::size_t word_index = from / kBitsPerWord;
  std::uint64_t word = words_[word_index] & (~std::uint64_t{0} << (from % kBitsPerWord));
  for (;;) {
    if (word != 0) {
      const std::size_t index =
          word_index * kBitsPerWord + static_cast<std::size_t>(__builtin_ctzll(word));
      return index < size_ ? index : kNone;
    }
    ++word_index;
    if (word_index >= word_count_) {
      return kNone;
    }
    // Skip whole empty blocks at block boundaries.
    while (word_index % kWordsPerBlock == 0 && word_index < word_count_ &&
           block_counts_[word_index / kWordsPerBlock] == 0) {
      word_index += kWordsPerBlock;
    }
    if (word_index >= word_count_) {
      return kNone;
    }
    word = words_[word_index];
  }
}

std::size_t BitSet::storage_bytes() const noexcept {
  return block_count_ * kWordsPerBlock * sizeof(std::uint64_t) +
         block_count_ * sizeof(std::uint16_t) + superblock_count_ * sizeof(std::uint32_t);
}

Status BitMatrix::init(std::size_t rows, std::size_t columns) {
  rows_ = rows;
  columns_ = columns;
  words_per_row_ = ceil_div(columns, 64);
  words_.reset(new (std::nothrow) std::uint64_t[std::max<std::size_t>(1, rows * words_per_row_)]());
  if (!words_) {
    rows_ = columns_ = words_per_row_ = 0;
    return Status::error(StatusCode::kCapacityExceeded, "BitMatrix: cannot allocate %zu x %zu bits",
                         rows, columns);
  }
  return Status();
}

void BitMatrix::reset_row(std::size_t row) noexcept {
  assert(row < rows_);
  std::fill_n(words_.get() + row * words_per_row_, words_per_row_, std::uint64_t{0});
}

void BitMatrix::reset_column(std::size_t column) noexcept {
  for (std::size_t row = 0; row < rows_; ++row) {
    reset(row, column);
  }
}

std::size_t BitMatrix::row_count(std::size_t row) const noexcept {
  assert(row < rows_);
  const std::uint64_t* words = words_.get() + row * words_per_row_;
  std::size_t count = 0;
  for (std::size_t i = 0; i < words_per_row_; ++i) {
    count += popcount64(words[i]);
  }
  return count;
}

std::size_t BitMatrix::select_in_row(std::size_t row, std::size_t k) const noexcept {
  assert(row < rows_);
  const std::uint64_t* words = words_.get() + row * words_per_row_;
  for (std::size_t i = 0; i < words_per_row_; ++i) {
    const unsigned in_word = popcount64(words[i]);
    if (k < in_word) {
      return i * 64 + select_in_word(words[i], static_cast<unsigned>(k));
    }
    k -= in_word;
  }
  return kNone;
}

}  // namespace lcv

#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/core/bit_set.hpp"
#include "lcv/core/random.hpp"

TEST(SelectInWord, EveryPositionOfEveryKnownWord) {
  lcv::Pcg32 random(7, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::uint64_t word = random.next_u64() & random.next_u64();
    unsigned k = 0;
    for (unsigned bit = 0; bit < 64; ++bit) {
      if ((word >> bit) & 1U) {
        ASSERT_EQ(lcv::select_in_word(word, k), bit) << std::hex << word << " k=" << k;
        ++k;
      }
    }
    ASSERT_EQ(k, lcv::popcount64(word));
  }
  EXPECT_EQ(lcv::select_in_word(~std::uint64_t{0}, 63), 63U);
  EXPECT_EQ(lcv::select_in_word(std::uint64_t{1} << 63, 0), 63U);
}

TEST(BitSet, SizeOne) {
  lcv::BitSet bits;
  ASSERT_TRUE(bits.init(1).ok());
  EXPECT_EQ(bits.count(), 0U);
  EXPECT_EQ(bits.select(0), lcv::BitSet::kNone);
  EXPECT_TRUE(bits.set(0));
  EXPECT_FALSE(bits.set(0));  // already set: count unchanged
  EXPECT_EQ(bits.count(), 1U);
  EXPECT_EQ(bits.select(0), 0U);
  EXPECT_EQ(bits.find_next(0), 0U);
  EXPECT_TRUE(bits.reset(0));
  EXPECT_FALSE(bits.reset(0));
  EXPECT_EQ(bits.count(), 0U);
  EXPECT_EQ(bits.find_next(0), lcv::BitSet::kNone);
}

// Random operations against a std::set model, across block and superblock boundaries.
TEST(BitSet, MatchesASetModelUnderRandomOperations) {
  constexpr std::size_t kSize = 100003;  // not a multiple of any block size
  lcv::BitSet bits;
  ASSERT_TRUE(bits.init(kSize).ok());
  std::set<std::size_t> model;
  lcv::Pcg32 random(2024, 3);
  for (int step = 0; step < 200000; ++step) {
    const std::size_t index = random.uniform_below(static_cast<std::uint32_t>(kSize));
    if (random.bernoulli(0.6)) {
      EXPECT_EQ(bits.set(index), model.insert(index).second);
    } else {
      EXPECT_EQ(bits.reset(index), model.erase(index) == 1U);
    }
  }
  ASSERT_EQ(bits.count(), model.size());
  std::size_t k = 0;
  std::size_t previous = 0;
  for (const std::size_t index : model) {
    ASSERT_EQ(bits.select(k), index);
    ASSERT_TRUE(bits.test(index));
    ASSERT_EQ(bits.find_next(k == 0 ? 0 : previous + 1), index);
    previous = index;
    ++k;
  }
  EXPECT_EQ(bits.select(model.size()), lcv::BitSet::kNone);
  EXPECT_EQ(bits.find_next(*model.rbegin() + 1), lcv::BitSet::kNone);
}

TEST(BitSet, SparseBitsFarApart) {
  lcv::BitSet bits;
  ASSERT_TRUE(bits.init(5000000).ok());
  const std::vector<std::size_t> indices = {0, 511, 512, 32767, 32768, 1000000, 4999999};
  for (const std::size_t index : indices) {
    bits.set(index);
  }
  for (std::size_t k = 0; k < indices.size(); ++k) {
    EXPECT_EQ(bits.select(k), indices[k]);
  }
  EXPECT_EQ(bits.find_next(32769), 1000000U);
  bits.reset_all();
  EXPECT_EQ(bits.count(), 0U);
  EXPECT_EQ(bits.find_next(0), lcv::BitSet::kNone);
}

TEST(BitSet, UniformDrawsByCountAndSelectAllocateNothing) {
  lcv::BitSet bits;
  ASSERT_TRUE(bits.init(1000000).ok());
  for (std::size_t i = 0; i < 1000000; i += 3) {
    bits.set(i);
  }
  lcv::Pcg32 random(1, 1);
  lcv::test::AllocationGuard guard;
  std::size_t draws_on_set_bits = 0;
  for (int draw = 0; draw < 100000; ++draw) {
    const std::size_t k = random.uniform_below(static_cast<std::uint32_t>(bits.count()));
    const std::size_t index = bits.select(k);
    draws_on_set_bits += (index % 3 == 0 && bits.test(index)) ? 1U : 0U;
    bits.reset(index);
    bits.set(index);
  }
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_EQ(draws_on_set_bits, 100000U);
}

TEST(BitMatrix, RowsAndColumns) {
  lcv::BitMatrix matrix;
  ASSERT_TRUE(matrix.init(3, 130).ok());
  matrix.set(0, 0);
  matrix.set(0, 129);
  matrix.set(1, 64);
  matrix.set(2, 63);
  matrix.set(2, 64);
  EXPECT_EQ(matrix.row_count(0), 2U);
  EXPECT_EQ(matrix.row_count(1), 1U);
  EXPECT_EQ(matrix.select_in_row(0, 1), 129U);
  EXPECT_EQ(matrix.select_in_row(2, 0), 63U);
  EXPECT_EQ(matrix.select_in_row(2, 1), 64U);
  EXPECT_EQ(matrix.select_in_row(2, 2), lcv::BitMatrix::kNone);
  EXPECT_TRUE(matrix.test(1, 64));
  EXPECT_FALSE(matrix.test(1, 63));
  matrix.reset_column(64);
  EXPECT_FALSE(matrix.test(1, 64));
  EXPECT_FALSE(matrix.test(2, 64));
  EXPECT_TRUE(matrix.test(2, 63));
  matrix.reset_row(0);
  EXPECT_EQ(matrix.row_count(0), 0U);
  EXPECT_EQ(matrix.storage_bytes(), 3U * 3U * 8U);
}

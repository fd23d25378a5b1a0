#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "lcv/core/random.hpp"
#include "lcv/guided_sampling/ranked_index.hpp"

TEST(RankedIndex, StaysSortedUnderIncrementsInsertsAndRemovals) {
  constexpr std::uint32_t kCapacity = 64;
  lcv::RankedIndex index;
  ASSERT_TRUE(index.init(kCapacity).ok());
  std::vector<bool> held(kCapacity, false);
  lcv::Pcg32 random(3, 3);
  for (int step = 0; step < 20000; ++step) {
    const std::uint32_t slot = random.uniform_below(kCapacity);
    const double u = random.uniform_real();
    if (!held[slot]) {
      index.insert(slot, random.uniform_below(5));
      held[slot] = true;
    } else if (u < 0.1) {
      index.remove(slot);
      held[slot] = false;
    } else {
      const std::uint32_t before = index.key(slot);
      index.increment(slot);
      ASSERT_EQ(index.key(slot), before + 1);
    }
    // Sorted, and a permutation of the held slots.
    std::size_t held_count = 0;
    for (std::uint32_t s = 0; s < kCapacity; ++s) {
      ASSERT_EQ(index.contains(s), held[s]);
      held_count += held[s] ? 1U : 0U;
    }
    ASSERT_EQ(index.size(), held_count);
    for (std::size_t rank = 1; rank < index.size(); ++rank) {
      ASSERT_LE(index.key(index.at(rank - 1)), index.key(index.at(rank)));
    }
  }
}

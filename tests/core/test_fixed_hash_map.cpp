#include <gtest/gtest.h>

#include <cstdint>
#include <unordered_map>

#include "allocation_guard.hpp"
#include "lcv/core/fixed_hash_map.hpp"
#include "lcv/core/random.hpp"

TEST(FixedHashMap, InsertFindEraseCapacityOne) {
  lcv::FixedHashMap<std::uint32_t> map;
  ASSERT_TRUE(map.init(1).ok());
  EXPECT_FALSE(map.contains(5));
  EXPECT_TRUE(map.insert(5, 50));
  EXPECT_FALSE(map.insert(6, 60));  // full
  EXPECT_TRUE(map.insert(5, 55));   // overwrite of a held key is allowed
  ASSERT_NE(map.find(5), nullptr);
  EXPECT_EQ(*map.find(5), 55U);
  EXPECT_TRUE(map.erase(5));
  EXPECT_FALSE(map.erase(5));
  EXPECT_TRUE(map.insert(6, 60));
  EXPECT_EQ(map.size(), 1U);
}

// Random inserts and erases at full load against std::unordered_map; backward-shift deletion must
// keep every remaining key findable.
TEST(FixedHashMap, MatchesAStandardMapUnderChurn) {
  constexpr std::size_t kEntries = 5000;
  lcv::FixedHashMap<std::uint64_t> map;
  ASSERT_TRUE(map.init(kEntries).ok());
  std::unordered_map<std::uint64_t, std::uint64_t> model;
  lcv::Pcg32 random(11, 2);
  for (int step = 0; step < 200000; ++step) {
    const std::uint64_t key = random.uniform_below(20000);  // collisions of home slots are common
    if (random.bernoulli(0.55)) {
      const bool inserted = map.insert(key, key * 7);
      if (model.count(key) != 0 || model.size() < kEntries) {
        ASSERT_TRUE(inserted);
        model[key] = key * 7;
      } else {
        ASSERT_FALSE(inserted);
      }
    } else {
      ASSERT_EQ(map.erase(key), model.erase(key) == 1U);
    }
    ASSERT_EQ(map.size(), model.size());
  }
  for (std::uint64_t key = 0; key < 20000; ++key) {
    const std::uint64_t* value = map.find(key);
    const auto it = model.find(key);
    ASSERT_EQ(value != nullptr, it != model.end()) << key;
    if (value != nullptr) {
      ASSERT_EQ(*value, it->second);
    }
  }
}

TEST(FixedHashMap, OperationsAfterInitAllocateNothing) {
  lcv::FixedHashMap<std::uint32_t> map;
  ASSERT_TRUE(map.init(1000).ok());
  EXPECT_EQ(map.slot_count(), 2048U);  // >= 4/3 * 1000
  EXPECT_FALSE(map.insert(lcv::FixedHashMap<std::uint32_t>::kEmptyKey, 1));
  lcv::test::AllocationGuard guard;
  for (std::uint32_t round = 0; round < 100; ++round) {
    for (std::uint32_t i = 0; i < 1000; ++i) {
      ASSERT_TRUE(map.insert((std::uint64_t{round} << 32U) | i, i));
    }
    for (std::uint32_t i = 0; i < 1000; ++i) {
      ASSERT_TRUE(map.erase((std::uint64_t{round} << 32U) | i));
    }
  }
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_EQ(map.size(), 0U);
}

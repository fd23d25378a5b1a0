#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "allocation_guard.hpp"
#include "lcv/core/ring_buffer.hpp"

namespace {

struct Item {
  std::uint64_t id = 0;
  double payload[3] = {};
};

}  // namespace

TEST(RingBuffer, InitRejectsZeroCapacity) {
  lcv::RingBuffer<int> buffer;
  const lcv::Status status = buffer.init(0);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.code(), lcv::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(status.message()).find("capacity"), std::string::npos);
}

TEST(RingBuffer, CapacityOneOverwritesEveryPush) {
  lcv::RingBuffer<int> buffer;
  ASSERT_TRUE(buffer.init(1).ok());
  EXPECT_TRUE(buffer.empty());
  const lcv::PushResult first = buffer.push(10);
  EXPECT_EQ(first.sequence, 0U);
  EXPECT_FALSE(first.overwritten);
  EXPECT_TRUE(buffer.full());
  for (int i = 1; i < 100; ++i) {
    const lcv::PushResult result = buffer.push(10 + i);
    EXPECT_EQ(result.sequence, static_cast<std::uint64_t>(i));
    EXPECT_TRUE(result.overwritten);
    EXPECT_EQ(result.overwritten_sequence, static_cast<std::uint64_t>(i - 1));
    EXPECT_EQ(buffer.size(), 1U);
    EXPECT_FALSE(buffer.contains(static_cast<std::uint64_t>(i - 1)));
    EXPECT_TRUE(buffer.contains(static_cast<std::uint64_t>(i)));
    EXPECT_EQ(buffer.at(static_cast<std::uint64_t>(i)), 10 + i);
    EXPECT_EQ(buffer.oldest(), buffer.newest());
  }
  EXPECT_EQ(buffer.overwritten_count(), 99U);
}

TEST(RingBuffer, SequenceNumbersStayValidAcrossManyWrapArounds) {
  constexpr std::size_t kCapacity = 7;
  lcv::RingBuffer<std::uint64_t> buffer;
  ASSERT_TRUE(buffer.init(kCapacity).ok());
  for (std::uint64_t i = 0; i < 1000; ++i) {
    const lcv::PushResult result = buffer.push(i * 3);
    EXPECT_EQ(result.sequence, i);
    EXPECT_EQ(result.overwritten, i >= kCapacity);
    if (result.overwritten) {
      EXPECT_EQ(result.overwritten_sequence, i - kCapacity);
    }
    // Exactly the last kCapacity sequence numbers are held, with their own values.
    const std::uint64_t oldest = i + 1 > kCapacity ? i + 1 - kCapacity : 0;
    EXPECT_EQ(buffer.oldest_sequence(), oldest);
    EXPECT_EQ(buffer.next_sequence(), i + 1);
    for (std::uint64_t s = oldest; s <= i; ++s) {
      ASSERT_TRUE(buffer.contains(s));
      ASSERT_EQ(buffer.at(s), s * 3);
    }
    if (oldest > 0) {
      EXPECT_FALSE(buffer.contains(oldest - 1));
      EXPECT_EQ(buffer.find(oldest - 1), nullptr);
    }
    EXPECT_FALSE(buffer.contains(i + 1));
  }
  EXPECT_EQ(buffer.overwritten_count(), 1000U - kCapacity);
}

TEST(RingBuffer, PopAndClearKeepSequenceNumbersMonotonic) {
  lcv::InlineRingBuffer<int, 4> buffer;
  for (int i = 0; i < 3; ++i) {
    buffer.push(i);
  }
  buffer.pop_oldest();
  EXPECT_EQ(buffer.oldest_sequence(), 1U);
  EXPECT_EQ(buffer.oldest(), 1);
  EXPECT_EQ(buffer.size(), 2U);
  buffer.clear();
  EXPECT_TRUE(buffer.empty());
  EXPECT_FALSE(buffer.contains(2));
  EXPECT_EQ(buffer.push(42).sequence, 3U);
  EXPECT_EQ(buffer.at(3), 42);
}

TEST(RingBuffer, InlineCapacityIsInTheType) {
  lcv::InlineRingBuffer<Item, 16> buffer;
  EXPECT_EQ(buffer.capacity(), 16U);
  lcv::RingBufferBase<Item>& base = buffer;  // APIs take the capacity-free base
  for (std::uint64_t i = 0; i < 40; ++i) {
    Item item;
    item.id = i;
    base.push(item);
  }
  EXPECT_EQ(base.oldest().id, 24U);
  EXPECT_EQ(base.newest().id, 39U);
  EXPECT_EQ(base.overwritten_count(), 24U);
}

TEST(RingBuffer, MillionPushesAllocateNothing) {
  constexpr std::size_t kCapacity = 1000;
  constexpr std::uint64_t kPushes = 1000000;
  lcv::RingBuffer<Item> buffer;
  ASSERT_TRUE(buffer.init(kCapacity).ok());
  std::uint64_t overwrites_reported = 0;
  std::uint64_t checksum = 0;
  lcv::test::AllocationGuard guard;
  for (std::uint64_t i = 0; i < kPushes; ++i) {
    Item item;
    item.id = i;
    item.payload[0] = static_cast<double>(i);
    const lcv::PushResult result = buffer.push(item);
    overwrites_reported += result.overwritten ? 1U : 0U;
    checksum += buffer.at(result.sequence).id;
  }
  const std::uint64_t allocations = guard.allocations();
  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ(overwrites_reported, kPushes - kCapacity);
  EXPECT_EQ(buffer.overwritten_count(), kPushes - kCapacity);
  EXPECT_EQ(checksum, kPushes * (kPushes - 1) / 2);
  EXPECT_EQ(buffer.oldest().id, kPushes - kCapacity);
  EXPECT_EQ(buffer.storage_bytes(), kCapacity * sizeof(Item));
}

#include <gtest/gtest.h>

#include <cstdint>

#include "allocation_guard.hpp"
#include "lcv/core/arena.hpp"

TEST(Arena, AlignsAndRefusesWhatDoesNotFit) {
  lcv::Arena arena;
  ASSERT_TRUE(arena.init(256).ok());
  void* byte = arena.allocate(1, 1);
  ASSERT_NE(byte, nullptr);
  auto* doubles = arena.allocate_array<double>(4);
  ASSERT_NE(doubles, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(doubles) % alignof(double), 0U);
  EXPECT_EQ(doubles[3], 0.0);  // value-initialised
  void* aligned = arena.allocate(16, 64);
  ASSERT_NE(aligned, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(aligned) % 64, 0U);
  const std::size_t used = arena.used();
  EXPECT_EQ(arena.allocate(arena.remaining() + 1, 1), nullptr);  // too big: refused, nothing used
  EXPECT_EQ(arena.used(), used);
  EXPECT_EQ(arena.allocate(8, 3), nullptr);  // not a power of two
  EXPECT_EQ(arena.allocate_array<double>(static_cast<std::size_t>(-1) / 4), nullptr);  // overflow
}

TEST(Arena, ResetReusesMemoryAndKeepsHighWaterMark) {
  lcv::Arena arena;
  ASSERT_TRUE(arena.init(1024).ok());
  lcv::test::AllocationGuard guard;
  for (int round = 0; round < 1000; ++round) {
    arena.reset();
    ASSERT_NE(arena.allocate_array<std::uint32_t>(100), nullptr);
  }
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_EQ(arena.used(), 400U);
  EXPECT_GE(arena.high_water_mark(), 400U);
}

TEST(Arena, AttachedBufferNeedsNoHeap) {
  alignas(16) static unsigned char buffer[64];
  lcv::Arena arena;
  lcv::test::AllocationGuard guard;
  arena.attach(buffer, sizeof(buffer));
  EXPECT_NE(arena.allocate(64, 1), nullptr);
  EXPECT_EQ(arena.allocate(1, 1), nullptr);
  EXPECT_EQ(guard.allocations(), 0U);
}

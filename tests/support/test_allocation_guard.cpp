// The allocation guard itself: it must see allocations of every kind, or every zero-allocation test
// built on it would pass for nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "allocation_guard.hpp"

namespace {

// Opaque sinks so the compiler cannot elide the allocations under test.
void* volatile g_sink = nullptr;
void* (*volatile g_malloc)(std::size_t) = std::malloc;
void (*volatile g_free)(void*) = std::free;

}  // namespace

TEST(AllocationGuard, IsActiveInThisBuild) {
  EXPECT_TRUE(lcv::test::allocation_counting_active());
}

TEST(AllocationGuard, CountsMallocAndFree) {
  lcv::test::AllocationGuard guard;
  void* memory = g_malloc(100);
  g_sink = memory;
  EXPECT_EQ(guard.allocations(), 1U);
  EXPECT_GE(guard.bytes(), 100U);
  g_free(memory);
  EXPECT_EQ(guard.deallocations(), 1U);
}

TEST(AllocationGuard, CountsOperatorNewAndContainers) {
  lcv::test::AllocationGuard guard;
  auto value = std::make_unique<int>(7);
  g_sink = value.get();
  EXPECT_GE(guard.allocations(), 1U);
  guard.restart();
  std::vector<double> values(1000, 1.0);
  g_sink = values.data();
  EXPECT_GE(guard.allocations(), 1U);
  guard.restart();
  std::string text(200, 'x');
  g_sink = text.data();
  EXPECT_GE(guard.allocations(), 1U);
}

TEST(AllocationGuard, CountsCallocReallocAndAligned) {
  lcv::test::AllocationGuard guard;
  void* memory = std::calloc(10, 10);
  g_sink = memory;
  memory = std::realloc(memory, 4000);
  g_sink = memory;
  std::free(memory);
  EXPECT_EQ(guard.allocations(), 2U);
  guard.restart();
  void* aligned = nullptr;
  ASSERT_EQ(posix_memalign(&aligned, 64, 256), 0);
  g_sink = aligned;
  std::free(aligned);
  EXPECT_EQ(guard.allocations(), 1U);
}

TEST(AllocationGuard, ZeroWhenNothingAllocates) {
  lcv::test::AllocationGuard guard;
  int sum = 0;
  for (int i = 0; i < 1000; ++i) {
    sum += i;
  }
  g_sink = &sum;
  EXPECT_EQ(guard.allocations(), 0U);
}

TEST(AllocationGuard, GuardsNest) {
  lcv::test::AllocationGuard outer;
  void* first = g_malloc(8);
  g_sink = first;
  {
    lcv::test::AllocationGuard inner;
    void* second = g_malloc(8);
    g_sink = second;
    EXPECT_EQ(inner.allocations(), 1U);
    g_free(second);
  }
  EXPECT_EQ(outer.allocations(), 2U);
  g_free(first);
}

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "allocation_guard.hpp"
#include "lcv/core/static_vector.hpp"

namespace {

// Counts live instances to check construction and destruction are paired.
struct Tracked {
  static int live;
  int value = 0;
  explicit Tracked(int v) : value(v) { ++live; }
  Tracked(const Tracked& other) : value(other.value) { ++live; }
  Tracked& operator=(const Tracked&) = default;
  ~Tracked() { --live; }
};
int Tracked::live = 0;

}  // namespace

TEST(StaticVector, CapacityOne) {
  lcv::StaticVector<int, 1> vector;
  EXPECT_TRUE(vector.empty());
  EXPECT_TRUE(vector.push_back(5));
  EXPECT_TRUE(vector.full());
  EXPECT_FALSE(vector.push_back(6));  // full: refused, nothing changed
  EXPECT_EQ(vector.size(), 1U);
  EXPECT_EQ(vector[0], 5);
  vector.pop_back();
  EXPECT_TRUE(vector.empty());
}

TEST(StaticVector, ConstructsAndDestroysElements) {
  Tracked::live = 0;
  {
    lcv::StaticVector<Tracked, 8> vector;
    for (int i = 0; i < 8; ++i) {
      ASSERT_TRUE(vector.emplace_back(i));
    }
    EXPECT_FALSE(vector.emplace_back(99));
    EXPECT_EQ(Tracked::live, 8);
    lcv::StaticVector<Tracked, 8> copy = vector;
    EXPECT_EQ(Tracked::live, 16);
    vector.erase_unordered(0);  // last element moves into slot 0
    EXPECT_EQ(vector.size(), 7U);
    EXPECT_EQ(vector[0].value, 7);
    EXPECT_EQ(Tracked::live, 15);
    int sum = 0;
    for (const Tracked& element : copy) {
      sum += element.value;
    }
    EXPECT_EQ(sum, 28);
  }
  EXPECT_EQ(Tracked::live, 0);
}

TEST(StaticVector, RepeatedFillAndClearAllocatesNothing) {
  lcv::StaticVector<double, 64> vector;
  lcv::test::AllocationGuard guard;
  double total = 0.0;
  for (int round = 0; round < 10000; ++round) {
    vector.clear();
    for (int i = 0; i < 64; ++i) {
      EXPECT_TRUE(vector.push_back(i));
    }
    total += vector.back();
  }
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_EQ(total, 630000.0);
}

TEST(StaticVector, HoldsMoveOnlyTypes) {
  lcv::StaticVector<std::unique_ptr<int>, 2> vector;
  EXPECT_TRUE(vector.push_back(std::make_unique<int>(3)));
  lcv::StaticVector<std::unique_ptr<int>, 2> moved = std::move(vector);
  EXPECT_EQ(*moved[0], 3);
  EXPECT_TRUE(vector.empty());  // NOLINT(bugprone-use-after-move): documented to be emptied
}

#include "lcv/pipeline/stage_timing.hpp"

#include <gtest/gtest.h>

#include "allocation_guard.hpp"

namespace lcv {
namespace {

TEST(StageTiming, BinsCoverTheirDurations) {
  for (std::uint64_t us : {1ULL, 2ULL, 9ULL, 10ULL, 99ULL, 1000ULL, 12345ULL, 999999ULL}) {
    const std::size_t bin = StageTimingTable::bin_of(us);
    EXPECT_GE(StageTimingTable::bin_upper_us(bin), static_cast<double>(us)) << us;
    if (bin > 0) {
      EXPECT_LE(StageTimingTable::bin_upper_us(bin - 1), static_cast<double>(us)) << us;
    }
  }
  EXPECT_EQ(StageTimingTable::bin_of(0), 0U);
  EXPECT_EQ(StageTimingTable::bin_of(~std::uint64_t{0}), StageTimingTable::kBins - 1);
}

TEST(StageTiming, QuantilesWithinOneBinOfTheExactValue) {
  StageTimingTable table;
  table.define(0, "odometry", 0);
  // 1..1000 us: exact p50 = 500, p99 = 990, max = 1000.
  for (std::uint64_t us = 1; us <= 1000; ++us) {
    table.record(0, us);
  }
  EXPECT_EQ(table.count(0), 1000U);
  EXPECT_EQ(table.max_us(0), 1000U);
  EXPECT_EQ(table.total_us(0), 500500U);
  EXPECT_GE(table.quantile_us(0, 0.5), 500.0);
  EXPECT_LE(table.quantile_us(0, 0.5), 500.0 * 1.024);
  EXPECT_GE(table.quantile_us(0, 0.99), 990.0);
  EXPECT_LE(table.quantile_us(0, 0.99), 1000.0);  // clamped to the exact maximum
  EXPECT_DOUBLE_EQ(table.quantile_us(0, 1.0), 1000.0);
}

TEST(StageTiming, OverrunsAndAllocationsAreCounted) {
  StageTimingTable table;
  table.define(2, "frame", 25000);
  EXPECT_EQ(table.stage_count(), 3U);
  EXPECT_STREQ(table.name(2), "frame");
  table.record(2, 24000);
  table.record(2, 25000);     // at the budget: not an overrun
  table.record(2, 25001, 3);  // over
  table.record(2, 90000, 0);  // over
  EXPECT_EQ(table.overruns(2), 2U);
  EXPECT_EQ(table.allocations(2), 3U);
  EXPECT_EQ(table.allocating_frames(2), 1U);
  EXPECT_EQ(table.max_allocations(2), 3U);
  table.reset();
  EXPECT_EQ(table.count(2), 0U);
  EXPECT_EQ(table.budget_us(2), 25000U);
  EXPECT_EQ(table.quantile_us(2, 0.5), 0.0);
}

TEST(StageTiming, RecordingAllocatesNothing) {
  StageTimingTable table;
  table.define(0, "sampling", 100);
  table.record(0, 1);  // first use computes the bin edges
  test::AllocationGuard guard;
  for (std::uint64_t i = 0; i < 100000; ++i) {
    table.record(0, i % 5000);
  }
  EXPECT_GT(table.quantile_us(0, 0.99), 0.0);
  EXPECT_EQ(guard.allocations(), 0U);
}

}  // namespace
}  // namespace lcv

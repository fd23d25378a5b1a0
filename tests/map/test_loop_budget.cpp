#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "lcv/map/loop_budget.hpp"

namespace {

TEST(LoopBudget, BurstZeroIsNoLimit) {
  lcv::LoopBudget budget;
  ASSERT_TRUE(budget.init(10, 30, 0).ok());
  EXPECT_FALSE(budget.limited());
  for (int n = 0; n < 1000; ++n) {
    ASSERT_TRUE(budget.take());
  }
}

TEST(LoopBudget, TheBucketStartsFullRefillsAtTheRateAndNeverOverflows) {
  // 100 loops over 300 frames, bucket 20: 80 loops accrue over the 300 frames (4 every 15).
  lcv::LoopBudget budget;
  ASSERT_TRUE(budget.init(100, 300, 20).ok());
  EXPECT_EQ(budget.available(), 20U);
  for (int n = 0; n < 20; ++n) {
    ASSERT_TRUE(budget.take());
  }
  EXPECT_FALSE(budget.take());  // empty: kept out
  for (int f = 0; f < 14; ++f) {
    budget.add_frame();
  }
  EXPECT_EQ(budget.available(), 3U);  // 14 x 80 / 300 = 3.7
  budget.add_frame();
  EXPECT_EQ(budget.available(), 4U);  // 15 frames: exactly 4
  for (int f = 0; f < 10000; ++f) {
    budget.add_frame();
  }
  EXPECT_EQ(budget.available(), 20U);  // full, not more
}

TEST(LoopBudget, AGreedyDriveGetsTheMapsLoopsSpreadOverItsFrames) {
  // Two loops wanted every frame: over the frame capacity the map gets max_loops, spread over
  // the whole drive (every window of 1000 frames after the first gets its 1800 / 6 = 300).
  for (const std::size_t burst : {std::size_t{50}, std::size_t{2000}, std::size_t{100000}}) {
    SCOPED_TRACE(burst);
    lcv::LoopBudget budget;
    ASSERT_TRUE(budget.init(2000, 6000, burst).ok());
    const std::size_t bucket = std::min<std::size_t>(burst, 1000);
    std::size_t taken = 0;
    std::size_t taken_in_window = 0;
    for (int f = 0; f < 6000; ++f) {
      budget.add_frame();
      for (int n = 0; n < 2; ++n) {
        if (budget.take()) {
          ++taken;
          ++taken_in_window;
        }
      }
      if (f % 1000 == 999) {
        if (f > 999) {
          EXPECT_NEAR(static_cast<double>(taken_in_window),
                      (2000.0 - static_cast<double>(bucket)) / 6.0, 1.0)
              << f;
        }
        taken_in_window = 0;
      }
    }
    // At most max_loops; one fewer since the full bucket cannot bank the first frame's share.
    EXPECT_LE(taken, 2000U);
    EXPECT_GE(taken, 1999U);
  }
}

TEST(LoopBudget, AReplayEndsWhereTheLiveRunWas) {
  // A resume rebuilds the budget from the checkpoint's frames and in-map loops (Pipeline::
  // restore): it must end with what the live run had, so that the resumed part goes on the same.
  lcv::LoopBudget live;
  ASSERT_TRUE(live.init(300, 1000, 10).ok());
  std::vector<std::uint32_t> taken_at;
  for (std::uint32_t f = 0; f < 400; ++f) {
    live.add_frame();
    const int wanted = f >= 100 && f % 7 != 0 ? 2 : 0;  // no loops, then a revisit
    for (int n = 0; n < wanted; ++n) {
      if (live.take()) {
        taken_at.push_back(f);
      }
    }
  }
  ASSERT_GT(taken_at.size(), 10U);
  lcv::LoopBudget replayed;
  ASSERT_TRUE(replayed.init(300, 1000, 10).ok());
  replayed.replay(400, taken_at.size(), [&](std::size_t n) { return taken_at[n]; });
  for (std::uint32_t f = 400; f < 600; ++f) {  // both go on alike
    live.add_frame();
    replayed.add_frame();
    ASSERT_EQ(live.available(), replayed.available()) << f;
    ASSERT_EQ(live.take(), replayed.take()) << f;
  }
  // Started full again (no replay), the budget would give out more than the live run.
  lcv::LoopBudget fresh;
  ASSERT_TRUE(fresh.init(300, 1000, 10).ok());
  fresh.add_frame();
  EXPECT_GT(fresh.available(), live.available());
}

TEST(LoopBudget, RejectsAZeroCapacity) {
  lcv::LoopBudget budget;
  EXPECT_FALSE(budget.init(0, 100, 10).ok());
  EXPECT_FALSE(budget.init(100, 0, 10).ok());
}

}  // namespace

#include <gtest/gtest.h>

#include "lcv/evaluation/metrics.hpp"

// Four query frames with a partner; verified pairs with known inlier counts.
TEST(PrecisionRecall, HandComputedCurve) {
  const std::vector<lcv::VerifiedPair> verified = {
      {100, 10, 50, true},   // frame 100 recalled up to TH 50
      {100, 11, 9, true},    //
      {200, 20, 12, true},   // frame 200 recalled up to TH 12
      {300, 30, 20, false},  // a false positive up to TH 20
      {400, 40, 3, true},    // never matched (TH >= 8)
      {500, 50, 8, false},   // a false positive at TH 8 only
  };
  const lcv::PrecisionRecallSummary summary = lcv::precision_recall(verified, 4, 8);
  const lcv::PrecisionRecallPoint* th8 = summary.at(8);
  ASSERT_NE(th8, nullptr);
  EXPECT_EQ(th8->matched, 5U);
  EXPECT_EQ(th8->correct, 3U);
  EXPECT_DOUBLE_EQ(th8->precision, 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(th8->recall, 2.0 / 4.0);  // frames 100 and 200
  const lcv::PrecisionRecallPoint* th13 = summary.at(13);
  EXPECT_DOUBLE_EQ(th13->precision, 1.0 / 2.0);  // 50 (true) and 20 (false)
  EXPECT_DOUBLE_EQ(th13->recall, 1.0 / 4.0);
  const lcv::PrecisionRecallPoint* th21 = summary.at(21);
  EXPECT_DOUBLE_EQ(th21->precision, 1.0);
  EXPECT_DOUBLE_EQ(th21->recall, 1.0 / 4.0);
  // Precision 1 is reached from TH 21 on, with recall 1/4; 0.95 likewise.
  EXPECT_DOUBLE_EQ(summary.recall_at_precision_1, 0.25);
  EXPECT_DOUBLE_EQ(summary.recall_at_precision_095, 0.25);
  // The curve runs from TH 8 to 51 (one above the largest count): nothing matched there.
  EXPECT_EQ(summary.curve.front().threshold, 8U);
  EXPECT_EQ(summary.curve.back().threshold, 51U);
  EXPECT_EQ(summary.curve.back().matched, 0U);
  // AUC by trapezoids over the sweep (TH descending): recall 0 -> 0.25 at precision 1 (TH 51 to
  // 21), then 0.25 -> 0.5 between TH 13 (precision 1/2) and TH 12 (precision 2/3); the other steps
  // keep the recall and add nothing.
  EXPECT_NEAR(summary.auc, 0.25 * 1.0 + 0.25 * 0.5 * (0.5 + 2.0 / 3.0), 1e-12);
}

TEST(PrecisionRecall, NothingVerified) {
  const lcv::PrecisionRecallSummary summary = lcv::precision_recall({}, 10, 8);
  ASSERT_FALSE(summary.curve.empty());
  EXPECT_DOUBLE_EQ(summary.curve.front().precision, 1.0);
  EXPECT_DOUBLE_EQ(summary.curve.front().recall, 0.0);
  EXPECT_DOUBLE_EQ(summary.recall_at_precision_1, 0.0);
  EXPECT_DOUBLE_EQ(summary.auc, 0.0);
}

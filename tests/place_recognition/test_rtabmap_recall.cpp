// Recall@N of the loop queries of rtabmap_samples (84 real indoor images, 228 ground-truth loop
// pairs) with the shipped vocabulary, which was trained on EuRoC images only (never on these).
// Protocol: images are added in order; image q queries the database of images 1..q-1, excluding
// the kExcludeRecent newest; a query with ground-truth matches counts at N when one of them is
// among its top N. Floors: the figures measured with the shipped vocabulary, rounded down.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "lcv/place_recognition/vocabulary_file.hpp"
#include "rtabmap_recall.hpp"
#include "test_data.hpp"

namespace lcv {
namespace {

// Measured with lib/place_recognition/data/euroc_k10_l4.lcvvoc (docs/place_recognition.md),
// measured on x86-64 and aarch64 (qemu): @1 0.886 (39 of 44), @5, @10 and @50 0.977 (43 of 44).
// The floors leave one query of margin (ORB's SIMD paths may differ slightly between targets).
constexpr double kFloorAt1 = 0.86;
constexpr double kFloorAt5 = 0.95;
constexpr double kFloorAt10 = 0.95;
constexpr double kFloorAt50 = 0.95;

TEST(RtabmapRecall, LoopQueriesFindTheirMatches) {
  const std::string folder = test::data_path("images/rtabmap_samples/");
  LCV_SKIP_IF_NO_DATA(folder + "loops_groundtruth.csv");
  Vocabulary vocabulary;
  const Status loaded = load_vocabulary(LCV_OPENCV_VOCABULARY, &vocabulary);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  test::RecallFigures figures;
  const Status status = test::rtabmap_recall(folder, vocabulary, &figures);
  ASSERT_TRUE(status.ok()) << status.message();
  std::printf(
      "rtabmap recall (%u queries): @1 %.3f @5 %.3f @10 %.3f @50 %.3f; allocations in "
      "add+query: %llu\n",
      figures.queries, figures.recall_at_1, figures.recall_at_5, figures.recall_at_10,
      figures.recall_at_50, static_cast<unsigned long long>(figures.allocations));
  EXPECT_EQ(figures.queries, 44U);
  EXPECT_GE(figures.recall_at_1, kFloorAt1);
  EXPECT_GE(figures.recall_at_5, kFloorAt5);
  EXPECT_GE(figures.recall_at_10, kFloorAt10);
  EXPECT_GE(figures.recall_at_50, kFloorAt50);
  EXPECT_EQ(figures.allocations, 0U);
}

}  // namespace
}  // namespace lcv

// Database invariants on synthetic images: a frame's own image scores highest, scores equal the
// direct L1 score, recent frames and near frames are excluded, the oldest frames leave when the
// frame or posting capacity is reached, and add/query allocate nothing after init.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/place_recognition/database.hpp"
#include "lcv/place_recognition/vocabulary.hpp"
#include "synthetic_words.hpp"

namespace lcv {
namespace {

constexpr std::uint32_t kImages = 60;
constexpr std::uint32_t kPlaces = 20;
constexpr std::uint32_t kPerImage = 80;

class DatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    images_ = test::make_synthetic_images(kImages, kPlaces, kPerImage, 8, 3);
    VocabularyOptions options;
    options.branching = 8;
    options.depth = 3;
    ASSERT_TRUE(
        vocabulary_
            .train(VocabularyTrainingData{images_.descriptors.data(), images_.descriptors.size(),
                                          images_.offsets.data(), images_.images},
                   options)
            .ok());
    bows_.resize(kImages);
    for (std::uint32_t i = 0; i < kImages; ++i) {
      ASSERT_TRUE(bows_[i].init(kPerImage).ok());
      ASSERT_TRUE(vocabulary_.transform(images_.image(i), kPerImage, &bows_[i]).ok());
    }
  }

  DatabaseOptions options(std::uint32_t frames) const {
    DatabaseOptions o;
    o.max_frames = frames;
    o.max_entries_per_frame = kPerImage;
    return o;
  }

  test::SyntheticImages images_;
  Vocabulary vocabulary_;
  std::vector<BowVector> bows_;
  QueryResult results_[kImages];
};

TEST_F(DatabaseTest, OwnImageScoresHighestAndScoresMatchTheDirectL1Score) {
  Database database;
  ASSERT_TRUE(database.init(options(kImages), vocabulary_.word_count()).ok());
  for (std::uint32_t i = 0; i < kImages; ++i) {
    ASSERT_TRUE(database.add(100 + i, bows_[i]).ok());
  }
  EXPECT_EQ(database.frame_count(), kImages);
  for (std::uint32_t i = 0; i < kImages; ++i) {
    QueryOptions query;
    query.max_results = 5;
    std::uint32_t count = 0;
    ASSERT_TRUE(database.query(bows_[i], query, results_, kImages, &count).ok());
    ASSERT_EQ(count, 5U);
    EXPECT_EQ(results_[0].frame, 100 + i);
    EXPECT_NEAR(results_[0].score, 1.0F, 1e-4F);
    // The next two are the other images of the same place (i +- 20, +- 40).
    for (std::uint32_t r = 1; r < 3; ++r) {
      EXPECT_EQ((results_[r].frame - 100) % kPlaces, i % kPlaces) << i << " rank " << r;
    }
    for (std::uint32_t r = 0; r < count; ++r) {
      const auto frame = static_cast<std::uint32_t>(results_[r].frame - 100);
      EXPECT_NEAR(results_[r].score, l1_score(bows_[i], bows_[frame]), 1e-5F);
      if (r > 0) {
        EXPECT_GE(results_[r - 1].score, results_[r].score);
      }
    }
  }
}

TEST_F(DatabaseTest, RecentAndNearFramesAreExcluded) {
  Database database;
  ASSERT_TRUE(database.init(options(kImages), vocabulary_.word_count()).ok());
  for (std::uint32_t i = 0; i < kImages; ++i) {
    ASSERT_TRUE(database.add(i, bows_[i], 2.0 * i).ok());
  }
  QueryOptions query;
  query.max_results = kImages;
  query.exclude_recent_frames = 25;
  std::uint32_t count = 0;
  ASSERT_TRUE(database.query(bows_[kImages - 1], query, results_, kImages, &count).ok());
  ASSERT_GT(count, 0U);
  EXPECT_EQ(results_[0].frame, kImages - 1 - kPlaces * 2);  // same place, 40 frames earlier
  for (std::uint32_t r = 0; r < count; ++r) {
    EXPECT_LT(results_[r].frame, kImages - 25);
  }
  // By distance: frame 30 at 60 m, exclude within 35 m: frames 13..47 are out; the other
  // images of its place (10 and 50, 40 m away) remain.
  query.exclude_recent_frames = 0;
  query.exclude_within_distance = 35.0;
  query.travelled_distance = 60.0;
  ASSERT_TRUE(database.query(bows_[30], query, results_, kImages, &count).ok());
  ASSERT_GT(count, 1U);
  EXPECT_TRUE(results_[0].frame == 10 || results_[0].frame == 50) << results_[0].frame;
  EXPECT_TRUE(results_[1].frame == 10 || results_[1].frame == 50) << results_[1].frame;
  for (std::uint32_t r = 0; r < count; ++r) {
    EXPECT_TRUE(results_[r].frame <= 12 || results_[r].frame >= 48) << results_[r].frame;
  }
}

TEST_F(DatabaseTest, OldestFramesLeaveWhenTheFrameRingIsFull) {
  Database database;
  ASSERT_TRUE(database.init(options(10), vocabulary_.word_count()).ok());
  for (std::uint32_t i = 0; i < 25; ++i) {
    ASSERT_TRUE(database.add(i, bows_[i]).ok());
  }
  EXPECT_EQ(database.frame_count(), 10U);
  EXPECT_EQ(database.evicted_frames(), 15U);
  EXPECT_EQ(database.oldest_frame(), 15U);
  EXPECT_EQ(database.newest_frame(), 24U);
  EXPECT_FALSE(database.contains(14));
  EXPECT_TRUE(database.contains(15));
  QueryOptions query;
  query.max_results = kImages;
  std::uint32_t count = 0;
  // Image 0 (frame 0 is gone): only stored frames come back, frame 20 (same place) first.
  ASSERT_TRUE(database.query(bows_[0], query, results_, kImages, &count).ok());
  ASSERT_GT(count, 0U);
  EXPECT_EQ(results_[0].frame, 20U);
  for (std::uint32_t r = 0; r < count; ++r) {
    EXPECT_GE(results_[r].frame, 15U);
  }
  // Frame indices must increase.
  EXPECT_EQ(database.add(24, bows_[0]).code(), StatusCode::kInvalidArgument);
}

TEST_F(DatabaseTest, OldestFramesLeaveWhenThePostingRingIsFull) {
  DatabaseOptions o = options(kImages);
  o.max_postings = 3 * kPerImage;  // room for about three frames
  Database database;
  ASSERT_TRUE(database.init(o, vocabulary_.word_count()).ok());
  std::uint64_t entries = 0;
  for (std::uint32_t i = 0; i < 30; ++i) {
    ASSERT_TRUE(database.add(i, bows_[i]).ok());
    entries += bows_[i].size();
    EXPECT_LE(database.posting_count(), o.max_postings);
  }
  EXPECT_GE(database.frame_count(), 3U);
  EXPECT_EQ(database.frame_count() + database.evicted_frames(), 30U);
  EXPECT_EQ(database.newest_frame(), 29U);
  // Every stored frame still finds itself first.
  for (std::uint32_t i = 30 - database.frame_count(); i < 30; ++i) {
    std::uint32_t count = 0;
    ASSERT_TRUE(database.query(bows_[i], QueryOptions{}, results_, kImages, &count).ok());
    ASSERT_GT(count, 0U);
    EXPECT_EQ(results_[0].frame, i);
  }
}

TEST_F(DatabaseTest, AddAndQueryAllocateNothingAfterInit) {
  ASSERT_TRUE(test::allocation_counting_active());
  Database database;
  ASSERT_TRUE(database.init(options(16), vocabulary_.word_count()).ok());
  BowVector bow;
  ASSERT_TRUE(bow.init(kPerImage).ok());
  QueryOptions query;
  query.max_results = 10;
  query.exclude_recent_frames = 3;
  test::AllocationGuard guard;
  std::uint64_t results_seen = 0;
  for (std::uint32_t i = 0; i < kImages; ++i) {  // wraps the frame ring several times
    ASSERT_TRUE(vocabulary_.transform(images_.image(i), kPerImage, &bow).ok());
    std::uint32_t count = 0;
    ASSERT_TRUE(database.query(bow, query, results_, kImages, &count).ok());
    results_seen += count;
    ASSERT_TRUE(database.add(i, bow).ok());
  }
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_GT(results_seen, 0U);
  EXPECT_GT(database.evicted_frames(), 0U);
}

TEST_F(DatabaseTest, RejectsBadUse) {
  Database database;
  std::uint32_t count = 0;
  EXPECT_EQ(database.add(0, bows_[0]).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(database.query(bows_[0], QueryOptions{}, results_, kImages, &count).code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(database.init(options(0), 10).code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(database.init(options(4), vocabulary_.word_count()).ok());
  QueryOptions query;
  query.max_results = 50;
  EXPECT_EQ(database.query(bows_[0], query, results_, 10, &count).code(),
            StatusCode::kCapacityExceeded);
  Database small;
  ASSERT_TRUE(small.init(options(4), 3).ok());  // a 3-word vocabulary: the bow's words are larger
  EXPECT_EQ(small.add(0, bows_[0]).code(), StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace lcv

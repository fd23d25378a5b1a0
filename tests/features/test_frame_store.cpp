#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "lcv/features/frame_store.hpp"

namespace lcv {
namespace {

FeatureSet make_features(std::uint32_t count, float tag) {
  FeatureSet features;
  EXPECT_TRUE(features.init(8).ok());
  features.set_count(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    features.keypoints()[i].x = tag;
    features.descriptors()[i].words[0] = static_cast<std::uint64_t>(tag);
  }
  return features;
}

TEST(FrameStore, KeepsTheLastCapacityFramesAndCountsOverwrites) {
  FrameStore store;
  ASSERT_TRUE(store.init(3, 8).ok());
  EXPECT_EQ(store.bytes_per_frame(), 8U * 52U);
  const FeatureSet a = make_features(5, 1.0F);
  const FeatureSet b = make_features(8, 2.0F);
  const test::AllocationGuard guard;
  for (FrameIndex frame = 0; frame < 5; ++frame) {
    ASSERT_TRUE(store.store(frame, (frame % 2 == 0 ? a : b).view()).ok());
  }
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_FALSE(store.contains(0));
  EXPECT_FALSE(store.contains(1));
  EXPECT_TRUE(store.contains(2));
  EXPECT_TRUE(store.contains(4));
  EXPECT_FALSE(store.contains(5));
  EXPECT_EQ(store.overwritten_count(), 2U);
  EXPECT_EQ(store.find(3).count, 8U);
  EXPECT_EQ(store.find(3).keypoints[7].x, 2.0F);
  EXPECT_EQ(store.find(4).count, 5U);
  EXPECT_EQ(store.find(1).count, 0U);
  EXPECT_EQ(store.find(1).keypoints, nullptr);
}

TEST(FrameStore, RejectsOutOfOrderAndOversizedFrames) {
  FrameStore store;
  ASSERT_TRUE(store.init(4, 4).ok());
  const FeatureSet small = make_features(3, 1.0F);
  const FeatureSet large = make_features(6, 1.0F);
  ASSERT_TRUE(store.store(10, small.view()).ok());
  EXPECT_EQ(store.store(10, small.view()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(store.store(9, small.view()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(store.store(11, large.view()).code(), StatusCode::kCapacityExceeded);
  // Skipped frames are simply absent.
  ASSERT_TRUE(store.store(13, small.view()).ok());
  EXPECT_TRUE(store.contains(10));
  EXPECT_FALSE(store.contains(11));
  EXPECT_TRUE(store.contains(13));
  FrameStore empty;
  EXPECT_FALSE(empty.contains(0));
  EXPECT_EQ(empty.store(0, small.view()).code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace lcv

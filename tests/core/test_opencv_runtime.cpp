#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "lcv/core/opencv_runtime.hpp"

TEST(OpenCvRuntime, SingleThreadedAfterTheCall) {
  cv::setNumThreads(4);
  lcv::use_single_threaded_opencv();
  EXPECT_EQ(lcv::opencv_thread_count(), 1);
  EXPECT_EQ(cv::getNumThreads(), 1);
  lcv::use_single_threaded_opencv();  // idempotent
  EXPECT_EQ(cv::getNumThreads(), 1);
}

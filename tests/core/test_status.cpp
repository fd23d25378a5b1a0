#include <gtest/gtest.h>

#include <string>

#include "allocation_guard.hpp"
#include "lcv/core/status.hpp"

namespace {

lcv::Status fails() {
  return lcv::Status::error(lcv::StatusCode::kNotFound, "frame %d missing", 7);
}
lcv::Status forwards() {
  LCV_RETURN_IF_ERROR(fails());
  return lcv::Status::error(lcv::StatusCode::kInternal, "not reached");
}
lcv::Result<int> half(int value) {
  if (value % 2 != 0) {
    return lcv::Status::error(lcv::StatusCode::kInvalidArgument, "%d is odd", value);
  }
  return value / 2;
}

}  // namespace

TEST(Status, OkAndErrors) {
  const lcv::Status ok;
  EXPECT_TRUE(ok.ok());
  EXPECT_STREQ(ok.message(), "");
  const lcv::Status error = fails();
  EXPECT_FALSE(error.ok());
  EXPECT_EQ(error.code(), lcv::StatusCode::kNotFound);
  EXPECT_STREQ(error.message(), "frame 7 missing");
  EXPECT_STREQ(lcv::status_code_name(error.code()), "not found");
  EXPECT_STREQ(forwards().message(), "frame 7 missing");
  EXPECT_STREQ(error.with_prefix("camera").message(), "camera: frame 7 missing");
}

TEST(Status, ErrorCodeOkBecomesInternal) {
  EXPECT_EQ(lcv::Status::error(lcv::StatusCode::kOk, "x").code(), lcv::StatusCode::kInternal);
}

TEST(Status, LongMessagesAreCutWithEllipsis) {
  const std::string long_text(1000, 'a');
  const lcv::Status status =
      lcv::Status::error(lcv::StatusCode::kParseError, "%s", long_text.c_str());
  const std::string message = status.message();
  EXPECT_EQ(message.size(), lcv::Status::kMaxMessageLength);
  EXPECT_EQ(message.substr(message.size() - 3), "...");
}

TEST(Status, CreatingAndCopyingAllocatesNothing) {
  lcv::test::AllocationGuard guard;
  lcv::Status status = lcv::Status::error(lcv::StatusCode::kTimeout, "no frame in %d ms", 100);
  const lcv::Status copy = status;
  status = copy.with_prefix("v4l2");
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_STREQ(status.message(), "v4l2: no frame in 100 ms");
}

TEST(Result, HoldsValueOrStatus) {
  const lcv::Result<int> good = half(8);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 4);
  const lcv::Result<int> bad = half(3);
  EXPECT_FALSE(bad.ok());
  EXPECT_STREQ(bad.status().message(), "3 is odd");
  const lcv::Result<std::string> text = std::string("hello");
  lcv::Result<std::string> copy = text;
  EXPECT_EQ(copy->size(), 5U);
  copy = lcv::Result<std::string>(lcv::Status::error(lcv::StatusCode::kIoError, "gone"));
  EXPECT_FALSE(copy.ok());
  const lcv::Result<int> from_ok_status{lcv::Status()};
  EXPECT_FALSE(from_ok_status.ok());  // a misuse is reported, not silently accepted
  EXPECT_EQ(from_ok_status.status().code(), lcv::StatusCode::kInternal);
}

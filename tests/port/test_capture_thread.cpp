// Tests of lcv::port::CaptureThread with a scripted camera: frames flow to the consumer, end of
// stream and camera errors reach it, drops are counted, stop() ends an endless camera.
#include <gtest/gtest.h>
#include <sched.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <set>
#include <thread>

#include "lcv/port/camera.hpp"
#include "lcv/port/capture_thread.hpp"

namespace {

using lcv::PixelFormat;
using lcv::Status;
using lcv::StatusCode;
using lcv::port::CameraFrame;
using lcv::port::CameraOptions;
using lcv::port::CameraStatistics;
using lcv::port::CaptureState;
using lcv::port::CaptureThread;
using lcv::port::CaptureThreadOptions;
using lcv::port::CaptureThreadStatistics;
using lcv::port::FrameMailbox;
using lcv::port::MailboxFrame;
using lcv::port::MailboxPolicy;

constexpr std::uint32_t kWidth = 8;
constexpr std::uint32_t kHeight = 3;
constexpr std::size_t kFrameBytes = std::size_t{kWidth} * kHeight;
constexpr std::uint32_t kBuffers = 2;

std::uint8_t pattern_byte(std::uint64_t sequence, std::size_t index) {
  return static_cast<std::uint8_t>(sequence * 5U + index);
}

/// A finite (or endless) camera of grey 8x3 frames with scripted timeouts, gaps and failure.
/// Only the capture thread calls it while the thread runs.
class ScriptedCamera final : public lcv::port::Camera {
 public:
  std::uint64_t frames = 10;                        ///< then kNotFound; 0: endless
  std::set<std::uint64_t> timeout_calls;            ///< acquire() calls (0-based) that time out
  std::uint64_t fail_at_frame = ~std::uint64_t{0};  ///< this frame index fails kUnavailable
  std::uint64_t gap_every = 0;  ///< every gap_every-th frame follows a sequence gap of 1
  int max_held = 0;             ///< most buffers the caller held at once

  Status open(const CameraOptions& options) override {
    (void)options;
    open_ = true;
    return Status::ok_status();
  }
  Status acquire(CameraFrame* frame, std::uint32_t timeout_ms) noexcept override {
    (void)timeout_ms;
    const std::uint64_t call = calls_++;
    if (timeout_calls.count(call) != 0) {
      ++statistics_.timeouts;
      return Status::error(StatusCode::kTimeout, "scripted: no frame within %u ms", timeout_ms);
    }
    if (frames != 0 && delivered_ == frames) {
      return Status::error(StatusCode::kNotFound, "scripted: end of sequence");
    }
    if (delivered_ == fail_at_frame) {
      return Status::error(StatusCode::kUnavailable, "scripted: device gone (cable pulled)");
    }
    std::uint32_t index = 0;
    while (index < kBuffers && held_[index]) {
      ++index;
    }
    if (index == kBuffers) {
      return Status::error(StatusCode::kFailedPrecondition, "scripted: every buffer held");
    }
    std::uint64_t gap = 0;
    if (gap_every != 0 && delivered_ % gap_every == gap_every - 1) {
      gap = 1;
      sequence_ += gap;
      statistics_.dropped += gap;
    }
    const std::uint64_t sequence = sequence_++;
    for (std::size_t byte = 0; byte < kFrameBytes; ++byte) {
      buffers_[index][byte] = pattern_byte(sequence, byte);
    }
    held_[index] = true;
    int held = 0;
    for (const bool h : held_) {
      held += h ? 1 : 0;
    }
    max_held = held > max_held ? held : max_held;
    frame->raw.data = buffers_[index];
    frame->raw.bytes = kFrameBytes;
    frame->raw.width = kWidth;
    frame->raw.height = kHeight;
    frame->raw.stride = kWidth;
    frame->raw.format = PixelFormat::kGrey8;
    frame->raw.sequence = sequence;
    frame->raw.timestamp_us = sequence * 100000;
    frame->buffer_index = index;
    frame->dropped_before = gap;
    ++delivered_;
    ++statistics_.frames;
    return Status::ok_status();
  }
  Status release(const CameraFrame& frame) noexcept override {
    if (frame.buffer_index >= kBuffers || !held_[frame.buffer_index]) {
      return Status::error(StatusCode::kInvalidArgument, "scripted: release of a free buffer");
    }
    held_[frame.buffer_index] = false;
    return Status::ok_status();
  }
  void close() noexcept override { open_ = false; }
  CameraStatistics statistics() const noexcept override { return statistics_; }
  const char* name() const noexcept override { return "scripted"; }

 private:
  bool open_ = false;
  std::uint64_t calls_ = 0;
  std::uint64_t delivered_ = 0;
  std::uint64_t sequence_ = 0;
  bool held_[kBuffers] = {};
  std::uint8_t buffers_[kBuffers][kFrameBytes] = {};
  CameraStatistics statistics_;
};

CaptureThreadOptions capture_options(MailboxPolicy policy, std::uint32_t slots = 3) {
  CaptureThreadOptions options;
  options.mailbox.policy = policy;
  options.mailbox.slot_count = slots;
  options.mailbox.slot_bytes = FrameMailbox::frame_bytes(kWidth, kHeight, PixelFormat::kGrey8);
  options.acquire_timeout_ms = 50;
  return options;
}

bool frame_matches(const MailboxFrame& frame) {
  for (std::size_t byte = 0; byte < kFrameBytes; ++byte) {
    if (frame.raw.data[byte] != pattern_byte(frame.raw.sequence, byte)) {
      return false;
    }
  }
  return true;
}

}  // namespace

TEST(CaptureThread, FramesFlowAndTheEndOfStreamReachesTheConsumer) {
  ScriptedCamera camera;
  camera.frames = 50;
  camera.timeout_calls = {0, 7, 8};
  ASSERT_TRUE(camera.open(CameraOptions{}).ok());
  CaptureThread capture;
  ASSERT_TRUE(capture.init(&camera, capture_options(MailboxPolicy::kBlocking)).ok());
  EXPECT_EQ(capture.state(), CaptureState::kIdle);
  ASSERT_TRUE(capture.start().ok());
  EXPECT_TRUE(capture.realtime_status().ok());
  EXPECT_EQ(capture.start().code(), StatusCode::kFailedPrecondition);
  std::uint64_t expected = 0;
  std::uint64_t errors = 0;
  for (;;) {
    const MailboxFrame* frame = nullptr;
    const Status status = capture.mailbox().acquire(&frame, 5000);
    if (status.code() == StatusCode::kNotFound) {
      break;
    }
    ASSERT_TRUE(status.ok()) << status.message();
    errors += frame->raw.sequence != expected ? 1U : 0U;
    errors += frame->dropped_before != 0 ? 1U : 0U;
    errors += frame_matches(*frame) ? 0U : 1U;
    ++expected;
    ASSERT_TRUE(capture.mailbox().release().ok());
  }
  EXPECT_EQ(errors, 0U);
  EXPECT_EQ(expected, 50U);
  EXPECT_EQ(capture.state(), CaptureState::kEndOfStream);
  EXPECT_TRUE(capture.last_error().ok());
  capture.stop();
  EXPECT_EQ(capture.state(), CaptureState::kEndOfStream);  // stop() after the end changes nothing
  const CaptureThreadStatistics statistics = capture.statistics();
  EXPECT_EQ(statistics.camera.frames, 50U);
  EXPECT_EQ(statistics.camera.timeouts, 3U);
  EXPECT_EQ(statistics.acquire_timeouts, 3U);
  EXPECT_EQ(statistics.acquire_calls, 54U);  // 50 frames, 3 timeouts, the end
  EXPECT_EQ(statistics.mailbox.published, 50U);
  EXPECT_EQ(statistics.mailbox.delivered, 50U);
  EXPECT_EQ(statistics.mailbox.dropped_by_mailbox, 0U);
  EXPECT_EQ(statistics.release_failures, 0U);
  EXPECT_EQ(camera.max_held, 1);  // each frame went back to the camera at once
}

TEST(CaptureThread, LatestWinsCountsDriverAndMailboxDropsForAConsumerThatIsLate) {
  ScriptedCamera camera;
  camera.frames = 40;
  camera.gap_every = 10;  // the driver lost one frame before every 10th: 4 in all
  ASSERT_TRUE(camera.open(CameraOptions{}).ok());
  CaptureThread capture;
  ASSERT_TRUE(capture.init(&camera, capture_options(MailboxPolicy::kLatestWins, 3)).ok());
  ASSERT_TRUE(capture.start().ok());
  // The consumer is so late that the whole stream is captured before it looks.
  while (capture.state() == CaptureState::kRunning) {
    std::this_thread::yield();
  }
  ASSERT_EQ(capture.state(), CaptureState::kEndOfStream);
  // Frames 0..39 had sequences 0..43 (the driver skipped one before frames 9, 19, 29, 39); the
  // three slots keep the newest three, frames 37, 38, 39 = sequences 40, 41, 43. Before 40: 37
  // frames overwritten in the mailbox and 3 lost in the driver; before 43: sequence 42.
  const std::uint64_t expected_sequence[] = {40, 41, 43};
  const std::uint64_t expected_dropped[] = {40, 0, 1};
  // state() turns final just before the mailbox closes (so that a consumer which gets kNotFound
  // reads the final state): the drain waits for the close rather than polling with timeout 0.
  std::uint64_t delivered = 0;
  for (;;) {
    const MailboxFrame* frame = nullptr;
    const Status status = capture.mailbox().acquire(&frame, 5000);
    if (status.code() == StatusCode::kNotFound) {
      break;
    }
    ASSERT_TRUE(status.ok()) << status.message();
    ASSERT_LT(delivered, 3U);
    EXPECT_EQ(frame->raw.sequence, expected_sequence[delivered]);
    EXPECT_EQ(frame->dropped_before, expected_dropped[delivered]);
    EXPECT_TRUE(frame_matches(*frame));
    ++delivered;
    ASSERT_TRUE(capture.mailbox().release().ok());
  }
  EXPECT_EQ(delivered, 3U);
  const CaptureThreadStatistics statistics = capture.statistics();
  EXPECT_EQ(statistics.camera.frames, 40U);
  EXPECT_EQ(statistics.camera.dropped, 4U);
  EXPECT_EQ(statistics.mailbox.published, 40U);
  EXPECT_EQ(statistics.mailbox.dropped_by_mailbox, 37U);
  EXPECT_EQ(statistics.mailbox.source_dropped, 4U);
  EXPECT_EQ(statistics.mailbox.published,
            statistics.mailbox.delivered + statistics.mailbox.dropped_by_mailbox);
}

TEST(CaptureThread, ACameraErrorIsKeptAndClosesTheMailbox) {
  ScriptedCamera camera;
  camera.frames = 0;
  camera.fail_at_frame = 5;
  ASSERT_TRUE(camera.open(CameraOptions{}).ok());
  CaptureThread capture;
  ASSERT_TRUE(capture.init(&camera, capture_options(MailboxPolicy::kBlocking)).ok());
  ASSERT_TRUE(capture.start().ok());
  std::uint64_t delivered = 0;
  for (;;) {
    const MailboxFrame* frame = nullptr;
    const Status status = capture.mailbox().acquire(&frame, 5000);
    if (status.code() == StatusCode::kNotFound) {
      break;
    }
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_EQ(frame->raw.sequence, delivered);
    ++delivered;
    ASSERT_TRUE(capture.mailbox().release().ok());
  }
  EXPECT_EQ(delivered, 5U);
  EXPECT_EQ(capture.state(), CaptureState::kFailed);
  const Status error = capture.last_error();
  EXPECT_EQ(error.code(), StatusCode::kUnavailable);
  EXPECT_NE(std::strstr(error.message(), "cable pulled"), nullptr) << error.message();
  capture.stop();
  EXPECT_EQ(capture.state(), CaptureState::kFailed);
}

TEST(CaptureThread, StopEndsAnEndlessCameraAndEveryFrameIsAccountedFor) {
  ScriptedCamera camera;
  camera.frames = 0;  // endless, as fast as the thread asks
  ASSERT_TRUE(camera.open(CameraOptions{}).ok());
  CaptureThread capture;
  CaptureThreadOptions options = capture_options(MailboxPolicy::kLatestWins, 4);
  ASSERT_TRUE(capture.init(&camera, options).ok());
  ASSERT_TRUE(capture.start().ok());
  std::uint64_t delivered = 0;
  std::uint64_t sum_dropped_before = 0;
  std::uint64_t last_sequence = 0;
  std::uint64_t errors = 0;
  for (;;) {
    if (delivered == 20) {
      capture.stop();  // the consumer side may stop; frames still waiting are drained below
    }
    const MailboxFrame* frame = nullptr;
    const Status status = capture.mailbox().acquire(&frame, 5000);
    if (status.code() == StatusCode::kNotFound) {
      break;
    }
    ASSERT_TRUE(status.ok()) << status.message();
    const std::uint64_t expected_gap =
        delivered == 0 ? frame->raw.sequence : frame->raw.sequence - last_sequence - 1;
    errors += frame->dropped_before != expected_gap ? 1U : 0U;
    errors += frame_matches(*frame) ? 0U : 1U;
    sum_dropped_before += frame->dropped_before;
    last_sequence = frame->raw.sequence;
    ++delivered;
    ASSERT_TRUE(capture.mailbox().release().ok());
  }
  EXPECT_EQ(errors, 0U);
  EXPECT_GE(delivered, 20U);
  EXPECT_EQ(capture.state(), CaptureState::kStopped);
  const CaptureThreadStatistics statistics = capture.statistics();
  EXPECT_EQ(statistics.mailbox.published,
            statistics.mailbox.delivered + statistics.mailbox.dropped_by_mailbox);
  EXPECT_EQ(sum_dropped_before + delivered, last_sequence + 1);
  // The camera delivered frames that reached publish() after the close: not published.
  EXPECT_GE(statistics.camera.frames, statistics.mailbox.published);
  EXPECT_LE(statistics.camera.frames, statistics.mailbox.published + 1);
}

TEST(CaptureThread, AppliesItsRealtimeOptionsAndReportsTheOutcome) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(sched_getaffinity(0, sizeof(allowed), &allowed), 0);
  std::size_t cpu = 0;
  while (cpu < 64 && !CPU_ISSET(cpu, &allowed)) {
    ++cpu;
  }
  ASSERT_LT(cpu, 64U);
  ScriptedCamera camera;
  camera.frames = 3;
  ASSERT_TRUE(camera.open(CameraOptions{}).ok());
  CaptureThread capture;
  CaptureThreadOptions options = capture_options(MailboxPolicy::kBlocking);
  options.realtime.cpu_mask = std::uint64_t{1} << cpu;
  ASSERT_TRUE(capture.init(&camera, options).ok());
  ASSERT_TRUE(capture.start().ok());
  EXPECT_TRUE(capture.realtime_status().ok()) << capture.realtime_status().message();
  capture.stop();

  // An impossible mask: the thread still runs and says why the option failed.
  ScriptedCamera other;
  other.frames = 3;
  CaptureThread bad;
  CaptureThreadOptions bad_options = capture_options(MailboxPolicy::kBlocking);
  bad_options.realtime.priority = 100;
  ASSERT_TRUE(bad.init(&other, bad_options).ok());
  ASSERT_TRUE(bad.start().ok());
  EXPECT_EQ(bad.realtime_status().code(), StatusCode::kInvalidArgument);
  std::uint64_t delivered = 0;
  const MailboxFrame* frame = nullptr;
  while (bad.mailbox().acquire(&frame, 5000).ok()) {
    ++delivered;
    ASSERT_TRUE(bad.mailbox().release().ok());
  }
  EXPECT_EQ(delivered, 3U);
}

TEST(CaptureThread, InitRejectsANullCameraAndBadMailboxOptions) {
  CaptureThread capture;
  EXPECT_EQ(capture.start().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(capture.init(nullptr, capture_options(MailboxPolicy::kBlocking)).code(),
            StatusCode::kInvalidArgument);
  ScriptedCamera camera;
  CaptureThreadOptions options = capture_options(MailboxPolicy::kLatestWins, 2);
  const Status status = capture.init(&camera, options);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(status.message(), "scripted"), nullptr) << status.message();
  capture.stop();  // never started: nothing to do
}

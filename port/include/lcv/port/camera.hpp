// Camera: where frames come from. Implementations are siblings in port/: V4L2 streaming capture
// (port/v4l2, a real Bumblebee2 on Linux), dataset replay (port/replay: KITTI, EuRoC, a folder of
// raw frames) and the software-in-the-loop campus (port/sim). The application owns the camera and
// hands each frame's bytes, as a lcv::RawFrame view, to the pipeline.
//
// Contract for implementations
// - open() allocates everything: exactly `buffer_count` frame buffers of the configured size (V4L2:
//   the driver's mmap buffers). After open(), acquire() and release() never allocate.
// - acquire() waits at most `timeout_ms` for the next frame. It returns
//     ok            a frame; its bytes stay valid and unchanged until release(frame);
//     kTimeout      no frame in time (the camera stays usable; counted);
//     kNotFound     end of a finite stream (replay, a simulation of a fixed length);
//     kUnavailable  the device is gone (unplugged, EIO, ENODEV): close and reopen;
//     kFailedPrecondition  not open, or every buffer is held by the caller.
//   A frame that arrives broken (wrong size, flagged by the driver, unreadable file) is counted
//   as corrupt and skipped: acquire() goes on to the next one within the same timeout.
// - Sequence gaps (the driver dropped frames because the caller was late) are counted in
//   statistics().dropped and reported in CameraFrame::dropped_before; they never block capture.
// - release() returns a buffer to the camera (V4L2: VIDIOC_QBUF). Releasing a frame twice or a
//   frame of another camera is kInvalidArgument.
// - Every failure is a Status whose message names the device or file and what happened.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lcv/core/raw_frame.hpp"
#include "lcv/core/status.hpp"

namespace lcv::port {

struct CameraOptions {
  std::uint32_t width = 640;  ///< pixels per image row
  std::uint32_t height = 480;
  PixelFormat format = PixelFormat::kStereoInterleaved16;
  std::uint32_t buffer_count = 4;  ///< frame buffers (V4L2: mmap buffers requested)
  double frame_rate_hz = 10.0;     ///< requested rate (sources that pace themselves)
};

struct CameraFrame {
  RawFrame raw;
  std::uint32_t buffer_index = 0;    ///< for release()
  std::uint64_t dropped_before = 0;  ///< frames lost between the previous frame and this one
};

struct CameraStatistics {
  std::uint64_t frames = 0;    ///< frames delivered by acquire()
  std::uint64_t dropped = 0;   ///< frames lost (sequence gaps)
  std::uint64_t corrupt = 0;   ///< frames skipped because they were broken
  std::uint64_t timeouts = 0;  ///< acquire() calls that timed out
};

class Camera {
 public:
  virtual ~Camera() = default;

  /// Opens the source with fixed buffers (allocates). Fails with a clear status.
  [[nodiscard]] virtual Status open(const CameraOptions& options) = 0;
  /// The next frame, see the contract above.
  [[nodiscard]] virtual Status acquire(CameraFrame* frame, std::uint32_t timeout_ms) noexcept = 0;
  /// Gives the frame's buffer back.
  [[nodiscard]] virtual Status release(const CameraFrame& frame) noexcept = 0;
  /// Stops streaming and frees the buffers; safe to call twice.
  virtual void close() noexcept = 0;

  [[nodiscard]] virtual CameraStatistics statistics() const noexcept = 0;
  /// What the source is, e.g. "v4l2:/dev/video0" or "sim:campus". Never null.
  [[nodiscard]] virtual const char* name() const noexcept = 0;
};

}  // namespace lcv::port

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "lcv/capture/file_io.hpp"
#include "lcv/port/replay_camera.hpp"

namespace lcv::port {
namespace {

// Longest path written; longer directories are rejected (the buffer lives on the stack).
constexpr std::size_t kMaxPathLength = 4096;

}  // namespace

Status write_raw_frames_info(const char* dir, std::uint32_t width, std::uint32_t height,
                             PixelFormat format, double frame_rate_hz) noexcept {
  if (dir == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "write_raw_frames_info: null folder");
  }
  if (width == 0 || height == 0 || width > 65535 || height > 65535) {
    return Status::error(StatusCode::kOutOfRange,
                         "%s: raw frames of %ux%u: each side must be in [1, 65535]", dir, width,
                         height);
  }
  char path[kMaxPathLength];
  const int length = std::snprintf(path, sizeof(path), "%s/raw_frames.yaml", dir);
  if (length < 0 || static_cast<std::size_t>(length) >= sizeof(path)) {
    return Status::error(StatusCode::kInvalidArgument, "%s: folder path too long", dir);
  }
  try {
    cv::FileStorage storage(path, cv::FileStorage::WRITE);
    if (!storage.isOpened()) {
      return Status::error(StatusCode::kIoError, "%s: cannot create", path);
    }
    storage << "width" << static_cast<int>(width);
    storage << "height" << static_cast<int>(height);
    storage << "format" << pixel_format_name(format);
    if (frame_rate_hz > 0.0) {
      storage << "frame_rate_hz" << frame_rate_hz;
    }
    storage.release();
  } catch (const cv::Exception& error) {
    return Status::error(StatusCode::kIoError, "%s: %s", path, error.what());
  } catch (...) {
    return Status::error(StatusCode::kIoError, "%s: cannot write (out of memory?)", path);
  }
  return Status();
}

Status write_raw_frame(const char* dir, std::uint64_t index, const RawFrame& frame) noexcept {
  if (dir == nullptr || frame.data == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "write_raw_frame: null folder or frame");
  }
  const std::size_t row_bytes = pixel_format_row_bytes(frame.format, frame.width);
  const std::size_t rows = pixel_format_rows(frame.format, frame.height);
  if (frame.width == 0 || frame.height == 0 || frame.stride < row_bytes ||
      frame.bytes < frame.stride * (rows - 1) + row_bytes) {
    return Status::error(StatusCode::kInvalidArgument,
                         "%s: frame %" PRIu64 " (%ux%u %s, stride %zu) does not fit its %zu bytes",
                         dir, index, frame.width, frame.height, pixel_format_name(frame.format),
                         frame.stride, frame.bytes);
  }
  char path[kMaxPathLength];
  const int length = std::snprintf(path, sizeof(path), "%s/%06" PRIu64 ".raw", dir, index);
  if (length < 0 || static_cast<std::size_t>(length) >= sizeof(path)) {
    return Status::error(StatusCode::kInvalidArgument, "%s: folder path too long", dir);
  }
  const int descriptor = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (descriptor < 0) {
    return Status::error(StatusCode::kIoError, "%s: cannot create: %s", path, std::strerror(errno));
  }
  Status status;
  if (frame.stride == row_bytes) {
    if (!write_fully(descriptor, frame.data, row_bytes * rows)) {
      status =
          Status::error(StatusCode::kIoError, "%s: cannot write: %s", path, std::strerror(errno));
    }
  } else {
    for (std::size_t row = 0; row < rows && status.ok(); ++row) {
      if (!write_fully(descriptor, frame.data + row * frame.stride, row_bytes)) {
        status = Status::error(StatusCode::kIoError, "%s: cannot write row %zu: %s", path, row,
                               std::strerror(errno));
      }
    }
  }
  if (::close(descriptor) != 0 && status.ok()) {
    status =
        Status::error(StatusCode::kIoError, "%s: cannot close: %s", path, std::strerror(errno));
  }
  return status;
}

Status RawFrameWriter::open(const std::string& dir, std::uint32_t width, std::uint32_t height,
                            PixelFormat format, double frame_rate_hz) {
  close();
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    return Status::error(StatusCode::kIoError, "%s: cannot create the folder: %s", dir.c_str(),
                         std::strerror(errno));
  }
  LCV_RETURN_IF_ERROR(write_raw_frames_info(dir.c_str(), width, height, format, frame_rate_hz));
  const std::string times_path = dir + "/times.txt";
  times_descriptor_ = ::open(times_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (times_descriptor_ < 0) {
    return Status::error(StatusCode::kIoError, "%s: cannot create: %s", times_path.c_str(),
                         std::strerror(errno));
  }
  dir_ = dir;
  width_ = width;
  height_ = height;
  format_ = format;
  frames_written_ = 0;
  return Status();
}

Status RawFrameWriter::write(const RawFrame& frame) noexcept {
  if (times_descriptor_ < 0) {
    return Status::error(StatusCode::kFailedPrecondition, "RawFrameWriter: not open");
  }
  if (frame.width != width_ || frame.height != height_ || frame.format != format_) {
    return Status::error(StatusCode::kInvalidArgument,
                         "%s: frame of %ux%u %s, the recording is %ux%u %s", dir_.c_str(),
                         frame.width, frame.height, pixel_format_name(frame.format), width_,
                         height_, pixel_format_name(format_));
  }
  LCV_RETURN_IF_ERROR(write_raw_frame(dir_.c_str(), frames_written_, frame));
  char line[48];
  const int length = std::snprintf(line, sizeof(line), "%" PRIu64 ".%06" PRIu64 "\n",
                                   frame.timestamp_us / 1000000U, frame.timestamp_us % 1000000U);
  if (length <= 0 || !write_fully(times_descriptor_, reinterpret_cast<const std::uint8_t*>(line),
                                  static_cast<std::size_t>(length))) {
    return Status::error(StatusCode::kIoError, "%s/times.txt: cannot write: %s", dir_.c_str(),
                         std::strerror(errno));
  }
  ++frames_written_;
  return Status();
}

void RawFrameWriter::close() noexcept {
  if (times_descriptor_ >= 0) {
    ::close(times_descriptor_);
    times_descriptor_ = -1;
  }
}

}  // namespace lcv::port

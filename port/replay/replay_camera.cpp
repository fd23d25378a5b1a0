#include "lcv/port/replay_camera.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <new>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "lcv/capture/file_io.hpp"
#include "lcv/capture/pgm.hpp"
#include "replay_layouts.hpp"

namespace lcv::port {

using replay_detail::is_directory;
using replay_detail::is_regular_file;

namespace {

// Reads a raw frame file of exactly `bytes` bytes into `out`.
Status read_raw_file(const char* path, std::uint8_t* out, std::size_t bytes) noexcept {
  const int descriptor = ::open(path, O_RDONLY | O_CLOEXEC);
  if (descriptor < 0) {
    return Status::error(StatusCode::kIoError, "%s: cannot open: %s", path, std::strerror(errno));
  }
  struct stat info {};
  Status status;
  if (::fstat(descriptor, &info) != 0) {
    status = Status::error(StatusCode::kIoError, "%s: cannot stat: %s", path, std::strerror(errno));
  } else if (static_cast<std::size_t>(info.st_size) != bytes) {
    status = Status::error(StatusCode::kInvalidArgument,
                           "%s: %lld bytes, expected %zu (the size given in raw_frames.yaml)", path,
                           static_cast<long long>(info.st_size), bytes);
  } else if (read_fully(descriptor, out, bytes) != static_cast<long>(bytes)) {
    status = Status::error(StatusCode::kIoError, "%s: cannot read %zu bytes", path, bytes);
  }
  ::close(descriptor);
  return status;
}

std::string euroc_base(const std::string& path) {
  return is_directory(path + "/mav0") ? path + "/mav0" : path;
}

}  // namespace

struct ReplayCamera::ImageViews {
  std::vector<cv::Mat> left;  ///< per buffer: the left plane (planar layouts)
  std::vector<cv::Mat> right;
};

const char* replay_layout_name(ReplayLayout layout) noexcept {
  switch (layout) {
    case ReplayLayout::kKitti:
      return "kitti";
    case ReplayLayout::kEuroc:
      return "euroc";
    case ReplayLayout::kRawFrames:
      return "raw";
  }
  return "unknown";
}

Result<ReplayLayout> detect_replay_layout(const std::string& path) {
  if (!is_directory(path)) {
    return Status::error(StatusCode::kNotFound, "%s: no such folder", path.c_str());
  }
  if (is_directory(path + "/image_0")) {
    return ReplayLayout::kKitti;
  }
  if (is_directory(path + "/mav0") || is_regular_file(path + "/cam0/data.csv")) {
    return ReplayLayout::kEuroc;
  }
  if (is_regular_file(path + "/raw_frames.yaml")) {
    return ReplayLayout::kRawFrames;
  }
  return Status::error(StatusCode::kNotFound,
                       "%s: no KITTI (image_0/), EuRoC (mav0/ or cam0/data.csv) or raw "
                       "(raw_frames.yaml) layout found",
                       path.c_str());
}

Status load_kitti_calibration(const std::string& path, KittiCalibration* calibration) {
  if (calibration == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "load_kitti_calibration: null output");
  }
  const std::string calib_path = path + "/calib.txt";
  std::ifstream file(calib_path);
  if (!file) {
    return Status::error(StatusCode::kNotFound, "%s: cannot open the KITTI calibration",
                         calib_path.c_str());
  }
  double matrices[2][12] = {};
  std::size_t lines_found[2] = {0, 0};
  const char* const keys[2] = {"P0", "P1"};
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      continue;
    }
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: expected 'KEY: numbers' (e.g. 'P0: 12 numbers')",
                           calib_path.c_str(), line_number);
    }
    const std::size_t key_start = line.find_first_not_of(" \t");
    const std::string key = line.substr(key_start, colon - key_start);
    for (int k = 0; k < 2; ++k) {
      if (key != keys[k]) {
        continue;
      }
      const char* cursor = line.c_str() + colon + 1;
      for (int field = 0; field < 12; ++field) {
        char* end = nullptr;
        matrices[k][field] = std::strtod(cursor, &end);
        if (end == cursor || !std::isfinite(matrices[k][field])) {
          return Status::error(StatusCode::kParseError,
                               "%s: line %zu: %s field %d of 12: expected a number",
                               calib_path.c_str(), line_number, keys[k], field + 1);
        }
        cursor = end;
      }
      while (*cursor == ' ' || *cursor == '\t' || *cursor == '\r') {
        ++cursor;
      }
      if (*cursor != '\0') {
        return Status::error(StatusCode::kParseError,
                             "%s: line %zu: %s: more than 12 numbers (a 3x4 projection matrix)",
                             calib_path.c_str(), line_number, keys[k]);
      }
      lines_found[k] = line_number;
    }
  }
  for (int k = 0; k < 2; ++k) {
    if (lines_found[k] == 0) {
      return Status::error(StatusCode::kParseError, "%s: no line '%s:' (%s camera projection)",
                           calib_path.c_str(), keys[k], k == 0 ? "left" : "right");
    }
    if (!(matrices[k][0] > 0.0)) {
      return Status::error(StatusCode::kOutOfRange,
                           "%s: line %zu: %s field 1 (focal length): %g is not positive",
                           calib_path.c_str(), lines_found[k], keys[k], matrices[k][0]);
    }
  }
  const double baseline = -matrices[1][3] / matrices[1][0];
  if (!(baseline > 0.0)) {
    return Status::error(StatusCode::kOutOfRange,
                         "%s: line %zu: P1 field 4: baseline -P1[3]/P1[0] = %g m is not positive",
                         calib_path.c_str(), lines_found[1], baseline);
  }
  replay_detail::Sequence sequence;
  LCV_RETURN_IF_ERROR(replay_detail::read_kitti_sequence(path, ReplayOptions(), 10.0, &sequence));
  calibration->width = sequence.width;
  calibration->height = sequence.height;
  calibration->focal = matrices[0][0];
  calibration->center_x = matrices[0][2];
  calibration->center_y = matrices[0][6];
  calibration->baseline = baseline;
  return Status();
}

StereoCalibration to_stereo_calibration(const KittiCalibration& kitti) noexcept {
  StereoCalibration stereo;
  for (CameraCalibration* camera : {&stereo.left, &stereo.right}) {
    camera->width = kitti.width;
    camera->height = kitti.height;
    camera->focal_x = kitti.focal;
    camera->focal_y = kitti.focal;
    camera->center_x = kitti.center_x;
    camera->center_y = kitti.center_y;
  }
  stereo.translation_right_from_left = Eigen::Vector3d(-kitti.baseline, 0.0, 0.0);
  return stereo;
}

Status find_euroc_calibration(const std::string& path, EurocCalibrationFiles* files) {
  if (files == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "find_euroc_calibration: null output");
  }
  const std::string base = euroc_base(path);
  EurocCalibrationFiles found{base + "/cam0/sensor.yaml", base + "/cam1/sensor.yaml"};
  for (const std::string* file : {&found.left, &found.right}) {
    if (!is_regular_file(*file)) {
      return Status::error(StatusCode::kNotFound, "%s: no such file (EuRoC camera calibration)",
                           file->c_str());
    }
  }
  *files = std::move(found);
  return Status();
}

ReplayCamera::ReplayCamera(std::string path, ReplayLayout layout, ReplayOptions options)
    : path_(std::move(path)),
      layout_(layout),
      options_(std::move(options)),
      name_(std::string("replay-") + replay_layout_name(layout) + ":" + path_) {}

ReplayCamera::~ReplayCamera() {
  close();
}

Status ReplayCamera::open(const CameraOptions& options) {
  close();
  if (options.buffer_count == 0) {
    return Status::error(StatusCode::kInvalidArgument, "%s: buffer_count is 0 (at least 1)",
                         name_.c_str());
  }
  replay_detail::Sequence sequence;
  switch (layout_) {
    case ReplayLayout::kKitti:
      LCV_RETURN_IF_ERROR(
          replay_detail::read_kitti_sequence(path_, options_, options.frame_rate_hz, &sequence));
      break;
    case ReplayLayout::kEuroc:
      LCV_RETURN_IF_ERROR(replay_detail::read_euroc_sequence(path_, &sequence));
      break;
    case ReplayLayout::kRawFrames:
      LCV_RETURN_IF_ERROR(
          replay_detail::read_raw_sequence(path_, options.frame_rate_hz, &sequence));
      break;
  }
  width_ = sequence.width;
  height_ = sequence.height;
  format_ = sequence.format;
  stride_ = pixel_format_row_bytes(format_, width_);
  frame_bytes_ = stride_ * pixel_format_rows(format_, height_);

  buffers_.resize(options.buffer_count);
  held_.assign(options.buffer_count, 0);
  auto views = std::make_unique<ImageViews>();
  for (std::uint32_t k = 0; k < options.buffer_count; ++k) {
    buffers_[k].reset(new (std::nothrow) std::uint8_t[frame_bytes_]);
    if (!buffers_[k]) {
      close();
      return Status::error(StatusCode::kCapacityExceeded,
                           "%s: cannot allocate buffer %u of %zu bytes", name_.c_str(), k,
                           frame_bytes_);
    }
    if (format_ == PixelFormat::kStereoPlanar8 && layout_ != ReplayLayout::kRawFrames) {
      std::uint8_t* left = buffers_[k].get();
      views->left.emplace_back(static_cast<int>(height_), static_cast<int>(width_), CV_8UC1, left,
                               stride_);
      views->right.emplace_back(static_cast<int>(height_), static_cast<int>(width_), CV_8UC1,
                                left + stride_ * height_, stride_);
    }
  }
  views_ = std::move(views);
  entries_ = std::move(sequence.entries);
  next_entry_ = 0;
  statistics_ = CameraStatistics();
  last_error_ = Status();
  open_ = true;
  return Status();
}

Status ReplayCamera::load_entry(const Entry& entry, std::uint32_t buffer) noexcept {
  if (entry.defect == replay_detail::kTimestampMismatch) {
    return Status::error(
        StatusCode::kInvalidArgument,
        "%s: left timestamp %llu us and right %llu us (%s) differ by more than 1 ms",
        entry.left_path.c_str(), static_cast<unsigned long long>(entry.timestamp_us),
        static_cast<unsigned long long>(entry.partner_timestamp_us), entry.right_path.c_str());
  }
  if (layout_ == ReplayLayout::kRawFrames) {
    return read_raw_file(entry.left_path.c_str(), buffers_[buffer].get(), frame_bytes_);
  }
  LCV_RETURN_IF_ERROR(read_pgm_into(entry.left_path.c_str(), views_->left[buffer]));
  return read_pgm_into(entry.right_path.c_str(), views_->right[buffer]);
}

Status ReplayCamera::acquire(CameraFrame* frame, std::uint32_t /*timeout_ms*/) noexcept {
  if (!open_) {
    return Status::error(StatusCode::kFailedPrecondition, "%s: not open", name_.c_str());
  }
  if (frame == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "%s: acquire: null frame", name_.c_str());
  }
  std::uint32_t buffer = 0;
  while (buffer < held_.size() && held_[buffer] != 0) {
    ++buffer;
  }
  if (buffer == held_.size()) {
    return Status::error(StatusCode::kFailedPrecondition,
                         "%s: all %zu buffers are held by the caller (release a frame first)",
                         name_.c_str(), held_.size());
  }
  while (next_entry_ < entries_.size()) {
    const std::size_t index = next_entry_++;
    const Entry& entry = entries_[index];
    const Status status = load_entry(entry, buffer);
    if (!status.ok()) {
      ++statistics_.corrupt;
      last_error_ = status;
      continue;
    }
    held_[buffer] = 1;
    ++statistics_.frames;
    RawFrame& raw = frame->raw;
    raw.data = buffers_[buffer].get();
    raw.bytes = frame_bytes_;
    raw.width = width_;
    raw.height = height_;
    raw.stride = stride_;
    raw.format = format_;
    raw.sequence = index;
    raw.timestamp_us = entry.timestamp_us;
    raw.ground_truth = entry.ground_truth;
    frame->buffer_index = buffer;
    frame->dropped_before = 0;
    return Status();
  }
  return Status::error(StatusCode::kNotFound, "%s: end of sequence (%zu frames)", name_.c_str(),
                       entries_.size());
}

Status ReplayCamera::release(const CameraFrame& frame) noexcept {
  if (!open_) {
    return Status::error(StatusCode::kFailedPrecondition, "%s: release: not open", name_.c_str());
  }
  const std::uint32_t buffer = frame.buffer_index;
  if (buffer >= buffers_.size() || frame.raw.data != buffers_[buffer].get()) {
    return Status::error(StatusCode::kInvalidArgument,
                         "%s: release: the frame (buffer %u) is not one of this camera's",
                         name_.c_str(), buffer);
  }
  if (held_[buffer] == 0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "%s: release: buffer %u is not held (released twice?)", name_.c_str(),
                         buffer);
  }
  held_[buffer] = 0;
  return Status();
}

void ReplayCamera::close() noexcept {
  open_ = false;
  views_.reset();
  buffers_.clear();
  held_.clear();
  entries_.clear();
  next_entry_ = 0;
}

Result<std::unique_ptr<ReplayCamera>> make_replay_camera(const std::string& path,
                                                         const ReplayOptions& options) {
  const Result<ReplayLayout> layout = detect_replay_layout(path);
  if (!layout.ok()) {
    return layout.status();
  }
  return std::make_unique<ReplayCamera>(path, *layout, options);
}

Result<std::unique_ptr<ReplayCamera>> open_replay_camera(const std::string& path,
                                                         const CameraOptions& camera_options,
                                                         const ReplayOptions& options) {
  Result<std::unique_ptr<ReplayCamera>> camera = make_replay_camera(path, options);
  if (!camera.ok()) {
    return camera.status();
  }
  LCV_RETURN_IF_ERROR((*camera)->open(camera_options));
  return camera;
}

}  // namespace lcv::port

#include "lcv/port/sim_camera.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <utility>

namespace lcv::port {

StereoRenderOptions sim_render_options(const SimOptions& options, std::uint32_t width,
                                       std::uint32_t height) noexcept {
  StereoRenderOptions render;
  render.width = width;
  render.height = height;
  render.focal = options.focal;
  render.baseline = options.baseline;
  render.camera_height = options.camera_height;
  render.bayer = options.bayer;
  render.noise_sigma = options.noise_sigma;
  render.exposure_variation = options.exposure_variation;
  render.max_distance = options.max_distance;
  render.seed = options.seed;
  return render;
}

SimCamera::SimCamera(const SimOptions& options) : options_(options) {}

std::size_t SimCamera::estimate_memory_bytes(const SimOptions& options) noexcept {
  double world = 0.0;
  double route = 0.0;
  if (options.kitti_pose_path.empty()) {
    world = static_cast<double>(CampusWorld::estimate_memory_bytes(options.world, options.route));
    // A campus route: a pose and a travelled distance per frame (Route, cumulative_distance()).
    route = static_cast<double>(options.route.frames) *
            static_cast<double>(sizeof(SE2) + sizeof(double));
  } else {
    // The world along the KITTI route: the file is read and the layout planned (no textures, no
    // ground); a file that cannot be read counts 0 (open() then reports why).
    try {
      Result<Route> loaded = load_kitti_route(options.kitti_pose_path);
      if (loaded.ok()) {
        const Route& kitti = loaded.value();
        world = static_cast<double>(
            CampusWorld::estimate_memory_bytes(options.world, kitti, options.seed));
        route = static_cast<double>(kitti.poses.size()) *
                static_cast<double>(sizeof(SE2) + sizeof(double));
      }
    } catch (const std::bad_alloc&) {
      return std::numeric_limits<std::size_t>::max();
    }
  }
  const double total = world + route;
  if (!(total < static_cast<double>(std::numeric_limits<std::size_t>::max()))) {
    return std::numeric_limits<std::size_t>::max();
  }
  return static_cast<std::size_t>(total);
}

SimCamera::~SimCamera() {
  close();
}

Status SimCamera::open(const CameraOptions& options) {
  close();
  if (options.format != PixelFormat::kStereoInterleaved16 &&
      options.format != PixelFormat::kStereoPlanar8) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: format %s is not a stereo format (use "
                         "stereo-interleaved-16 or stereo-planar-8)",
                         pixel_format_name(options.format));
  }
  if (options.buffer_count == 0 || options.buffer_count > 64) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: buffer_count must be in 1..64 (got %u)",
                         options.buffer_count);
  }
  if (!(options.frame_rate_hz > 0.0)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: frame_rate_hz must be > 0 (got %g)", options.frame_rate_hz);
  }
  if (options_.kitti_pose_path.empty()) {
    LCV_RETURN_IF_ERROR(world_.build(options_.world, options_.route, options_.seed));
    LCV_RETURN_IF_ERROR(
        renderer_.init(&world_, sim_render_options(options_, options.width, options.height)));
    if (options_.route.frames == 0 || !(options_.route.metres_per_frame > 0.0)) {
      return Status::error(StatusCode::kInvalidArgument,
                           "sim:campus: route.frames must be > 0 and route.metres_per_frame > 0");
    }
    route_ = campus_route(options_.route);
  } else {
    // The route first, then the world whose streets follow it.
    Result<Route> loaded = load_kitti_route(options_.kitti_pose_path);
    if (!loaded.ok()) {
      return loaded.status();
    }
    route_ = std::move(loaded.value());
    LCV_RETURN_IF_ERROR(world_.build_along(options_.world, route_, options_.seed));
    LCV_RETURN_IF_ERROR(
        renderer_.init(&world_, sim_render_options(options_, options.width, options.height)));
  }
  camera_options_ = options;
  stride_ = pixel_format_row_bytes(options.format, options.width);
  frame_bytes_ = stride_ * pixel_format_rows(options.format, options.height);
  buffer_count_ = options.buffer_count;
  buffers_.reset(new std::uint8_t[frame_bytes_ * buffer_count_]());
  held_.reset(new bool[buffer_count_]());
  next_buffer_ = 0;
  next_frame_ = 0;
  statistics_ = CameraStatistics{};
  open_ = true;
  return Status::ok_status();
}

Status SimCamera::acquire(CameraFrame* frame, std::uint32_t /*timeout_ms*/) noexcept {
  if (!open_ || frame == nullptr) {
    return Status::error(StatusCode::kFailedPrecondition,
                         "sim:campus: acquire() needs an open camera and a frame");
  }
  if (next_frame_ >= route_.poses.size()) {
    return Status::error(StatusCode::kNotFound, "sim:campus: end of the route %s (%zu frames)",
                         route_.name.c_str(), route_.poses.size());
  }
  std::uint32_t index = buffer_count_;
  for (std::uint32_t k = 0; k < buffer_count_; ++k) {
    const std::uint32_t candidate = (next_buffer_ + k) % buffer_count_;
    if (!held_[candidate]) {
      index = candidate;
      break;
    }
  }
  if (index == buffer_count_) {
    return Status::error(StatusCode::kFailedPrecondition,
                         "sim:campus: all %u buffers are held; release a frame first",
                         buffer_count_);
  }
  std::uint8_t* buffer = buffers_.get() + frame_bytes_ * index;
  const SE2& pose = route_.poses[next_frame_];
  if (camera_options_.format == PixelFormat::kStereoInterleaved16) {
    const bool left_first = options_.order == InterleaveOrder::kLeftFirst;
    renderer_.render(pose, next_frame_, buffer + (left_first ? 0 : 1),
                     buffer + (left_first ? 1 : 0), stride_, 2);
  } else {
    renderer_.render(pose, next_frame_, buffer, buffer + stride_ * camera_options_.height, stride_,
                     1);
  }
  held_[index] = true;
  next_buffer_ = (index + 1U) % buffer_count_;
  CameraFrame result;
  result.raw.data = buffer;
  result.raw.bytes = frame_bytes_;
  result.raw.width = camera_options_.width;
  result.raw.height = camera_options_.height;
  result.raw.stride = stride_;
  result.raw.format = camera_options_.format;
  result.raw.sequence = next_frame_;
  result.raw.timestamp_us = static_cast<std::uint64_t>(
      std::llround(static_cast<double>(next_frame_) * 1e6 / camera_options_.frame_rate_hz));
  result.raw.ground_truth.valid = true;
  result.raw.ground_truth.x = pose.x();
  result.raw.ground_truth.y = pose.y();
  result.raw.ground_truth.yaw = pose.angle();
  result.buffer_index = index;
  result.dropped_before = 0;
  *frame = result;
  ++next_frame_;
  ++statistics_.frames;
  return Status::ok_status();
}

Status SimCamera::release(const CameraFrame& frame) noexcept {
  if (!open_ || frame.buffer_index >= buffer_count_ ||
      frame.raw.data != buffers_.get() + frame_bytes_ * frame.buffer_index ||
      !held_[frame.buffer_index]) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: release() of buffer %u: not a frame held from this camera",
                         frame.buffer_index);
  }
  held_[frame.buffer_index] = false;
  return Status::ok_status();
}

void SimCamera::close() noexcept {
  open_ = false;
  buffers_.reset();
  held_.reset();
  buffer_count_ = 0;
}

Status render_stereo_pair(const CampusWorld& world, const StereoRenderOptions& options,
                          const SE2& pose, std::uint64_t frame, cv::Mat* left, cv::Mat* right) {
  if (left == nullptr || right == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "sim:campus: null output image");
  }
  StereoRenderer renderer;
  LCV_RETURN_IF_ERROR(renderer.init(&world, options));
  left->create(static_cast<int>(options.height), static_cast<int>(options.width), CV_8UC1);
  right->create(static_cast<int>(options.height), static_cast<int>(options.width), CV_8UC1);
  if (left->step[0] != right->step[0]) {
    return Status::error(StatusCode::kInternal, "sim:campus: left and right strides differ");
  }
  renderer.render(pose, frame, left->data, right->data, left->step[0], 1);
  return Status::ok_status();
}

}  // namespace lcv::port

// SimCamera: the software-in-the-loop Bumblebee2 — a lcv::port::Camera that drives through the
// procedural campus (campus_world.hpp) along a ground-truth route and delivers each rendered
// stereo pair in the camera's raw format, with the true planar pose in RawFrame::ground_truth.
// See docs/simulator.md.
//
// Output format
// - kStereoInterleaved16 (default): width x height pixels of 2 bytes; byte 0 is the left image
//   when order == kLeftFirst, else the right one — the exact inverse of lcv::StereoDecoder with
//   the same order. With bayer != kNone each image is the Bayer mosaic (pattern as the decoder's
//   setting) of an RGB rendering; else grey. kStereoPlanar8: left plane then right plane.
// - sequence = route frame index (from 0), timestamp_us = sequence * 1e6 / frame_rate_hz.
//
// Contract
// - open() builds the route (campus_route(options.route), or the KITTI pose file when
//   kitti_pose_path is set), the world (around the campus grid, or along the KITTI route:
//   CampusWorld::build_along; a few hundred ms and ~16 MB at the defaults for the grid, 1.3 s and
//   15 MB for KITTI 00 on the x86 host) and exactly buffer_count frame buffers. acquire() renders
//   the next route pose into a free buffer; acquire() and release() never allocate. Cost of
//   acquire(): one stereo rendering (lcv_bench_sim, docs/simulator.md); timeout_ms is not used
//   (rendering never waits).
// - acquire(): kNotFound after the last route pose; kFailedPrecondition when not open or when
//   every buffer is held. release(): kInvalidArgument for a frame not held from this camera.
// - Deterministic: same SimOptions and CameraOptions give bit-identical frames, on x86-64 and
//   aarch64 alike (a fixed-checksum test; docs/simulator.md, determinism across platforms).
// - The camera model (camera_model()) is the ideal rectified pair the pipeline must be configured
//   with (StereoCameraModel of lib/odometry has the same fields).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "lcv/capture/stereo_decoder.hpp"
#include "lcv/evaluation/route.hpp"
#include "lcv/port/camera.hpp"
#include "lcv/port/campus_world.hpp"

namespace lcv::port {

struct SimOptions {
  /// Seeds the world (layout, textures, ground) and the sensor noise; the route has its own seed.
  std::uint64_t seed = 1;
  CampusWorldOptions world;
  /// Street grid and drive (not used with a KITTI trajectory).
  CampusRouteOptions route = demo_route();
  /// When not empty: the trajectory is this KITTI pose file (lcv::load_kitti_route) instead of
  /// campus_route(route), and the world is built along it (CampusWorld::build_along: streets
  /// where the route drives; docs/simulator.md).
  std::string kitti_pose_path;
  double focal = 500.0;    ///< pixels
  double baseline = 0.12;  ///< metres
  double camera_height = 1.5;
  InterleaveOrder order = InterleaveOrder::kLeftFirst;
  BayerPattern bayer = BayerPattern::kNone;
  double noise_sigma = 2.0;          ///< grey levels
  double exposure_variation = 0.04;  ///< per-frame gain in [1 - v, 1 + v]
  double max_distance = 250.0;       ///< metres

  /// The demo drive: 3000 frames of 0.4 m (1200 m) on the default 4 x 3 grid of 60 m blocks.
  static CampusRouteOptions demo_route() noexcept {
    CampusRouteOptions route;
    route.frames = 3000;
    route.metres_per_frame = 0.4;
    return route;
  }
};

/// The renderer options SimCamera uses for an image of width x height.
StereoRenderOptions sim_render_options(const SimOptions& options, std::uint32_t width,
                                       std::uint32_t height) noexcept;

class SimCamera final : public Camera {
 public:
  explicit SimCamera(const SimOptions& options);
  ~SimCamera() override;

  /// What open() will allocate for the world and a campus route of options.route.frames poses
  /// (CampusWorld::estimate_memory_bytes plus the route), before the world is allocated. With
  /// kitti_pose_path: the file is read and the world's layout along it planned (no textures, no
  /// ground: ~1 MB and ~0.1 s for KITTI 00) to bound the world and the route; an unreadable file
  /// counts 0 (open() reports it). For the memory budget check (PipelineOptions::external_bytes,
  /// memory.limit_mb). Saturates at SIZE_MAX.
  [[nodiscard]] static std::size_t estimate_memory_bytes(const SimOptions& options) noexcept;
  SimCamera(const SimCamera&) = delete;
  SimCamera& operator=(const SimCamera&) = delete;

  [[nodiscard]] Status open(const CameraOptions& options) override;
  [[nodiscard]] Status acquire(CameraFrame* frame, std::uint32_t timeout_ms) noexcept override;
  [[nodiscard]] Status release(const CameraFrame& frame) noexcept override;
  void close() noexcept override;
  [[nodiscard]] CameraStatistics statistics() const noexcept override { return statistics_; }
  [[nodiscard]] const char* name() const noexcept override { return "sim:campus"; }

  /// Makes `frame` the next route frame acquire() delivers (frame >= route size: end). No
  /// allocation.
  void seek(std::uint64_t frame) noexcept { next_frame_ = frame; }

  /// Valid after a successful open().
  [[nodiscard]] const Route& route() const noexcept { return route_; }
  [[nodiscard]] SimCameraModel camera_model() const noexcept { return renderer_.camera_model(); }
  [[nodiscard]] const CampusWorld& world() const noexcept { return world_; }
  [[nodiscard]] const StereoRenderOptions& render_options() const noexcept {
    return renderer_.options();
  }
  [[nodiscard]] const SimOptions& options() const noexcept { return options_; }

 private:
  SimOptions options_;
  CameraOptions camera_options_;
  CampusWorld world_;
  StereoRenderer renderer_;
  Route route_;
  std::unique_ptr<std::uint8_t[]> buffers_;
  std::unique_ptr<bool[]> held_;
  std::size_t frame_bytes_ = 0;
  std::size_t stride_ = 0;
  std::uint32_t buffer_count_ = 0;
  std::uint32_t next_buffer_ = 0;
  std::uint64_t next_frame_ = 0;
  CameraStatistics statistics_;
  bool open_ = false;
};

/// Renders one stereo pair of `world` seen from `pose` at frame `frame` into newly allocated
/// CV_8UC1 images (grey, or Bayer mosaics — exactly the bytes SimCamera packs). For tests and
/// tools: allocates a renderer and the images.
[[nodiscard]] Status render_stereo_pair(const CampusWorld& world,
                                        const StereoRenderOptions& options, const SE2& pose,
                                        std::uint64_t frame, cv::Mat* left, cv::Mat* right);

}  // namespace lcv::port

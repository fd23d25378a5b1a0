// RawFrame: one captured image as the camera delivered it, before decoding — the hand-over from a
// camera of port/ (V4L2, replay, simulation) to the pipeline's decoder in lib/capture. It is a
// view: the bytes belong to the camera's buffer and stay valid until the frame is released.
//
// Pixel formats
// - kStereoInterleaved16: the Bumblebee2's stereo format (V4L2 pixel format Y16 / "Y16 " as the
//   camera's firewire/USB bridge delivers it): width x height pixels of 2 bytes, each pixel holding
//   the left and the right 8-bit sample of the same image position. Which byte is the left image
//   is a decoder setting (the maker's documentation and community drivers disagree). Each 8-bit
//   image is grey or Bayer-patterned (colour models), also a decoder setting.
// - kStereoPlanar8: the left 8-bit image (height rows of `stride` bytes) followed by the right one
//   (another height rows): how replays of datasets with separate left/right files deliver stereo.
// - kGrey8: one 8-bit image (a mono camera, V4L2 "GREY"). The stereo pipeline rejects it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lcv {

enum class PixelFormat : std::uint8_t {
  kStereoInterleaved16,
  kStereoPlanar8,
  kGrey8,
};

/// Short lower-case name, e.g. "stereo-interleaved-16". Never null.
inline const char* pixel_format_name(PixelFormat format) noexcept {
  switch (format) {
    case PixelFormat::kStereoInterleaved16:
      return "stereo-interleaved-16";
    case PixelFormat::kStereoPlanar8:
      return "stereo-planar-8";
    case PixelFormat::kGrey8:
      return "grey-8";
  }
  return "unknown";
}

/// Bytes of one image row without padding (the smallest valid stride).
inline std::size_t pixel_format_row_bytes(PixelFormat format, std::uint32_t width) noexcept {
  return format == PixelFormat::kStereoInterleaved16 ? 2U * std::size_t{width} : std::size_t{width};
}

/// Rows of `stride` bytes the buffer holds for an image of `height` rows.
inline std::size_t pixel_format_rows(PixelFormat format, std::uint32_t height) noexcept {
  return format == PixelFormat::kStereoPlanar8 ? 2U * std::size_t{height} : std::size_t{height};
}

/// Planar ground-truth pose of a frame, when the source knows it (simulation, datasets with poses).
struct GroundTruthPose {
  bool valid = false;
  double x = 0.0;  ///< metres
  double y = 0.0;
  double yaw = 0.0;  ///< radians, heading of the direction of travel
};

struct RawFrame {
  const std::uint8_t* data = nullptr;
  std::size_t bytes = 0;    ///< bytes at `data` (>= stride * pixel_format_rows(format, height))
  std::uint32_t width = 0;  ///< pixels per row of each image
  std::uint32_t height = 0;
  std::size_t stride = 0;  ///< bytes from one row to the next
  PixelFormat format = PixelFormat::kStereoInterleaved16;
  std::uint64_t sequence = 0;      ///< the source's frame counter (gaps = frames lost)
  std::uint64_t timestamp_us = 0;  ///< capture time, monotonic microseconds
  GroundTruthPose ground_truth;    ///< when the source knows it
};

}  // namespace lcv

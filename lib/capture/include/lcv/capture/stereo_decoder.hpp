// StereoDecoder: from a camera's raw frame (lcv/core/raw_frame.hpp) to the left and right 8-bit
// grey images the rest of the pipeline works on (MISSION.md pipeline step 1, before rectification).
//
// Steps
// 1. Deinterleave (kStereoInterleaved16, the Bumblebee2 format): byte 0 of each 2-byte pixel goes
//    to one image and byte 1 to the other; `order` says which is the left image. Point Grey's
//    Triclops documentation and the community drivers (e.g. the ROS camera1394 stereo nodelet)
//    disagree on it, so it is a setting: a swapped pair shows as negative disparities.
//    kStereoPlanar8: the left plane then the right plane; without Bayer their rows are copied,
//    with Bayer they are demosaiced straight from the frame (no intermediate planes).
// 2. Bayer: for colour models each 8-bit image is a Bayer mosaic (`bayer` gives the colour of the
//    top-left 2x2 cell). Bilinear demosaicing: at each pixel the missing colours are the means of
//    the nearest samples of that colour (2 or 4 neighbours), rounded half up ((a + b + 1) >> 1,
//    (a + b + c + d + 2) >> 2); border pixels mirror their neighbours (reflect-101: row/column -1
//    reads 1, width reads width - 2, which keeps the colour of the mirrored sample); the grey
//    output is luma Y = (77 R + 150 G + 29 B + 128) >> 8 (ITU-R BT.601 weights 0.299/0.587/0.114 in
//    8-bit fixed point, summing to 256). kNone: the samples are already grey.
//
// Contract
// - init() allocates the intermediate planes (2 x width x height bytes with Bayer, else none). It
//   fails with kInvalidArgument for sizes outside [1, 32768] (with Bayer [2, 32768]) or an unknown
//   enum value, with kCapacityExceeded when the planes cannot be allocated.
// - decode() never allocates: `left` and `right` must be CV_8UC1 of width x height (allocate them
//   once with allocate_output()). It checks the frame (format, size, stride, bytes) and fails with
//   kInvalidArgument naming the field, leaving the outputs unchanged — a corrupt frame is skipped,
//   never read out of bounds. kGrey8 frames are rejected (mono). Before init():
//   kFailedPrecondition. The outputs need not be continuous (an ROI of a larger image works: rows
//   are step[0] apart).
// - Cost: O(pixels): deinterleave ~1 byte operation per sample, demosaic ~10 integer operations per
//   pixel (the interior is processed in branch-free pixel pairs; lcv_bench_decode measures it).
//
// Usage
//   StereoDecoder decoder;
//   LCV_RETURN_IF_ERROR(decoder.init(options));            // once
//   cv::Mat left, right;
//   LCV_RETURN_IF_ERROR(decoder.allocate_output(&left));   // once
//   LCV_RETURN_IF_ERROR(decoder.allocate_output(&right));
//   Status status = decoder.decode(frame, left, right);    // per frame, no allocation
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <opencv2/core.hpp>

#include "lcv/core/raw_frame.hpp"
#include "lcv/core/status.hpp"

namespace lcv {

enum class InterleaveOrder : std::uint8_t {
  kLeftFirst,   ///< byte 0 of each pixel is the left image
  kRightFirst,  ///< byte 0 is the right image
};

enum class BayerPattern : std::uint8_t {
  kNone,  ///< grey samples
  kRggb,  ///< top-left cell: R G / G B
  kGrbg,
  kGbrg,
  kBggr,
};

/// Parses "none", "rggb", "grbg", "gbrg", "bggr" (lower case). Returns false for anything else
/// (and for null pointers), leaving *pattern unchanged.
bool parse_bayer_pattern(const char* text, BayerPattern* pattern) noexcept;
/// The name parse_bayer_pattern() accepts, e.g. "rggb"; "unknown" for an invalid value. Never null.
const char* bayer_pattern_name(BayerPattern pattern) noexcept;
/// Parses "left_first" / "right_first". Returns false for anything else (and for null pointers).
bool parse_interleave_order(const char* text, InterleaveOrder* order) noexcept;

struct StereoDecoderOptions {
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  InterleaveOrder order = InterleaveOrder::kLeftFirst;
  BayerPattern bayer = BayerPattern::kNone;
};

/// Bilinear demosaic of one Bayer image straight to grey (luma), see the header comment.
/// `source` and `grey`: `width` x `height`, rows `source_stride` / `grey_stride` bytes apart; they
/// must not overlap. Needs width, height >= 2 and pattern != kNone (otherwise nothing is written).
/// Never allocates.
void demosaic_bilinear_grey(const std::uint8_t* source, std::size_t source_stride,
                            std::uint32_t width, std::uint32_t height, BayerPattern pattern,
                            std::uint8_t* grey, std::size_t grey_stride) noexcept;

/// Bilinear demosaic to interleaved RGB (3 bytes per pixel, R first), for tools and tests. Same
/// preconditions as demosaic_bilinear_grey; grey == luma(rgb) exactly for every pixel.
void demosaic_bilinear_rgb(const std::uint8_t* source, std::size_t source_stride,
                           std::uint32_t width, std::uint32_t height, BayerPattern pattern,
                           std::uint8_t* rgb, std::size_t rgb_stride) noexcept;

/// Splits a 16-bit interleaved image into its two byte planes (byte 0 -> first, byte 1 -> second).
void deinterleave_bytes(const std::uint8_t* source, std::size_t source_stride, std::uint32_t width,
                        std::uint32_t height, std::uint8_t* first, std::size_t first_stride,
                        std::uint8_t* second, std::size_t second_stride) noexcept;

class StereoDecoder {
 public:
  StereoDecoder() noexcept = default;
  StereoDecoder(const StereoDecoder&) = delete;
  StereoDecoder& operator=(const StereoDecoder&) = delete;

  [[nodiscard]] Status init(const StereoDecoderOptions& options);

  /// Decodes `frame` into the preallocated grey images. See the contract.
  [[nodiscard]] Status decode(const RawFrame& frame, cv::Mat& left, cv::Mat& right) noexcept;

  /// Allocates a CV_8UC1 image of the decoded size (init-time helper). Fails before init() and
  /// when OpenCV cannot allocate (its exception is caught), like StereoRectifier::allocate_output.
  [[nodiscard]] Status allocate_output(cv::Mat* image) const;

  [[nodiscard]] const StereoDecoderOptions& options() const noexcept { return options_; }

 private:
  StereoDecoderOptions options_;
  std::unique_ptr<std::uint8_t[]> planes_;  // two Bayer planes (first, second) when bayer != kNone
  bool initialised_ = false;
};

}  // namespace lcv

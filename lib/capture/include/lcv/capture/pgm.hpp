// PGM image files (Netpbm "P5" binary grey maps, http://netpbm.sourceforge.net/doc/pgm.html): the
// image format of lcv's recorded data (imgcodecs is off-limits, MISSION.md).
//
// Contract
// - Reads use POSIX open/read/close with a fixed 1 KiB header buffer on the stack: the C library
//   allocates nothing (no FILE buffer).
// - read_pgm() allocates the cv::Mat only when its size or type differs from the file (call it at
//   init, or once per sequence); read_pgm_into() never allocates: the image must already have the
//   file's size and type, otherwise it fails with kInvalidArgument and leaves the image unchanged.
//   So a replay can read every frame into the same buffers.
// - maxval <= 255 gives CV_8UC1; 256..65535 gives CV_16UC1 (big-endian samples, as the format
// says).
// - Header comments (# to end of line) are accepted anywhere in the header. Plain (P2) and other
//   Netpbm formats are rejected with a message naming the file and what was found.
// - write_pgm() writes CV_8UC1 (maxval 255) or CV_16UC1 (maxval 65535) images; it allocates
//   nothing either.
// - Cost: O(pixels), one read() per row at most.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "lcv/core/status.hpp"

namespace lcv {

struct PgmHeader {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t max_value = 0;
  std::uint32_t data_offset = 0;  ///< bytes before the first sample
  /// OpenCV type of the samples: CV_8UC1 or CV_16UC1.
  [[nodiscard]] int cv_type() const noexcept { return max_value <= 255 ? CV_8UC1 : CV_16UC1; }
};

/// Reads only the header of `path`.
[[nodiscard]] Status read_pgm_header(const char* path, PgmHeader* header) noexcept;

/// Reads `path` into `image`, (re)allocating it when its size or type differs from the file's.
[[nodiscard]] Status read_pgm(const char* path, cv::Mat* image) noexcept;

/// Reads `path` into `image`, which must already have the file's size and type. Never allocates.
[[nodiscard]] Status read_pgm_into(const char* path, cv::Mat& image) noexcept;

/// Writes a CV_8UC1 or CV_16UC1 image as binary PGM.
[[nodiscard]] Status write_pgm(const char* path, const cv::Mat& image) noexcept;

}  // namespace lcv

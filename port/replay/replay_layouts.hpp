// Internal to port/replay: the layout readers that turn a dataset folder into the frame table of
// a ReplayCamera (open-time code: allocates freely), and the small file-system helpers they share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lcv/core/status.hpp"
#include "lcv/port/replay_camera.hpp"

namespace lcv::port::replay_detail {

/// Why a frame-table entry is corrupt before any file is read (EuRoC pairing).
enum Defect : std::uint8_t {
  kNoDefect = 0,
  kTimestampMismatch = 1,  ///< left and right timestamps differ by more than 1 ms
};

/// EuRoC left/right timestamps of one pair must agree within this (1 ms, in ns).
constexpr std::uint64_t kEurocPairToleranceNs = 1'000'000;
/// Ground truth is interpolated only between samples at most this far apart (EuRoC's is 200 Hz).
constexpr std::uint64_t kEurocGroundTruthMaxGapNs = 100'000'000;

struct Sequence {
  std::vector<ReplayCamera::Entry> entries;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  PixelFormat format = PixelFormat::kStereoPlanar8;
};

[[nodiscard]] bool is_directory(const std::string& path) noexcept;
[[nodiscard]] bool is_regular_file(const std::string& path) noexcept;

/// Reads a times file (seconds, one per line) into microseconds.
[[nodiscard]] Status read_times_file(const std::string& path, std::vector<std::uint64_t>* times_us);

/// Width and height of the first entry whose left image has a readable 8-bit PGM header.
[[nodiscard]] Status first_image_size(const std::string& dataset, const Sequence& sequence,
                                      std::uint32_t* width, std::uint32_t* height);

[[nodiscard]] Status read_kitti_sequence(const std::string& path, const ReplayOptions& options,
                                         double frame_rate_hz, Sequence* sequence);
[[nodiscard]] Status read_euroc_sequence(const std::string& path, Sequence* sequence);
[[nodiscard]] Status read_raw_sequence(const std::string& path, double frame_rate_hz,
                                       Sequence* sequence);

}  // namespace lcv::port::replay_detail

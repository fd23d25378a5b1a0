// LoopBudget: how many verified loops the main map may take, spread over its frame capacity, so
// that a long mission keeps closing loops until the map's last frame instead of filling its loop
// capacity on the first revisits (a token bucket).
//
// Model
// - The map holds map.max_loops loops and map.max_windows x W frames. The budget is a bucket of
//   B = min(burst, max_loops / 2) loops, full at the start, that accrues (max_loops - B) /
//   (max_windows x W) loops a frame (0.27 with the defaults: 16 000 loops over 60 000 frames). A
//   loop given to the map takes one; with less than one in the bucket a loop is kept out and
//   counted. Bucket and rate add up to max_loops over the frame capacity: the loops never fill
//   the map before its frames do.
// - A drive whose loops stay within burst + rate x frames is not affected: the README's campus
//   drive (2184 loops in 3000 frames) and the KITTI 00 route never find the bucket empty with
//   the defaults (burst 4000), nor does any drive of docs/demo_comparison.md (at most 3017 loops,
//   setting 12 on the campus). A 50 000-frame drive on the campus's blocks would want about
//   75 000 loops: the bucket keeps the map taking 0.27 loops a frame over the whole drive, instead
//   of 1.5 a frame until frame ~13 500 and none after.
// - Integer arithmetic (units of 1 / (max_windows x W) loop): the same frames give the same
//   decisions on every target.
//
// Contract
// - init() checks its arguments; nothing allocates. add_frame() once per frame before its loops,
//   take() once per loop that would enter the map: O(1).
// - burst 0: no limit (take() always succeeds).
// - Not thread-safe: the per-frame path owns it (the map thread never sees a loop it kept out).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lcv/core/status.hpp"

namespace lcv {

class LoopBudget {
 public:
  /// max_loops loops over frame_capacity frames, at most min(burst, max_loops / 2) loops banked
  /// (burst 0: no limit).
  Status init(std::size_t max_loops, std::size_t frame_capacity, std::size_t burst);
  /// A frame passed: its share of the loop capacity enters the bucket.
  void add_frame() noexcept;
  /// True (and one loop taken) when the bucket holds at least one loop, else false.
  [[nodiscard]] bool take() noexcept;
  /// The budget after `frames` frames in which the map took `loops` loops, the n-th at frame
  /// frame_of(n) (non-decreasing): what a run that went through them live has (a resume).
  /// Precondition: init() just before.
  template <typename FrameOf>
  void replay(std::uint32_t frames, std::size_t loops, FrameOf frame_of) noexcept {
    std::size_t next = 0;
    for (std::uint32_t f = 0; f < frames; ++f) {
      add_frame();
      for (; next < loops && frame_of(next) <= f; ++next) {
        static_cast<void>(take());
      }
    }
  }
  /// Whole loops in the bucket now.
  [[nodiscard]] std::uint64_t available() const noexcept {
    return limited() ? tokens_ / per_loop_ : ~std::uint64_t{0};
  }
  [[nodiscard]] bool limited() const noexcept { return per_loop_ > 0; }

 private:
  std::uint64_t tokens_ = 0;     // in units of 1 / per_loop_ loop
  std::uint64_t capacity_ = 0;   // burst x per_loop_
  std::uint64_t per_frame_ = 0;  // max_loops
  std::uint64_t per_loop_ = 0;   // frame_capacity (0: no limit)
};

}  // namespace lcv

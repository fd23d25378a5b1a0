// StageTimingTable: per-stage execution times of the per-frame loop kept in a fixed table — count,
// p50, p99, max, budget overruns and heap allocations per stage — so that the worst case is
// measured on every run and over-budget frames are counted, never hidden (MISSION.md, real-time
// contract).
//
// Method
// - Each stage has a histogram of kBins logarithmic bins: bin b holds durations in
//   [10^(b / kBinsPerDecade), 10^((b + 1) / kBinsPerDecade)) microseconds, b = 0 .. kBins - 1
//   (1 us .. 10^7 us = 10 s; longer ones go to the last bin, shorter to the first). A quantile is
//   read as the upper edge of the bin that holds it, clamped to the exact maximum: with
//   kBinsPerDecade = 100 the error is below 2.4 % (one bin), never an underestimate by more than
//   that. max, count, sum and overruns are exact.
// - A stage's budget (microseconds, 0 = none) is checked on every record(); a duration above it
//   counts one overrun.
//
// Contract: fixed size (kMaxStages x kBins counters, about 40 kB), no allocation, O(1) record(),
// O(kBins) quantile(). Not thread-safe (one per-frame loop).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace lcv {

class StageTimingTable {
 public:
  static constexpr std::size_t kMaxStages = 12;
  static constexpr std::size_t kBinsPerDecade = 100;
  static constexpr std::size_t kBins = 7 * kBinsPerDecade;
  static constexpr std::size_t kMaxNameLength = 23;

  /// Declares stage `index` (< kMaxStages) with its name and budget; resets its counters.
  void define(std::size_t index, const char* name, std::uint64_t budget_us) noexcept;
  /// Adds one duration of stage `index` (and the heap allocations made in it, if counted).
  void record(std::size_t index, std::uint64_t duration_us, std::uint64_t allocations = 0) noexcept;
  /// Clears every counter, keeping names and budgets.
  void reset() noexcept;

  [[nodiscard]] std::size_t stage_count() const noexcept { return stage_count_; }
  [[nodiscard]] const char* name(std::size_t index) const noexcept {
    return stages_[index].name.data();
  }
  [[nodiscard]] std::uint64_t budget_us(std::size_t index) const noexcept {
    return stages_[index].budget_us;
  }
  [[nodiscard]] std::uint64_t count(std::size_t index) const noexcept {
    return stages_[index].count;
  }
  [[nodiscard]] std::uint64_t max_us(std::size_t index) const noexcept {
    return stages_[index].max_us;
  }
  [[nodiscard]] std::uint64_t total_us(std::size_t index) const noexcept {
    return stages_[index].total_us;
  }
  [[nodiscard]] std::uint64_t overruns(std::size_t index) const noexcept {
    return stages_[index].overruns;
  }
  [[nodiscard]] std::uint64_t allocations(std::size_t index) const noexcept {
    return stages_[index].allocations;
  }
  /// Most allocations of one record() (one frame) — the bound the report states.
  [[nodiscard]] std::uint64_t max_allocations(std::size_t index) const noexcept {
    return stages_[index].max_allocations;
  }
  /// Frames in which the stage allocated at least once.
  [[nodiscard]] std::uint64_t allocating_frames(std::size_t index) const noexcept {
    return stages_[index].allocating_frames;
  }
  /// Quantile q in [0, 1] of stage `index` in microseconds (see the method); 0 when empty.
  [[nodiscard]] double quantile_us(std::size_t index, double q) const noexcept;

  /// Upper edge of bin b in microseconds (exposed for tests).
  [[nodiscard]] static double bin_upper_us(std::size_t bin) noexcept;
  /// The bin of a duration (exposed for tests).
  [[nodiscard]] static std::size_t bin_of(std::uint64_t duration_us) noexcept;

 private:
  struct Stage {
    std::array<char, kMaxNameLength + 1> name{};
    std::uint64_t budget_us = 0;
    std::uint64_t count = 0;
    std::uint64_t max_us = 0;
    std::uint64_t total_us = 0;
    std::uint64_t overruns = 0;
    std::uint64_t allocations = 0;
    std::uint64_t allocating_frames = 0;
    std::uint64_t max_allocations = 0;
    std::array<std::uint32_t, kBins> bins{};
  };
  std::array<Stage, kMaxStages> stages_{};
  std::size_t stage_count_ = 0;
};

}  // namespace lcv

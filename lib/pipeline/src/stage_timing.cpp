#include "lcv/pipeline/stage_timing.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace lcv {

namespace {

// Lower edges of the bins, computed once (on the first define()): edge[b] = 10^(b / kBinsPerDecade)
// microseconds.
struct BinEdges {
  std::array<double, StageTimingTable::kBins + 1> edge{};
  BinEdges() noexcept {
    for (std::size_t b = 0; b <= StageTimingTable::kBins; ++b) {
      edge[b] = std::pow(
          10.0, static_cast<double>(b) / static_cast<double>(StageTimingTable::kBinsPerDecade));
    }
  }
};

const BinEdges& bin_edges() noexcept {
  static const BinEdges edges;
  return edges;
}

}  // namespace

void StageTimingTable::define(std::size_t index, const char* name,
                              std::uint64_t budget_us) noexcept {
  if (index >= kMaxStages) {
    return;
  }
  Stage& stage = stages_[index];
  stage = Stage{};
  std::strncpy(stage.name.data(), name != nullptr ? name : "", kMaxNameLength);
  stage.name[kMaxNameLength] = '\0';
  stage.budget_us = budget_us;
  stage_count_ = std::max(stage_count_, index + 1);
  // The bin edges (kBins + 1 calls of pow) are computed here, at setup, not in the first frame.
  static_cast<void>(bin_edges());
}

std::size_t StageTimingTable::bin_of(std::uint64_t duration_us) noexcept {
  const BinEdges& edges = bin_edges();
  const double value = static_cast<double>(duration_us);
  // First edge above the value; the bin is the one before it.
  const auto* upper = std::upper_bound(edges.edge.begin(), edges.edge.end(), value);
  if (upper == edges.edge.begin()) {
    return 0;
  }
  const auto bin = static_cast<std::size_t>(upper - edges.edge.begin()) - 1;
  return std::min(bin, kBins - 1);
}

double StageTimingTable::bin_upper_us(std::size_t bin) noexcept {
  return bin_edges().edge[std::min(bin, kBins - 1) + 1];
}

void StageTimingTable::record(std::size_t index, std::uint64_t duration_us,
                              std::uint64_t allocations) noexcept {
  if (index >= kMaxStages) {
    return;
  }
  Stage& stage = stages_[index];
  ++stage.count;
  stage.total_us += duration_us;
  stage.max_us = std::max(stage.max_us, duration_us);
  if (stage.budget_us > 0 && duration_us > stage.budget_us) {
    ++stage.overruns;
  }
  stage.allocations += allocations;
  stage.allocating_frames += allocations > 0 ? 1U : 0U;
  stage.max_allocations = std::max(stage.max_allocations, allocations);
  ++stage.bins[bin_of(duration_us)];
}

void StageTimingTable::reset() noexcept {
  for (Stage& stage : stages_) {
    stage.count = stage.max_us = stage.total_us = stage.overruns = 0;
    stage.allocations = stage.allocating_frames = stage.max_allocations = 0;
    stage.bins.fill(0);
  }
}

double StageTimingTable::quantile_us(std::size_t index, double q) const noexcept {
  if (index >= kMaxStages || stages_[index].count == 0) {
    return 0.0;
  }
  const Stage& stage = stages_[index];
  const double clamped = std::min(1.0, std::max(0.0, q));
  // The smallest bin whose cumulative count reaches ceil(q * count) (at least 1).
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(clamped * static_cast<double>(stage.count))));
  std::uint64_t cumulative = 0;
  for (std::size_t b = 0; b < kBins; ++b) {
    cumulative += stage.bins[b];
    if (cumulative >= rank) {
      return std::min(bin_upper_us(b), static_cast<double>(stage.max_us));
    }
  }
  return static_cast<double>(stage.max_us);
}

}  // namespace lcv

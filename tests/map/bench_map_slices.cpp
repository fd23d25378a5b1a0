// lcv_bench_map_slices: the online map's slice solves with and without the analysis headroom
// (MainMapOptions::reserve_windows / reserve_loop_band; docs/pose_graph.md "Headroom").
//
// The square world of tests/guided_sampling (laps of 200 frames, drifting odometry), FRAMES frames
// (default 20000: 2000 windows), a loop every 20 frames from the third lap on to the same place 1
// to 8 laps back: revisits of SEGMENT consecutive loops (default 10: 200 m along one old lap; 1:
// every loop to another lap, the adversarial case for the headroom), the lap chosen by a fixed
// seed; a solve_slice of 10 iterations after each loop, as the map thread does. Per configuration:
// re-analyses, allocations of the slices, slice ms p50 / p99 / max and the total. Each
// configuration runs REPEAT times (default 3), in turn; the figures of every run are printed (the
// spread is the VM's). Pin it: taskset -c 1 ... Last line: one JSON object with the median run of
// each configuration. Usage: lcv_bench_map_slices [FRAMES [REPEAT [SEGMENT]]]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/map/main_map.hpp"
#include "lcv/port/clock.hpp"
#include "test_support.hpp"

namespace {

using lcv::test::SquareWorld;

struct Run {
  std::uint64_t reanalyses = 0;
  std::uint64_t allocations = 0;
  std::size_t slices = 0;
  double p50_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
  double total_ms = 0.0;
  std::size_t factor_nonzeros = 0;  // nnz(L) of the last slice
  std::size_t variables = 0;
  bool supernodal = false;
};

Run run(std::uint32_t frames, std::uint32_t segment, bool headroom,
        const std::vector<lcv::SE2>& poses) {
  const lcv::port::MonotonicClock clock;
  lcv::MainMapOptions options;
  options.max_windows = frames / 10 + 1;
  options.max_loops = frames / 20 + 1;
  if (!headroom) {
    options.reserve_windows = 0;
    options.reserve_loop_band = 0;
  } else if (const char* reserve = std::getenv("LCV_BENCH_RESERVE")) {
    // "WINDOWS,BAND,LENGTH" instead of the defaults.
    unsigned windows = 0;
    int band = 0;
    unsigned length = 0;
    if (std::sscanf(reserve, "%u,%d,%u", &windows, &band, &length) == 3) {
      options.reserve_windows = windows;
      options.reserve_loop_band = band;
      options.reserve_loop_length = length;
    }
  }
  lcv::MainMap map;
  if (!map.init(options).ok()) {
    std::fprintf(stderr, "lcv_bench_map_slices: MainMap::init failed\n");
    std::exit(1);
  }
  std::uint32_t state = 12345;  // LCG: the same loops for both configurations
  std::uint32_t back = 1;
  std::uint32_t loops_in_revisit = 0;
  std::vector<double> slice_ms;
  slice_ms.reserve(frames / 20 + 1);
  Run result;
  for (std::uint32_t f = 0; f < frames; ++f) {
    map.add_frame(poses[f], f * 1.0);
    if (f < 2 * SquareWorld::kFramesPerLap || f % 20 != 5) {
      continue;
    }
    if (loops_in_revisit == 0) {  // a new revisit: another lap back, for `segment` loops
      state = state * 1664525U + 1013904223U;
      const std::uint32_t laps = f / SquareWorld::kFramesPerLap;
      back = 1 + (state >> 16) % std::min<std::uint32_t>(laps - 1, 8);
      loops_in_revisit = segment;
    }
    --loops_in_revisit;
    if (!map.add_loop(f, f - back * SquareWorld::kFramesPerLap)) {
      continue;
    }
    lcv::test::AllocationGuard guard;
    const std::uint64_t start = clock.now_us();
    lcv::pose_graph::Summary summary;
    if (!map.solve_slice(10, &summary).ok()) {
      std::fprintf(stderr, "lcv_bench_map_slices: solve_slice failed at frame %u\n", f);
      std::exit(1);
    }
    slice_ms.push_back(static_cast<double>(clock.now_us() - start) / 1000.0);
    result.allocations += guard.allocations();
    result.factor_nonzeros = summary.factor_nonzeros;
    result.variables = summary.variables;
    result.supernodal = summary.supernodal;
  }
  result.reanalyses = map.reanalyses();
  result.slices = slice_ms.size();
  for (const double ms : slice_ms) {
    result.total_ms += ms;
  }
  std::sort(slice_ms.begin(), slice_ms.end());
  if (!slice_ms.empty()) {
    result.p50_ms = slice_ms[slice_ms.size() / 2];
    result.p99_ms = slice_ms[std::min(slice_ms.size() - 1, slice_ms.size() * 99 / 100)];
    result.max_ms = slice_ms.back();
  }
  return result;
}

void print(const char* name, const Run& r) {
  std::printf(
      "%-9s reanalyses %5llu / %zu slices, allocations %8llu, slice ms p50 %.3f p99 %.3f "
      "max %.3f, total %.1f ms; last slice: nnz(L) %zu, %zu unknowns%s\n",
      name, static_cast<unsigned long long>(r.reanalyses), r.slices,
      static_cast<unsigned long long>(r.allocations), r.p50_ms, r.p99_ms, r.max_ms, r.total_ms,
      r.factor_nonzeros, r.variables, r.supernodal ? ", supernodal" : "");
}

void json(const char* name, const Run& r, bool last) {
  std::printf(
      "\"%s\": {\"reanalyses\": %llu, \"slices\": %zu, \"allocations\": %llu, "
      "\"slice_ms_p50\": %.3f, \"slice_ms_p99\": %.3f, \"slice_ms_max\": %.3f, "
      "\"total_ms\": %.1f}%s",
      name, static_cast<unsigned long long>(r.reanalyses), r.slices,
      static_cast<unsigned long long>(r.allocations), r.p50_ms, r.p99_ms, r.max_ms, r.total_ms,
      last ? "" : ", ");
}

}  // namespace

int main(int argc, char** argv) {
  const long frames_arg = argc > 1 ? std::strtol(argv[1], nullptr, 10) : 20000;
  const long repeat_arg = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 3;
  const long segment_arg = argc > 3 ? std::strtol(argv[3], nullptr, 10) : 10;
  if (frames_arg < 1000 || frames_arg > 600000 || repeat_arg < 1 || repeat_arg > 20 ||
      segment_arg < 1 || segment_arg > 1000) {
    std::fprintf(stderr,
                 "usage: lcv_bench_map_slices [FRAMES 1000..600000 [REPEAT 1..20 [SEGMENT "
                 "1..1000]]]\n");
    return 2;
  }
  const auto segment = static_cast<std::uint32_t>(segment_arg);
  const auto frames = static_cast<std::uint32_t>(frames_arg);
  std::vector<lcv::SE2> poses(frames);
  for (std::uint32_t f = 1; f < frames; ++f) {
    poses[f] = poses[f - 1].compose(SquareWorld::motion(f));
  }
  std::vector<Run> with;
  std::vector<Run> without;
  for (long k = 0; k < repeat_arg; ++k) {
    with.push_back(run(frames, segment, true, poses));
    print("headroom", with.back());
    without.push_back(run(frames, segment, false, poses));
    print("exact", without.back());
  }
  const auto median = [](std::vector<Run> runs) {
    std::sort(runs.begin(), runs.end(),
              [](const Run& a, const Run& b) { return a.total_ms < b.total_ms; });
    return runs[runs.size() / 2];
  };
  std::printf("{\"frames\": %u, \"repeat\": %ld, \"segment\": %u, ", frames, repeat_arg, segment);
  json("headroom", median(with), false);
  json("exact", median(without), true);
  std::printf("}\n");
  return 0;
}

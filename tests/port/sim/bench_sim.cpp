// lcv_bench_sim: cost of the software-in-the-loop campus camera at 640x480 (default SimOptions,
// 4 x 3 blocks of 60 m): world build time and memory, then acquire() + release() of consecutive
// route frames (one stereo rendering packed into the Bumblebee2 interleaved format), grey and
// RGGB Bayer. Prints median and max ms per stereo frame and an FNV-1a checksum of the first
// frames' bytes (equal checksums on two machines = bit-identical frames). Last line: one JSON
// object. Usage: lcv_bench_sim [frames] (default 300).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "lcv/port/sim_camera.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Figures {
  double build_ms = 0.0;
  double median_ms = 0.0;
  double max_ms = 0.0;
  unsigned long long checksum = 0;
  std::size_t memory_bytes = 0;
  std::size_t facades = 0;
  std::size_t repeated = 0;
  std::size_t segments = 0;
  bool ok = false;
};

Figures run(lcv::BayerPattern bayer, int frames) {
  Figures figures;
  lcv::port::SimOptions options;
  options.bayer = bayer;
  lcv::port::SimCamera camera(options);
  lcv::port::CameraOptions camera_options;
  const Clock::time_point build_start = Clock::now();
  if (!camera.open(camera_options).ok()) {
    return figures;
  }
  figures.build_ms = elapsed_ms(build_start);
  figures.memory_bytes = camera.world().memory_bytes();
  figures.facades = camera.world().facades().size();
  figures.segments = camera.world().segments().size();
  for (const lcv::port::Facade& facade : camera.world().facades()) {
    figures.repeated += facade.repeated ? 1U : 0U;
  }
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(frames));
  unsigned long long hash = 1469598103934665603ULL;
  for (int k = 0; k < frames; ++k) {
    lcv::port::CameraFrame frame;
    const Clock::time_point start = Clock::now();
    if (!camera.acquire(&frame, 0).ok()) {
      break;
    }
    times.push_back(elapsed_ms(start));
    if (k < 20) {
      for (std::size_t i = 0; i < frame.raw.bytes; ++i) {
        hash = (hash ^ frame.raw.data[i]) * 1099511628211ULL;
      }
    }
    if (!camera.release(frame).ok()) {
      break;
    }
  }
  if (times.empty()) {
    return figures;
  }
  std::sort(times.begin(), times.end());
  figures.median_ms = times[times.size() / 2];
  figures.max_ms = times.back();
  figures.checksum = hash;
  figures.ok = true;
  return figures;
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 300;
  const Figures grey = run(lcv::BayerPattern::kNone, frames);
  const Figures bayer = run(lcv::BayerPattern::kRggb, frames);
  if (!grey.ok || !bayer.ok) {
    std::printf("{\"error\": \"open failed\"}\n");
    return 1;
  }
  std::printf("sim 640x480 stereo, %d frames of the demo route\n", frames);
  std::printf("world build %.1f ms, world memory %.1f MB\n", grey.build_ms,
              static_cast<double>(grey.memory_bytes) / 1e6);
  std::printf("buildings %zu (look-alikes %zu), wall segments %zu\n", grey.facades, grey.repeated,
              grey.segments);
  std::printf("grey : median %.2f ms, max %.2f ms per stereo frame, checksum %016llx\n",
              grey.median_ms, grey.max_ms, grey.checksum);
  std::printf("rggb : median %.2f ms, max %.2f ms per stereo frame, checksum %016llx\n",
              bayer.median_ms, bayer.max_ms, bayer.checksum);
  std::printf(
      "{\"frames\": %d, \"build_ms\": %.1f, \"world_mb\": %.1f, \"grey_median_ms\": %.3f, "
      "\"grey_max_ms\": %.3f, \"bayer_median_ms\": %.3f, \"bayer_max_ms\": %.3f, "
      "\"grey_checksum\": \"%016llx\", \"bayer_checksum\": \"%016llx\"}\n",
      frames, grey.build_ms, static_cast<double>(grey.memory_bytes) / 1e6, grey.median_ms,
      grey.max_ms, bayer.median_ms, bayer.max_ms, grey.checksum, bayer.checksum);
  return 0;
}

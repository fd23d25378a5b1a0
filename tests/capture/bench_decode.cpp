// lcv_bench_decode: StereoDecoder::decode() time per 640x480 stereo-interleaved-16 frame, for
// deinterleave only (grey camera) and deinterleave + bilinear Bayer demosaic of both images
// (colour camera), plus the planar-8 paths. Each path decodes kFrames frames (pseudo-random
// content, a different frame buffer of a small ring each time, like a camera's buffers); the
// figures are the median and the maximum per frame, after one untimed warm-up frame (on this
// shared machine the maximum mostly measures preemption). Last line: one JSON object.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/capture/stereo_decoder.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint32_t kWidth = 640;
constexpr std::uint32_t kHeight = 480;
constexpr int kFrames = 200;
constexpr std::size_t kBuffers = 4;  // camera ring of frame buffers

struct Figures {
  double median_ms = 0.0;
  double max_ms = 0.0;
  std::uint64_t allocations = 0;
};

Figures run(lcv::PixelFormat format, lcv::BayerPattern bayer,
            const std::vector<std::vector<std::uint8_t>>& buffers) {
  lcv::StereoDecoderOptions options;
  options.width = kWidth;
  options.height = kHeight;
  options.bayer = bayer;
  lcv::StereoDecoder decoder;
  cv::Mat left;
  cv::Mat right;
  if (!decoder.init(options).ok() || !decoder.allocate_output(&left).ok() ||
      !decoder.allocate_output(&right).ok()) {
    std::fprintf(stderr, "init failed\n");
    return {};
  }
  // One untimed frame first: it touches the outputs' and planes' pages (first-use page faults).
  lcv::RawFrame warm_up;
  warm_up.data = buffers[0].data();
  warm_up.bytes = buffers[0].size();
  warm_up.width = kWidth;
  warm_up.height = kHeight;
  warm_up.stride = lcv::pixel_format_row_bytes(format, kWidth);
  warm_up.format = format;
  decoder.decode(warm_up, left, right).ignore();
  std::vector<double> times;
  times.reserve(kFrames);
  Figures figures;
  const lcv::test::AllocationGuard guard;
  for (int k = 0; k < kFrames; ++k) {
    const std::vector<std::uint8_t>& buffer = buffers[static_cast<std::size_t>(k) % kBuffers];
    lcv::RawFrame frame;
    frame.data = buffer.data();
    frame.bytes = buffer.size();
    frame.width = kWidth;
    frame.height = kHeight;
    frame.stride = lcv::pixel_format_row_bytes(format, kWidth);
    frame.format = format;
    frame.sequence = static_cast<std::uint64_t>(k);
    const Clock::time_point start = Clock::now();
    const lcv::Status status = decoder.decode(frame, left, right);
    times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    if (!status.ok()) {
      std::fprintf(stderr, "decode failed: %s\n", status.message());
      return {};
    }
  }
  figures.allocations = guard.allocations();
  std::sort(times.begin(), times.end());
  figures.median_ms = times[times.size() / 2];
  figures.max_ms = times.back();
  return figures;
}

}  // namespace

int main() {
  // 2 x 640 x 480 bytes per frame either way (interleaved: 1280-byte rows; planar: 960 rows).
  std::vector<std::vector<std::uint8_t>> buffers(kBuffers);
  std::uint32_t state = 1;
  for (std::vector<std::uint8_t>& buffer : buffers) {
    buffer.resize(2U * kWidth * kHeight);
    for (std::uint8_t& byte : buffer) {
      state = state * 1664525U + 1013904223U;  // Numerical Recipes LCG
      byte = static_cast<std::uint8_t>(state >> 24);
    }
  }
  struct Path {
    const char* name;
    lcv::PixelFormat format;
    lcv::BayerPattern bayer;
  };
  const Path paths[] = {
      {"interleaved_deinterleave", lcv::PixelFormat::kStereoInterleaved16,
       lcv::BayerPattern::kNone},
      {"interleaved_demosaic", lcv::PixelFormat::kStereoInterleaved16, lcv::BayerPattern::kRggb},
      {"planar_copy", lcv::PixelFormat::kStereoPlanar8, lcv::BayerPattern::kNone},
      {"planar_demosaic", lcv::PixelFormat::kStereoPlanar8, lcv::BayerPattern::kRggb},
  };
  std::printf("lcv_bench_decode: %ux%u stereo frames, %d frames per path\n", kWidth, kHeight,
              kFrames);
  std::string json = "{\"width\":" + std::to_string(kWidth) +
                     ",\"height\":" + std::to_string(kHeight) +
                     ",\"frames\":" + std::to_string(kFrames);
  for (const Path& path : paths) {
    const Figures figures = run(path.format, path.bayer, buffers);
    std::printf("  %-26s median %7.3f ms  max %7.3f ms  allocations %llu\n", path.name,
                figures.median_ms, figures.max_ms,
                static_cast<unsigned long long>(figures.allocations));
    char entry[160];
    std::snprintf(entry, sizeof(entry), ",\"%s\":{\"median_ms\":%.4f,\"max_ms\":%.4f}", path.name,
                  figures.median_ms, figures.max_ms);
    json += entry;
  }
  json += "}";
  std::printf("%s\n", json.c_str());
  return 0;
}

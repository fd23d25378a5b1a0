// lcv_bench_wcet: the worst-case timing benchmark of the pipeline (MISSION.md, real-time
// contract; the short, asserted version is tests/pipeline/test_pipeline_wcet.cpp). Adversarial
// frames (wcet_inputs.hpp: every feature cell at its quota, N_t fresh candidates per frame, every
// database frame scored) go through the whole pipeline with the configuration of `--config`
// (default tests/pipeline/wcet_campus.yaml: the campus demo's capacities) made adversarial (stop
// words off). Times come from the pipeline's stage table on port::MonotonicClock, allocations
// from the allocation guard of tests/support. Run it pinned, e.g.
//   taskset -c 1 build/host/bin/lcv_bench_wcet [--frames N] [--config FILE] [--small]
// `--clock cpu` times by the thread's CPU time instead (for a shared machine, where the
// monotonic maxima measure the other processes). SIGINT / SIGTERM stop it early: the JSON line then
// covers the frames processed ("frames"). Output: progress on stderr, then exactly one JSON line on
// stdout:
//   {"stages": {"<name>": {"p50": ms, "p99": ms, "max": ms, "work_max": n, "work_bound": n}, ...},
//    "work": {"<counter>": [max, bound], ...}, "clock": ..., "frame_ms_max": ..., "deadline_ms":
//    ..., "deadline_misses": ..., "frames": ..., "allocations_after_init": ...,
//    "per_frame_path_allocations": ..., "map_worker_allocations": ...,
//    "allocations_outside_odometry": ...}
// allocations_after_init counts every allocation after init on this thread, which here also runs
// the map's work (no map thread): it is per_frame_path_allocations (the frame stage: odometry to
// map input) + map_worker_allocations (the solver's re-analyses, the demo's
// map_thread_allocations).
// Stages without a work counter (decode, frame) carry no work keys. The percentiles cover every
// frame, the warm-up included (the stores fill in the first frame_store.capacity frames).
// Builds in every preset (no Ceres, no Google Benchmark) so that the board can run it.
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <time.h>

#include "allocation_guard.hpp"
#include "lcv/pipeline/pipeline.hpp"
#include "lcv/port/clock.hpp"
#include "wcet_inputs.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void request_stop(int /*signal*/) {
  g_stop = 1;
}

struct Arguments {
  std::uint32_t frames = 20000;
  std::string config = LCV_WCET_CONFIG;
  std::string vocabulary;  // empty: the configuration's, else the bundled default
  double deadline_ms = 100.0;
  bool small = false;
  bool thread_cpu_clock = false;
};

void usage() {
  std::fprintf(
      stderr,
      "usage: lcv_bench_wcet [--frames N] [--config FILE] [--vocabulary FILE]\n"
      "                      [--deadline-ms MS] [--small] [--clock monotonic|cpu]\n"
      "  --frames N        frames to process (default 20000)\n"
      "  --config FILE     pipeline configuration (default %s)\n"
      "  --vocabulary FILE vocabulary (default: the configuration's, else %s)\n"
      "  --deadline-ms MS  per-frame deadline (default 100: a 10 Hz camera)\n"
      "  --small           the short test's scene and capacities instead of --config\n"
      "  --clock cpu       time stages by this thread's CPU time (CLOCK_THREAD_CPUTIME_ID)\n"
      "                    instead of port::MonotonicClock: on a shared machine it leaves\n"
      "                    out the time the thread waited for the core\n",
      LCV_WCET_CONFIG, LCV_DEFAULT_VOCABULARY);
}

bool parse(int argc, char** argv, Arguments* arguments) {
  for (int i = 1; i < argc; ++i) {
    const char* flag = argv[i];
    const bool has_value = i + 1 < argc;
    if (std::strcmp(flag, "--small") == 0) {
      arguments->small = true;
    } else if (std::strcmp(flag, "--frames") == 0 && has_value) {
      const long frames = std::strtol(argv[++i], nullptr, 10);
      if (frames <= 0 || frames > 100000000L) {
        std::fprintf(stderr, "lcv_bench_wcet: --frames must be in [1, 1e8]\n");
        return false;
      }
      arguments->frames = static_cast<std::uint32_t>(frames);
    } else if (std::strcmp(flag, "--config") == 0 && has_value) {
      arguments->config = argv[++i];
    } else if (std::strcmp(flag, "--vocabulary") == 0 && has_value) {
      arguments->vocabulary = argv[++i];
    } else if (std::strcmp(flag, "--clock") == 0 && has_value) {
      const char* clock = argv[++i];
      if (std::strcmp(clock, "cpu") != 0 && std::strcmp(clock, "monotonic") != 0) {
        std::fprintf(stderr, "lcv_bench_wcet: --clock is monotonic or cpu, not %s\n", clock);
        return false;
      }
      arguments->thread_cpu_clock = std::strcmp(clock, "cpu") == 0;
    } else if (std::strcmp(flag, "--deadline-ms") == 0 && has_value) {
      arguments->deadline_ms = std::strtod(argv[++i], nullptr);
    } else {
      usage();
      return false;
    }
  }
  return true;
}

std::uint64_t monotonic_us(void* context) {
  return static_cast<const lcv::port::MonotonicClock*>(context)->now_us();
}

// The calling thread's CPU time (a benchmark option; lib/ and port/ keep to the monotonic clock).
std::uint64_t thread_cpu_us(void* /*context*/) {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1000000U +
         static_cast<std::uint64_t>(now.tv_nsec) / 1000U;
}

std::uint64_t count_allocations(void* /*context*/) {
  const lcv::test::AllocationCounts counts = lcv::test::allocation_counts_now();
  return counts.allocations + counts.reallocations;
}

}  // namespace

int main(int argc, char** argv) {
  Arguments arguments;
  if (!parse(argc, argv, &arguments)) {
    return 2;
  }
  lcv::test::WcetSceneOptions scene;
  lcv::PipelineOptions options;
  lcv::PipelineConfig& config = options.config;
  lcv::Status status;
  if (arguments.small) {
    status = lcv::test::small_wcet_config(
        arguments.vocabulary.empty() ? LCV_DEFAULT_VOCABULARY : arguments.vocabulary, &scene,
        &config);
  } else {
    lcv::ConfigSchema schema;
    lcv::declare_pipeline_config(&schema, &config);
    lcv::apply_config_defaults(schema);
    status = lcv::load_config_file(arguments.config, schema);
    if (status.ok()) {
      if (!arguments.vocabulary.empty()) {
        config.vocabulary = arguments.vocabulary;
      } else if (config.vocabulary.empty()) {
        config.vocabulary = LCV_DEFAULT_VOCABULARY;
      }
      scene.width = config.camera.width;
      scene.height = config.camera.height;
      lcv::test::make_adversarial(scene, &config);
      status = config.finalise();
    }
  }
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_bench_wcet: %s\n", status.message());
    return 1;
  }
  const lcv::port::MonotonicClock clock;
  const lcv::ClockView monotonic{monotonic_us, const_cast<lcv::port::MonotonicClock*>(&clock)};
  const lcv::ClockView cpu{thread_cpu_us, nullptr};
  options.clock = arguments.thread_cpu_clock ? cpu : monotonic;
  options.allocations = lcv::AllocationCounter{count_allocations, nullptr};
  lcv::test::WcetStereoSource source;
  lcv::Pipeline pipeline;
  status = source.init(scene);
  if (status.ok()) {
    status = pipeline.init(options);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_bench_wcet: %s\n", status.message());
    return 1;
  }
  std::fprintf(stderr, "lcv_bench_wcet: %u frames of %ux%u, %.3f m per frame\n", arguments.frames,
               scene.width, scene.height,
               source.metres_per_frame(config.camera.focal, config.camera.baseline));

  const lcv::test::AllocationGuard guard;
  std::uint64_t deadline_misses = 0;
  const auto deadline_us = static_cast<std::uint64_t>(arguments.deadline_ms * 1000.0);
  const std::size_t frame_stage = static_cast<std::size_t>(lcv::PipelineStage::kFrame);
  const lcv::StageTimingTable& timing = pipeline.timing();
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  std::uint32_t processed = 0;
  for (std::uint32_t t = 0; t < arguments.frames && g_stop == 0; ++t) {
    const lcv::RawFrame raw = source.frame(t);
    const std::uint64_t start = options.clock.now_us(options.clock.context);
    status = pipeline.process(raw, nullptr);
    deadline_misses += options.clock.now_us(options.clock.context) - start > deadline_us ? 1U : 0U;
    if (!status.ok()) {
      std::fprintf(stderr, "lcv_bench_wcet: frame %u: %s\n", t, status.message());
      return 1;
    }
    ++processed;
    if ((t + 1) % 1000 == 0) {
      std::fprintf(stderr, "  %u frames, frame p50 %.2f ms, max %.2f ms\n", t + 1,
                   timing.quantile_us(frame_stage, 0.5) / 1000.0,
                   static_cast<double>(timing.max_us(frame_stage)) / 1000.0);
    }
  }
  const std::uint64_t allocations = guard.allocations();
  const std::size_t odometry_stage = static_cast<std::size_t>(lcv::PipelineStage::kOdometry);
  const std::uint64_t outside_odometry =
      timing.allocations(frame_stage) - timing.allocations(odometry_stage);
  // The map's work runs on this thread here (no map thread): its re-analyses are the map
  // worker's allocations (the demo's map_thread_allocations), counted by the online map, not
  // the per-frame path's (the frame stage's count, which excludes them).
  const lcv::OnlineMapStatistics map_statistics = pipeline.online_map().statistics();
  const std::uint64_t map_worker_allocations = map_statistics.worker_allocations;
  const std::uint64_t per_frame_allocations = timing.allocations(frame_stage);

  std::string json = "{\"stages\": {";
  char buffer[768];
  bool first = true;
  for (std::size_t s = 0; s < timing.stage_count(); ++s) {
    if (timing.count(s) == 0) {
      continue;  // e.g. rectify without calibration
    }
    std::snprintf(buffer, sizeof(buffer), "%s\"%s\": {\"p50\": %.3f, \"p99\": %.3f, \"max\": %.3f",
                  first ? "" : ", ", timing.name(s), timing.quantile_us(s, 0.5) / 1000.0,
                  timing.quantile_us(s, 0.99) / 1000.0,
                  static_cast<double>(timing.max_us(s)) / 1000.0);
    json += buffer;
    lcv::WorkCounter counter{};
    if (lcv::stage_work_counter(static_cast<lcv::PipelineStage>(s), &counter)) {
      const lcv::StageWork work = pipeline.work().work(counter);
      std::snprintf(buffer, sizeof(buffer), ", \"work_max\": %llu, \"work_bound\": %llu",
                    static_cast<unsigned long long>(work.work),
                    static_cast<unsigned long long>(work.bound));
      json += buffer;
    }
    json += "}";
    first = false;
  }
  json += "}, \"work\": {";
  for (std::size_t c = 0; c < lcv::kWorkCounterCount; ++c) {
    const auto counter = static_cast<lcv::WorkCounter>(c);
    std::snprintf(buffer, sizeof(buffer), "%s\"%s\": [%llu, %llu]", c == 0 ? "" : ", ",
                  lcv::work_counter_name(counter),
                  static_cast<unsigned long long>(pipeline.work().max(counter)),
                  static_cast<unsigned long long>(pipeline.work().bound(counter)));
    json += buffer;
  }
  const lcv::PipelineStatistics& statistics = pipeline.statistics();
  std::snprintf(buffer, sizeof(buffer),
                "}, \"clock\": \"%s\", \"frame_ms_max\": %.3f, \"deadline_ms\": %.1f, "
                "\"deadline_misses\": %llu, "
                "\"frame_budget_overruns\": %llu, \"frames\": %u, \"allocations_after_init\": "
                "%llu, \"per_frame_path_allocations\": %llu, \"map_worker_allocations\": %llu, "
                "\"allocations_outside_odometry\": %llu, \"odometry_failures\": %llu, "
                "\"database_evicted\": %llu, \"frame_store_overwritten\": %llu, "
                "\"loops_dropped\": %llu, \"loop_poses_failed\": %llu}",
                arguments.thread_cpu_clock ? "thread_cpu" : "monotonic",
                static_cast<double>(timing.max_us(frame_stage)) / 1000.0, arguments.deadline_ms,
                static_cast<unsigned long long>(deadline_misses),
                static_cast<unsigned long long>(timing.overruns(frame_stage)), processed,
                static_cast<unsigned long long>(allocations),
                static_cast<unsigned long long>(per_frame_allocations),
                static_cast<unsigned long long>(map_worker_allocations),
                static_cast<unsigned long long>(outside_odometry),
                static_cast<unsigned long long>(statistics.odometry_failures),
                static_cast<unsigned long long>(statistics.database_evicted),
                static_cast<unsigned long long>(statistics.frame_store_overwritten),
                static_cast<unsigned long long>(statistics.loops_dropped),
                static_cast<unsigned long long>(statistics.loop_poses_failed));
  json += buffer;
  std::printf("%s\n", json.c_str());
  return 0;
}

// lcv_firmware_demo: the onboard application. Setup (configuration, camera, pipeline, threads:
// everything that allocates), then the per-frame loop on the processing thread:
//   capture thread   acquire -> copy into the frame mailbox -> release the driver buffer at once
//   processing       take the oldest waiting frame -> Pipeline::process (the gap since the last
//                    frame reaches the odometry) -> the pose output, logs and journal (no file
//                    syscall: the log writer's rings) -> every checkpoint.period_s a checkpoint
//   map thread       re-optimises the main map whenever loops arrived (lcv/map/online_map.hpp)
//   log writer       streams frames.csv, verifications.csv, poses.csv to disk, rotated
//   checkpoint       writes checkpoint.lcv atomically
// Two modes: live (v4l2:, or --realtime for sim/replay: latest frame wins, the map result is
// taken when it is ready, the overload ladder acts) and deterministic (sim/replay without
// --realtime: lossless mailbox, map results adopted at fixed frames, ladder off; the same input
// gives the same decisions as a single-threaded run). SIGINT/SIGTERM stop the loop, write a
// final checkpoint and every output, and exit 0; --resume DIR continues a run from DIR's
// checkpoint (frame numbering, trajectory, loops).
//
//   lcv_firmware_demo --source sim|sim:KITTI_POSES|replay:PATH|v4l2:/dev/videoN
//                     [--config FILE] [--frames N] [--out DIR] [--realtime] [--quiet]
//                     [--resume DIR] [--pose-out FILE]
//
// See README.md and docs/deployment.md.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <atomic>
#include "checkpoint.hpp"
#include "demo_outputs.hpp"
#include "lcv/core/config.hpp"
#include "lcv/core/parse_number.hpp"
#include "lcv/core/record_file.hpp"
#include "lcv/core/text_format.hpp"
#include "lcv/pipeline/pipeline.hpp"
#include "lcv/port/camera.hpp"
#include "lcv/port/capture_thread.hpp"
#include "lcv/port/clock.hpp"
#include "lcv/port/durable_file.hpp"
#include "lcv/port/log_writer.hpp"
#include "lcv/port/realtime.hpp"
#include "lcv/port/reconnecting_camera.hpp"
#include "lcv/port/replay_camera.hpp"
#include "lcv/port/sd_notify.hpp"
#include "lcv/port/sim_camera.hpp"
#include "lcv/port/v4l2_camera.hpp"

#include "lcv/port/allocation_counter.hpp"

namespace {

struct Arguments {
  std::string source = "sim";
  std::string config;
  std::string out = "build/demo";
  long long frames = -1;
  bool realtime = false;
  bool quiet = false;
  std::string resume;    ///< --resume DIR: continue from DIR/checkpoint.lcv
  std::string pose_out;  ///< --pose-out FILE (default <out>/poses.csv)
};

void usage() {
  std::fprintf(
      stderr,
      "usage: lcv_firmware_demo [--source sim|sim:KITTI_POSES|replay:PATH|v4l2:/dev/videoN]\n"
      "                         [--config FILE] [--frames N] [--out DIR] [--realtime]\n"
      "                         [--quiet]\n"
      "  sim           the simulated campus (built-in route with loops, look-alike facades)\n"
      "  sim:FILE      a simulated town built along a KITTI pose file, driven along it\n"
      "  replay:PATH   a KITTI odometry, EuRoC or raw-frame folder\n"
      "  v4l2:DEVICE   a live camera (Bumblebee2 Y16 stereo) through V4L2\n"
      "  --frames N    stop after N frames (default: the whole source)\n"
      "  --realtime    live mode for simulation/replay: paced at the frame rate, latest frame\n"
      "                wins, overload ladder on (default: deterministic, as fast as possible)\n"
      "  --resume DIR  continue the run whose checkpoint.lcv is in DIR (none there: start)\n"
      "  --pose-out F  the per-frame pose output stream (default <out>/poses.csv)\n"
      "exit codes: 0 done (also after SIGINT/SIGTERM), 1 setup or source error, 2 usage,\n"
      "            3 outputs could not be written, 4 too few frames processed\n"
      "            (demo.min_processed_fraction; see docs/runtime.md)\n");
}

bool parse_arguments(int argc, char** argv, Arguments* arguments) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const auto value = [&](std::string* target) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "lcv_firmware_demo: %s needs a value\n", flag.c_str());
        return false;
      }
      *target = argv[++i];
      return true;
    };
    std::string text;
    if (flag == "--source") {
      if (!value(&arguments->source))
        return false;
    } else if (flag == "--config") {
      if (!value(&arguments->config))
        return false;
    } else if (flag == "--out") {
      if (!value(&arguments->out))
        return false;
    } else if (flag == "--frames") {
      if (!value(&text))
        return false;
      // Range-checked: frame indices are 32-bit (an overflowing text is an error, not LLONG_MAX).
      std::int64_t frames = 0;
      const lcv::Status parsed =
          lcv::parse_integer(text.c_str(), 1, 4294967295LL, "--frames", &frames);
      if (!parsed.ok()) {
        std::fprintf(stderr, "lcv_firmware_demo: %s\n", parsed.message());
        return false;
      }
      arguments->frames = frames;
    } else if (flag == "--resume") {
      if (!value(&arguments->resume))
        return false;
    } else if (flag == "--pose-out") {
      if (!value(&arguments->pose_out))
        return false;
    } else if (flag == "--realtime") {
      arguments->realtime = true;
    } else if (flag == "--quiet") {
      arguments->quiet = true;
    } else if (flag == "--help" || flag == "-h") {
      usage();
      std::exit(0);
    } else {
      std::fprintf(stderr, "lcv_firmware_demo: unknown argument '%s'\n", flag.c_str());
      usage();
      return false;
    }
  }
  return true;
}

// Keys of the demo itself and of the simulated camera, beside the pipeline's.
struct DemoConfig {
  double frame_rate_hz = 10.0;
  std::uint32_t buffers = 4;
  std::uint32_t mailbox_slots = 4;
  double checkpoint_period_s = 10.0;
  double log_max_file_mb = 16.0;
  double log_disk_budget_mb = 256.0;
  lcv::port::RealtimeOptions capture_realtime;
  lcv::port::RealtimeOptions processing_realtime;
  lcv::port::RealtimeOptions map_realtime;
  lcv::port::SimOptions sim;
  double sim_metres_per_frame = 0.4;
  std::size_t sim_frames = 3000;
  /// A run that ends (not by a signal) having processed fewer than this fraction of the frames
  /// its source gave (processed + corrupt) exits 4; no frame at all is always an error.
  double min_processed_fraction = 0.5;
  lcv::port::ReconnectOptions reconnect;  ///< a live camera's reopen after a disconnect
};

void declare_demo_config(lcv::ConfigSchema* schema, DemoConfig* demo) {
  const DemoConfig d;
  schema->add_real("demo.frame_rate_hz", &demo->frame_rate_hz, d.frame_rate_hz, 0.1, 1000.0,
                   "camera frame rate; the per-frame deadline is its period");
  schema->add_integer<std::uint32_t>("demo.buffers", &demo->buffers, d.buffers, 2, 32,
                                     "camera frame buffers");
  schema->add_integer<std::uint32_t>("demo.mailbox_slots", &demo->mailbox_slots, d.mailbox_slots, 3,
                                     64, "frames waiting between capture and processing");
  schema->add_real("checkpoint.period_s", &demo->checkpoint_period_s, d.checkpoint_period_s, 0.0,
                   86400.0, "seconds between checkpoints (0: only at the end)");
  schema->add_real("logs.max_file_mb", &demo->log_max_file_mb, d.log_max_file_mb, 0.01, 1e6,
                   "size at which a streamed log is rotated (MB)");
  schema->add_real("logs.disk_budget_mb", &demo->log_disk_budget_mb, d.log_disk_budget_mb, 0.03,
                   1e7, "disk a streamed log and its rotations may use together (MB)");
  const struct {
    const char* name;
    lcv::port::RealtimeOptions* options;
  } threads[] = {{"capture", &demo->capture_realtime},
                 {"processing", &demo->processing_realtime},
                 {"map", &demo->map_realtime}};
  for (const auto& thread : threads) {
    const std::string prefix = std::string("runtime.") + thread.name;
    schema->add_integer(prefix + "_priority", &thread.options->priority, 0, 0, 99,
                        "SCHED_FIFO priority of the thread (0: normal scheduling)");
    schema->add_integer<std::uint64_t>(prefix + "_cpus", &thread.options->cpu_mask, 0, 0,
                                       std::uint64_t{1} << 52U,
                                       "CPU affinity mask of the thread (0: any CPU)");
  }
  schema->add_bool("runtime.lock_memory", &demo->processing_realtime.lock_memory, false,
                   "mlockall(MCL_CURRENT | MCL_FUTURE) after setup");
  schema->add_real("demo.min_processed_fraction", &demo->min_processed_fraction,
                   d.min_processed_fraction, 0.0, 1.0,
                   "fewer processed frames than this fraction of those the source gave "
                   "(processed + corrupt): exit code 4");
  lcv::port::ReconnectOptions& r = demo->reconnect;
  schema->add_integer<std::uint32_t>("camera.reopen_backoff_initial_ms",
                                     &r.reopen_backoff_initial_ms,
                                     d.reconnect.reopen_backoff_initial_ms, 1, 600000,
                                     "wait before reopening a disconnected camera (ms)");
  schema->add_integer<std::uint32_t>("camera.reopen_backoff_max_ms", &r.reopen_backoff_max_ms,
                                     d.reconnect.reopen_backoff_max_ms, 1, 3600000,
                                     "the doubling reopen back-off stops here (ms)");
  schema->add_integer<std::uint32_t>("camera.max_reopens", &r.max_reopens, d.reconnect.max_reopens,
                                     0, 1000000,
                                     "disconnects a run survives by reopening (0: none, the "
                                     "first disconnect ends the run)");
  schema->add_integer<std::uint32_t>("camera.max_reopen_attempts", &r.max_reopen_attempts,
                                     d.reconnect.max_reopen_attempts, 1, 1000000,
                                     "failed reopen attempts in a row before the run gives up");
  lcv::port::SimOptions& s = demo->sim;
  schema->add_integer<std::uint64_t>("sim.seed", &s.seed, d.sim.seed, 0, std::uint64_t{1} << 53U,
                                     "world and sensor-noise seed");
  schema->add_integer<std::uint64_t>("sim.route_seed", &s.route.seed, d.sim.route.seed, 0,
                                     std::uint64_t{1} << 53U, "route seed (turns at crossings)");
  schema->add_integer<std::size_t>("sim.frames", &demo->sim_frames, d.sim_frames, 2, 100000000,
                                   "length of the built-in route in frames");
  schema->add_real("sim.metres_per_frame", &demo->sim_metres_per_frame, d.sim_metres_per_frame,
                   0.01, 10.0, "speed along the route (m per frame)");
  schema->add_real("sim.block_metres", &s.route.block_metres, d.sim.route.block_metres, 20.0,
                   1000.0, "street grid spacing (m)");
  schema->add_real("sim.corner_radius_m", &s.route.corner_radius_m, 10.0, 0.0, 500.0,
                   "radius of the route's turns at crossings (m)");
  schema->add_integer("sim.blocks_x", &s.route.blocks_x, d.sim.route.blocks_x, 1, 100,
                      "blocks along x");
  schema->add_integer("sim.blocks_y", &s.route.blocks_y, d.sim.route.blocks_y, 1, 100,
                      "blocks along y");
  schema->add_real("sim.repeated_fraction", &s.world.repeated_fraction,
                   d.sim.world.repeated_fraction, 0.0, 1.0,
                   "fraction of facades copying a repeated texture (look-alike places)");
  schema->add_integer<std::uint32_t>("sim.repeated_textures", &s.world.repeated_textures,
                                     d.sim.world.repeated_textures, 1, 1000,
                                     "distinct repeated facade textures");
  schema->add_integer<std::uint32_t>("sim.occluders", &s.world.occluders, d.sim.world.occluders, 0,
                                     1000, "moving boxes on the streets");
  schema->add_real("sim.camera_height", &s.camera_height, d.sim.camera_height, 0.1, 10.0,
                   "camera height above the ground (m)");
  schema->add_real("sim.noise_sigma", &s.noise_sigma, d.sim.noise_sigma, 0.0, 50.0,
                   "sensor noise (grey levels)");
  schema->add_real("sim.exposure_variation", &s.exposure_variation, d.sim.exposure_variation, 0.0,
                   0.5, "per-frame gain variation");
}

// The bundled vocabulary of the configured extractor's descriptors (own: the default; opencv: the
// one trained on cv::ORB's): where the build left it, else installed beside the executable
// (<prefix>/bin/lcv_firmware_demo -> <prefix>/share/lcv/), as on a board after `cmake --install`.
std::string default_vocabulary(lcv::OrbImplementation extractor) {
  const std::string built =
      extractor == lcv::OrbImplementation::kOpenCv ? LCV_OPENCV_VOCABULARY : LCV_DEFAULT_VOCABULARY;
  if (::access(built.c_str(), R_OK) == 0) {
    return built;
  }
  char executable[4096];
  const ssize_t length = ::readlink("/proc/self/exe", executable, sizeof executable - 1);
  if (length > 0) {
    executable[length] = '\0';
    std::string folder(executable);
    folder = folder.substr(0, folder.find_last_of('/'));
    const std::string name = built.substr(built.find_last_of('/') + 1);
    const std::string installed = folder + "/../share/lcv/" + name;
    if (::access(installed.c_str(), R_OK) == 0) {
      return installed;
    }
  }
  return built;  // the error then names the path that was looked for
}

// Resident memory of this process from /proc/self/status (kB): "VmRSS" now or "VmHWM" (peak).
std::uint64_t resident_kb(const char* field) {
  std::FILE* status = std::fopen("/proc/self/status", "r");
  if (status == nullptr) {
    return 0;
  }
  char line[256];
  std::uint64_t kb = 0;
  const std::size_t length = std::strlen(field);
  while (std::fgets(line, sizeof line, status) != nullptr) {
    if (std::strncmp(line, field, length) == 0 && line[length] == ':') {
      kb = std::strtoull(line + length + 1, nullptr, 10);
      break;
    }
  }
  std::fclose(status);
  return kb;
}

struct Source {
  std::unique_ptr<lcv::port::Camera> camera;
  std::unique_ptr<lcv::port::Camera> device;  ///< v4l2: the V4l2Camera behind `camera`
  lcv::port::MonotonicClock clock;            ///< the reconnecting camera's
  lcv::port::SimCamera* sim = nullptr;
  std::string name;
  std::size_t external_bytes = 0;  ///< the simulator's world and route (memory.limit_mb)
};

// Opens the camera the --source flag names and adapts the pipeline configuration to it.
lcv::Status open_source(const std::string& source, DemoConfig& demo, lcv::PipelineConfig& config,
                        Source* out) {
  lcv::port::CameraOptions camera_options;
  camera_options.width = config.camera.width;
  camera_options.height = config.camera.height;
  camera_options.buffer_count = demo.buffers;
  camera_options.frame_rate_hz = demo.frame_rate_hz;
  out->name = source;
  if (source == "sim" || source.rfind("sim:", 0) == 0) {
    lcv::port::SimOptions options = demo.sim;
    options.route.frames = demo.sim_frames;
    options.route.metres_per_frame = demo.sim_metres_per_frame;
    if (source.size() > 4) {
      options.kitti_pose_path = source.substr(4);
    }
    options.focal = config.camera.focal;
    options.baseline = config.camera.baseline;
    options.order = config.decoder.order;
    options.bayer = config.decoder.bayer;
    // The world and the route count against memory.limit_mb with the pipeline's capacities: an
    // impossible sim.* configuration is refused before anything is built.
    out->external_bytes = lcv::port::SimCamera::estimate_memory_bytes(options);
    LCV_RETURN_IF_ERROR(lcv::check_memory_budget(config, out->external_bytes));
    auto sim = std::make_unique<lcv::port::SimCamera>(options);
    LCV_RETURN_IF_ERROR(sim->open(camera_options));
    const lcv::port::SimCameraModel model = sim->camera_model();
    config.camera = lcv::StereoCameraModel{model.width,    model.height,   model.focal,
                                           model.center_x, model.center_y, model.baseline};
    out->sim = sim.get();
    out->camera = std::move(sim);
    return lcv::Status();
  }
  if (source.rfind("replay:", 0) == 0) {
    const std::string path = source.substr(7);
    lcv::Result<lcv::port::ReplayLayout> layout = lcv::port::detect_replay_layout(path);
    if (!layout.ok()) {
      return layout.status();
    }
    if (*layout == lcv::port::ReplayLayout::kKitti) {
      lcv::port::KittiCalibration calibration;
      LCV_RETURN_IF_ERROR(lcv::port::load_kitti_calibration(path, &calibration));
      config.camera =
          lcv::StereoCameraModel{calibration.width,    calibration.height,   calibration.focal,
                                 calibration.center_x, calibration.center_y, calibration.baseline};
    } else if (*layout == lcv::port::ReplayLayout::kEuroc) {
      lcv::port::EurocCalibrationFiles files;
      LCV_RETURN_IF_ERROR(lcv::port::find_euroc_calibration(path, &files));
      if (config.calibration_stereo.empty() && config.calibration_euroc_left.empty()) {
        config.calibration_euroc_left = files.left;
        config.calibration_euroc_right = files.right;
      }
    }
    lcv::Result<std::unique_ptr<lcv::port::ReplayCamera>> replay =
        lcv::port::open_replay_camera(path, camera_options);
    if (!replay.ok()) {
      return replay.status();
    }
    if (*layout != lcv::port::ReplayLayout::kKitti) {
      // EuRoC and raw recordings: the pipeline takes the recorded size (a raw recording that is
      // not 640x480 is decoded at its own size, never dropped frame by frame as "corrupt").
      const std::uint32_t width = (*replay)->width();
      const std::uint32_t height = (*replay)->height();
      // A raw recording carries no calibration: a principal point outside the middle half of
      // the image is another camera's (the defaults are a 640x480 one's).
      const auto far_from_centre = [](double centre, std::uint32_t size) {
        return centre < 0.25 * size || centre > 0.75 * size;
      };
      if (*layout == lcv::port::ReplayLayout::kRawFrames &&
          (far_from_centre(config.camera.center_x, width) ||
           far_from_centre(config.camera.center_y, height))) {
        return lcv::Status::error(
            lcv::StatusCode::kInvalidArgument,
            "%s: the recording is %ux%u, but the camera's principal point (camera.center_x "
            "%.1f, camera.center_y %.1f) is far from its centre (the calibration of another "
            "image size?): give this camera's camera.* keys with --config",
            (*replay)->name(), width, height, config.camera.center_x, config.camera.center_y);
      }
      config.camera.width = width;
      config.camera.height = height;
    }
    out->camera = std::move(*replay);
    return lcv::Status();
  }
  if (source.rfind("v4l2:", 0) == 0) {
    auto v4l2 = std::make_unique<lcv::port::V4l2Camera>(source.substr(5).c_str());
    camera_options.format = lcv::PixelFormat::kStereoInterleaved16;
    // A disconnect (unplug, ENODEV, EIO) is survived by reopening with a bounded back-off.
    auto reconnecting =
        std::make_unique<lcv::port::ReconnectingCamera>(v4l2.get(), &out->clock, demo.reconnect);
    LCV_RETURN_IF_ERROR(reconnecting->open(camera_options));
    out->device = std::move(v4l2);
    out->camera = std::move(reconnecting);
    return lcv::Status();
  }
  return lcv::Status::error(lcv::StatusCode::kInvalidArgument,
                            "--source '%s': expected sim, sim:FILE, replay:PATH or v4l2:DEVICE",
                            source.c_str());
}

// --- The runtime's pieces ------------------------------------------------------------------

std::atomic<int> g_stop_signal{0};

extern "C" void on_stop_signal(int signal_number) {
  g_stop_signal.store(signal_number);
}

// SIGINT/SIGTERM end the loop (no SA_RESTART: a blocking call returns EINTR and the loop sees it).
void install_stop_handlers() {
  struct sigaction action = {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// Paces a simulated or replayed camera at the frame rate (live mode for recorded sources): each
// acquire() returns no earlier than one period after the previous one.
class PacedCamera final : public lcv::port::Camera {
 public:
  PacedCamera(lcv::port::Camera* inner, const lcv::port::Clock* clock, std::uint64_t period_us)
      : inner_(inner), clock_(clock), period_us_(period_us) {}
  lcv::Status open(const lcv::port::CameraOptions& options) override {
    return inner_->open(options);
  }
  lcv::Status acquire(lcv::port::CameraFrame* frame, std::uint32_t timeout_ms) noexcept override {
    const std::uint64_t now = clock_->now_us();
    if (next_us_ > now) {
      const std::uint64_t wait = next_us_ - now;
      timespec pause{static_cast<time_t>(wait / 1000000U),
                     static_cast<long>((wait % 1000000U) * 1000U)};
      nanosleep(&pause, nullptr);
    }
    next_us_ = std::max(next_us_, now) + period_us_;
    return inner_->acquire(frame, timeout_ms);
  }
  lcv::Status release(const lcv::port::CameraFrame& frame) noexcept override {
    return inner_->release(frame);
  }
  void close() noexcept override { inner_->close(); }
  lcv::port::CameraStatistics statistics() const noexcept override { return inner_->statistics(); }
  const char* name() const noexcept override { return inner_->name(); }

 private:
  lcv::port::Camera* inner_;
  const lcv::port::Clock* clock_;
  std::uint64_t period_us_;
  std::uint64_t next_us_ = 0;
};

// The map thread: runs the online map's worker until stopped, sleeping 1 ms when idle.
class MapThread {
 public:
  ~MapThread() { stop(); }
  lcv::Status start(lcv::OnlineMap* map, const lcv::port::RealtimeOptions& realtime) {
    map_ = map;
    map->attach_worker();
    try {
      thread_ = std::thread([this, realtime] {
        realtime_status_ = lcv::port::apply_thread_realtime(realtime);
        while (!stop_.load(std::memory_order_acquire)) {
          if (!map_->work()) {
            timespec pause{0, 1000000};
            nanosleep(&pause, nullptr);
          }
        }
        while (map_->work()) {
        }  // what is queued when stopped
      });
    } catch (...) {
      map->detach_worker();
      return lcv::Status::error(lcv::StatusCode::kInternal, "cannot start the map thread");
    }
    return lcv::Status();
  }
  void stop() {
    if (thread_.joinable()) {
      stop_.store(true, std::memory_order_release);
      thread_.join();
      map_->detach_worker();
    }
  }
  [[nodiscard]] const lcv::Status& realtime_status() const { return realtime_status_; }

 private:
  lcv::OnlineMap* map_ = nullptr;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  lcv::Status realtime_status_;
};

std::uint64_t thread_allocations(void* /*context*/) {
  const lcv::port::AllocationCounts counts = lcv::port::thread_allocation_counts_now();
  return counts.allocations + counts.reallocations;
}

// FNV-1a 64 of a file's bytes (the configuration and the vocabulary a checkpoint belongs to).
lcv::Result<std::uint64_t> file_hash(const std::string& path) {
  if (path.empty()) {
    return lcv::fnv1a_64("", 0);
  }
  std::vector<std::uint8_t> bytes;
  const lcv::Status read = lcv::port::read_whole_file(path.c_str(), &bytes, 1U << 30U);
  if (!read.ok()) {
    return read;
  }
  return lcv::fnv1a_64(bytes.data(), bytes.size());
}

void warn_realtime(const char* thread, const lcv::Status& status) {
  if (!status.ok()) {
    std::fprintf(stderr,
                 "lcv_firmware_demo: warning: %s thread real-time settings: %s (going on)\n",
                 thread, status.message());
  }
}

std::string json_number(std::uint64_t value) {
  return std::to_string(value);
}
std::string json_string(const std::string& text) {
  return lcv::json_string(text);  // escaped, invalid UTF-8 replaced (lcv/core/text_format.hpp)
}

}  // namespace

int main(int argc, char** argv) {
  Arguments arguments;
  if (!parse_arguments(argc, argv, &arguments)) {
    return 2;
  }
  install_stop_handlers();
  lcv::port::MonotonicClock clock;
  const std::uint64_t start_us = clock.now_us();
  lcv::port::SdNotifier notifier;
  if (const lcv::Status opened = notifier.open(); !opened.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: %s (no systemd notification)\n", opened.message());
  }

  // Configuration: defaults, then the file. Unknown keys are errors.
  lcv::PipelineOptions options;
  lcv::PipelineConfig& config = options.config;
  DemoConfig demo;
  lcv::ConfigSchema schema;
  lcv::declare_pipeline_config(&schema, &config);
  declare_demo_config(&schema, &demo);
  lcv::apply_config_defaults(schema);
  if (!arguments.config.empty()) {
    const lcv::Status loaded = lcv::load_config_file(arguments.config, schema);
    if (!loaded.ok()) {
      std::fprintf(stderr, "lcv_firmware_demo: %s\n", loaded.message());
      return 1;
    }
  }
  // The output folder must be writable before anything runs (the camera, the simulated world
  // and the pipeline take seconds to set up): an error in the first second, with the reason.
  {
    lcv::Status writable = lcv::port::check_directory_writable(arguments.out.c_str());
    if (writable.ok()) {
      // From here until the manifest is written, last, the folder is recognisably incomplete.
      writable = lcv::port::OutputManifest(arguments.out).begin();
    }
    if (!writable.ok()) {
      std::fprintf(stderr, "lcv_firmware_demo: --out: %s\n", writable.message());
      return 1;
    }
  }
  if (config.vocabulary.empty()) {
    config.vocabulary =
        default_vocabulary(config.features_extractor == "opencv" ? lcv::OrbImplementation::kOpenCv
                                                                 : lcv::OrbImplementation::kOwn);
  }
  lcv::Status status = config.finalise();
  Source source;
  if (status.ok()) {
    status = open_source(arguments.source, demo, config, &source);
  }
  if (status.ok()) {
    status = config.finalise();  // the source may have changed the camera
  }
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: %s\n", status.message());
    return 1;
  }
  const bool live = arguments.realtime || arguments.source.rfind("v4l2:", 0) == 0;
  options.clock = clock.view();
  options.allocations = lcv::AllocationCounter{thread_allocations, nullptr};
  options.thread_allocations = lcv::AllocationCounter{thread_allocations, nullptr};
  options.map_mode = live ? lcv::OnlineMapMode::kLive : lcv::OnlineMapMode::kDeterministic;
  options.live = live;
  options.external_bytes = source.external_bytes;
  lcv::Pipeline pipeline;
  status = pipeline.init(options);
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: pipeline: %s\n", status.message());
    return 1;
  }

  // What a checkpoint belongs to: the configuration text and the vocabulary bytes.
  const lcv::Result<std::uint64_t> configuration_hash = file_hash(arguments.config);
  const lcv::Result<std::uint64_t> vocabulary_hash = file_hash(config.vocabulary);
  if (!configuration_hash.ok() || !vocabulary_hash.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: %s\n",
                 (!configuration_hash.ok() ? configuration_hash.status() : vocabulary_hash.status())
                     .message());
    return 1;
  }
  // Logs kept for the end-of-run evaluation: as many frames as the main map holds (no limit
  // taken from the source); beyond them the streamed logs and checkpoints still cover the run.
  const std::uint32_t log_capacity =
      static_cast<std::uint32_t>(config.map.window * config.map.max_windows);
  // Verifications a frame can have: K, or N_t for the exhaustive baseline.
  const std::uint32_t verifications_per_frame = static_cast<std::uint32_t>(
      config.sampler_options.setting.scheme == lcv::SamplingScheme::kExhaustive
          ? config.sampler_options.candidates_per_frame
          : config.sampler_options.pairs_per_frame);
  std::vector<lcv::demo::FrameLog> frames;
  std::vector<lcv::demo::VerificationLog> verifications;
  lcv::demo::CheckpointJournal journal;
  try {
    frames.reserve(log_capacity);
    verifications.reserve(std::size_t{log_capacity} * verifications_per_frame);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lcv_firmware_demo: logs of %u frames: %s\n", log_capacity, e.what());
    return 1;
  }
  status = journal.init(log_capacity, verifications_per_frame, config.map.max_loops,
                        *configuration_hash, *vocabulary_hash);
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: checkpoint journal: %s\n", status.message());
    return 1;
  }
  lcv::demo::RunCounters counters;
  counters.source = source.camera->name();
  counters.deadline_ms = 1000.0 / demo.frame_rate_hz;
  const std::string checkpoint_path = arguments.out + "/checkpoint.lcv";

  // --resume: the first part's frames, loops and counters.
  std::uint32_t resumed_from = 0;
  lcv::demo::CheckpointCounters resumed;
  if (!arguments.resume.empty()) {
    const std::string path = arguments.resume + "/checkpoint.lcv";
    if (::access(path.c_str(), F_OK) != 0) {
      std::fprintf(stderr, "lcv_firmware_demo: --resume: no %s: starting a new run\n",
                   path.c_str());
    } else {
      lcv::demo::LoadedCheckpoint checkpoint;
      status = lcv::demo::load_checkpoint(path, *configuration_hash, *vocabulary_hash,
                                          journal.capacity(), &checkpoint);
      if (status.ok() && checkpoint.frames.size() > log_capacity) {
        status = lcv::Status::error(lcv::StatusCode::kCapacityExceeded,
                                    "%s holds %zu frames, this configuration keeps %u",
                                    path.c_str(), checkpoint.frames.size(), log_capacity);
      }
      if (status.ok()) {
        status = pipeline.restore(
            checkpoint.restored.data(), static_cast<std::uint32_t>(checkpoint.restored.size()),
            checkpoint.loops.data(), checkpoint.loops.size(), checkpoint.counters.statistics);
      }
      if (!status.ok()) {
        std::fprintf(stderr, "lcv_firmware_demo: --resume: %s\n", status.message());
        return 1;
      }
      resumed_from = static_cast<std::uint32_t>(checkpoint.frames.size());
      resumed = checkpoint.counters;
      frames = checkpoint.frames;
      verifications = checkpoint.verifications;
      journal.restore(checkpoint, pipeline);
      if (source.sim != nullptr) {
        source.sim->seek(resumed_from);  // the drive continues where the checkpoint left it
      }
      if (!arguments.quiet) {
        std::fprintf(stderr, "lcv_firmware_demo: resumed from %s: %u frames, %zu loops%s\n",
                     path.c_str(), resumed_from, checkpoint.loops.size(),
                     checkpoint.torn_tail ? " (its torn tail was ignored)" : "");
      }
    }
  }
  counters.deadline_misses = resumed.deadline_misses;
  counters.decode_corrupt = resumed.decode_corrupt;

  // Streamed logs (the writer thread does every file syscall).
  lcv::port::AsyncLogWriter writer;
  lcv::port::LogFile* frames_csv = nullptr;
  lcv::port::LogFile* verifications_csv = nullptr;
  lcv::port::LogFile* poses_csv = nullptr;
  const std::string frames_path = arguments.out + "/frames.csv";
  const std::string verifications_path = arguments.out + "/verifications.csv";
  const std::string poses_path =
      arguments.pose_out.empty() ? arguments.out + "/poses.csv" : arguments.pose_out;
  {
    lcv::port::LogFileOptions file;
    file.max_file_bytes = static_cast<std::size_t>(demo.log_max_file_mb * 1e6);
    file.disk_budget_bytes = static_cast<std::size_t>(demo.log_disk_budget_mb * 1e6);
    status = writer.init(lcv::port::AsyncLogWriterOptions{});
    const auto add = [&](const std::string& path, const char* header, lcv::port::LogFile** out) {
      if (!status.ok()) {
        return;
      }
      file.path = path.c_str();
      file.header = header;
      lcv::Result<lcv::port::LogFile*> added = writer.add_file(file);
      status = added.status();
      if (added.ok()) {
        *out = *added;
      }
    };
    add(frames_path,
        "frame,timestamp_s,frame_ms,odometry,odometry_inliers,features,motion_x,motion_y,"
        "motion_yaw,candidates,verifications,matched,hypothesis,degrade_level,frames_lost_before,"
        "truth_x,truth_y,truth_yaw\n",
        &frames_csv);
    add(verifications_path, "frame,query,match,inliers\n", &verifications_csv);
    add(poses_path,
        "frame,timestamp_s,x,y,yaw,correction_x,correction_y,correction_yaw,var_x,var_y,var_yaw,"
        "map_version,limited\n",
        &poses_csv);
    if (status.ok()) {
      status = writer.start();
    }
    if (!status.ok()) {
      std::fprintf(stderr, "lcv_firmware_demo: logs: %s\n", status.message());
      return 1;
    }
  }

  // Threads: checkpoints, the map, capture.
  lcv::demo::CheckpointThread checkpoints;
  status = checkpoints.start(&journal, checkpoint_path);
  MapThread map_thread;
  if (status.ok()) {
    status = map_thread.start(&pipeline.online_map(), demo.map_realtime);
  }
  // --realtime paces a recorded source (sim, replay) at the frame rate; a camera paces itself.
  const bool replay = arguments.source.rfind("replay:", 0) == 0;
  std::unique_ptr<PacedCamera> paced;
  lcv::port::Camera* camera = source.camera.get();
  if (arguments.realtime && (source.sim != nullptr || replay)) {
    paced = std::make_unique<PacedCamera>(camera, &clock,
                                          static_cast<std::uint64_t>(1e6 / demo.frame_rate_hz));
    camera = paced.get();
  }
  if (status.ok() && resumed_from > 0 && replay) {
    // A replay continues after the frames the first part processed.
    for (std::uint32_t skipped = 0; skipped < resumed_from; ++skipped) {
      lcv::port::CameraFrame frame;
      if (!source.camera->acquire(&frame, 1000).ok()) {
        break;
      }
      source.camera->release(frame).ignore();
    }
  }
  lcv::port::CaptureThread capture;
  lcv::port::CaptureThreadOptions capture_options;
  capture_options.mailbox.policy =
      live ? lcv::port::MailboxPolicy::kLatestWins : lcv::port::MailboxPolicy::kBlocking;
  capture_options.mailbox.slot_count = demo.mailbox_slots;
  capture_options.mailbox.slot_bytes = lcv::port::FrameMailbox::frame_bytes(
      config.camera.width, config.camera.height,
      replay ? lcv::PixelFormat::kStereoPlanar8 : lcv::PixelFormat::kStereoInterleaved16);
  capture_options.acquire_timeout_ms = static_cast<std::uint32_t>(2000.0 / demo.frame_rate_hz) + 1U;
  capture_options.realtime = demo.capture_realtime;
  if (status.ok()) {
    status = capture.init(camera, capture_options);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: %s\n", status.message());
    return 1;
  }
  warn_realtime("processing", lcv::port::apply_thread_realtime(demo.processing_realtime));
  if (demo.processing_realtime.lock_memory) {
    warn_realtime("processing (mlockall)", lcv::port::lock_memory_and_pretouch());
  }

  const auto deadline_us = static_cast<std::uint64_t>(1e6 / demo.frame_rate_hz);
  const std::uint32_t wait_ms = static_cast<std::uint32_t>(3.0 * counters.deadline_ms) + 1U;
  const std::uint64_t loop_start_us = clock.now_us();
  counters.setup_seconds = static_cast<double>(loop_start_us - start_us) * 1e-6;
  counters.rss_after_setup_kb = resident_kb("VmRSS");
  const long long frame_limit = arguments.frames;
  if (!arguments.quiet) {
    std::fprintf(stderr,
                 "lcv_firmware_demo: %s, %ux%u, K = %zu, setting %s, %s mode, deadline %.1f ms, "
                 "setup %.2f s\n",
                 counters.source.c_str(), config.camera.width, config.camera.height,
                 config.sampler_options.pairs_per_frame,
                 lcv::setting_name(config.sampler_options.setting), live ? "live" : "deterministic",
                 counters.deadline_ms, counters.setup_seconds);
  }
  status = capture.start();
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: capture: %s\n", status.message());
    return 1;
  }
  warn_realtime("capture", capture.realtime_status());
  notifier.ready().ignore();
  const std::uint64_t watchdog_us = notifier.watchdog_interval_us() / 2;
  std::uint64_t last_watchdog_us = clock.now_us();
  const auto checkpoint_period_us = static_cast<std::uint64_t>(demo.checkpoint_period_s * 1e6);
  std::uint64_t last_checkpoint_us = clock.now_us();
  std::uint64_t checkpoint_sequence = resumed.sequence;
  std::uint8_t checkpoint_header[48];
  const std::uint64_t sampler_verifications_before = resumed.sampler_verifications;

  const auto checkpoint_counters = [&]() {
    lcv::demo::CheckpointCounters c;
    c.frames = pipeline.frame_count();
    c.statistics = pipeline.statistics();
    c.sampler_verifications =
        sampler_verifications_before + pipeline.sampler().statistics().verifications;
    c.deadline_misses = counters.deadline_misses;
    c.decode_corrupt = counters.decode_corrupt;
    const lcv::port::CaptureThreadStatistics cs = capture.statistics();
    c.camera_frames = resumed.camera_frames + cs.camera.frames;
    c.camera_dropped = resumed.camera_dropped + cs.camera.dropped;
    c.camera_corrupt = resumed.camera_corrupt + cs.camera.corrupt;
    c.camera_timeouts = resumed.camera_timeouts + cs.camera.timeouts;
    c.mailbox_dropped = resumed.mailbox_dropped + cs.mailbox.dropped_by_mailbox;
    c.sequence = ++checkpoint_sequence;
    return c;
  };

  // The per-frame loop. Nothing in it allocates except OpenCV's ORB inside the pipeline's
  // odometry stage (counted per stage, on this thread); no file syscall (the logs' rings).
  lcv::port::AllocationGuard loop_guard(lcv::port::AllocationScope::kThisThread);
  lcv::port::AllocationGuard process_guard(lcv::port::AllocationScope::kProcess);
  const std::size_t progress_every = 300;
  std::uint64_t frames_processed = 0;
  std::uint64_t mailbox_waits = 0;
  std::uint64_t frames_not_evaluated = 0;
  lcv::Status exit_status;
  lcv::Status last_process_error;  ///< why the last frame the pipeline refused was refused
  bool stopped_by_signal = false;
  while (true) {
    if (g_stop_signal.load() != 0) {
      stopped_by_signal = true;
      break;
    }
    if (frame_limit > 0 && static_cast<long long>(frames_processed) >= frame_limit) {
      break;
    }
    if (watchdog_us > 0 && clock.now_us() - last_watchdog_us >= watchdog_us) {
      notifier.watchdog().ignore();
      last_watchdog_us = clock.now_us();
    }
    const lcv::port::MailboxFrame* frame = nullptr;
    const lcv::Status taken = capture.mailbox().acquire(&frame, wait_ms);
    if (taken.code() == lcv::StatusCode::kTimeout) {
      ++mailbox_waits;
      continue;
    }
    if (!taken.ok()) {  // closed: the end of the source, or it failed
      if (capture.state() == lcv::port::CaptureState::kFailed) {
        exit_status = capture.last_error();
      }
      break;
    }
    const std::uint64_t t0 = clock.now_us();
    lcv::FrameResult result;
    const lcv::Status processed = pipeline.process(frame->raw, &result, frame->dropped_before);
    const std::uint64_t t1 = clock.now_us();
    lcv::demo::FrameLog log;
    log.timestamp_us = frame->raw.timestamp_us;
    log.truth = frame->raw.ground_truth;
    capture.mailbox().release().ignore();  // the frame we hold: cannot fail
    if (!processed.ok()) {
      ++counters.decode_corrupt;
      last_process_error = processed;
      continue;
    }
    ++frames_processed;
    if (t1 - t0 > deadline_us) {
      ++counters.deadline_misses;
    }
    const lcv::PoseOutput& pose = pipeline.pose_output();
    log.frame_ms = static_cast<double>(t1 - t0) / 1000.0;
    log.result = result;
    log.online_pose = pose.corrected;
    log.map_version = pose.map_version;
    // The frame's verifications, in global frame numbers.
    const lcv::StepReport& step = pipeline.last_step();
    const std::uint32_t base = pipeline.frame_base();
    lcv::demo::VerificationLog frame_verifications[256];
    std::uint32_t verification_count = 0;
    for (std::size_t n = 0; n < step.verification_count && n < 256; ++n) {
      const lcv::VerificationRecord& record = step.verifications[n];
      frame_verifications[verification_count++] = {record.query + base, record.match + base,
                                                   record.inliers};
      verifications_csv->appendf("%u,%u,%u,%u\n", result.frame, record.query + base,
                                 record.match + base, record.inliers);
    }
    if (frames.size() >= frames.capacity()) {
      ++frames_not_evaluated;  // beyond the map's frames: streamed and journaled, not evaluated
    } else {
      frames.push_back(log);
      for (std::uint32_t n = 0;
           n < verification_count && verifications.size() < verifications.capacity(); ++n) {
        verifications.push_back(frame_verifications[n]);
      }
    }
    journal.add_frame(
        log,
        lcv::Pipeline::RestoredFrame{result.odometry_pose, pipeline.travelled(result.frame),
                                     result.odometry_fallback},
        frame_verifications, verification_count);
    journal.add_new_loops(pipeline);
    // Each line in pieces of at most 9 conversions: glibc's printf allocates a scratch buffer
    // for longer argument lists (seen with 18), and this path must not allocate.
    {
      char line[512];
      int n = std::snprintf(line, sizeof line, "%u,%.6f,%.3f,%s,%u,%u,", result.frame,
                            static_cast<double>(log.timestamp_us) * 1e-6, log.frame_ms,
                            lcv::odometry_status_name(result.odometry), result.odometry_inliers,
                            result.features);
      n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n),
                         "%.4f,%.4f,%.5f,%u,%u,%u,", result.motion.translation().x(),
                         result.motion.translation().y(), result.motion.angle(), result.candidates,
                         result.verifications, result.matched);
      n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n),
                         "%d,%u,%llu,%.3f,%.3f,%.5f\n", result.hypothesis_built ? 1 : 0,
                         result.degrade_level,
                         static_cast<unsigned long long>(result.frames_lost_before), log.truth.x,
                         log.truth.y, log.truth.yaw);
      frames_csv->append(line, static_cast<std::size_t>(n));
      n = std::snprintf(line, sizeof line, "%u,%.6f,%.4f,%.4f,%.5f,%.4f,%.4f,%.5f,", pose.frame,
                        static_cast<double>(pose.timestamp_us) * 1e-6,
                        pose.corrected.translation().x(), pose.corrected.translation().y(),
                        pose.corrected.angle(), pose.correction.translation().x(),
                        pose.correction.translation().y(), pose.correction.angle());
      n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n),
                         "%.6g,%.6g,%.6g,%llu,%d\n", pose.covariance(0, 0), pose.covariance(1, 1),
                         pose.covariance(2, 2), static_cast<unsigned long long>(pose.map_version),
                         pose.limited ? 1 : 0);
      poses_csv->append(line, static_cast<std::size_t>(n));
    }
    if (checkpoint_period_us > 0 && t1 - last_checkpoint_us >= checkpoint_period_us) {
      const std::size_t size = journal.snapshot(checkpoint_counters(), checkpoint_header);
      checkpoints.request(size, checkpoint_header);
      last_checkpoint_us = t1;
    }
    if (!arguments.quiet && frames_processed % progress_every == 0) {
      const lcv::StageTimingTable& timing = pipeline.timing();
      const auto f = static_cast<std::size_t>(lcv::PipelineStage::kFrame);
      std::fprintf(stderr,
                   "lcv_firmware_demo: frame %u, %.0f m, frame ms p50 %.1f p99 %.1f max %.1f, "
                   "loops %zu, map version %llu, deadline misses %llu\n",
                   result.frame, pipeline.travelled(result.frame),
                   timing.quantile_us(f, 0.5) / 1000.0, timing.quantile_us(f, 0.99) / 1000.0,
                   static_cast<double>(timing.max_us(f)) / 1000.0, pipeline.loop_count(),
                   static_cast<unsigned long long>(pose.map_version),
                   static_cast<unsigned long long>(counters.deadline_misses));
    }
  }
  counters.allocations_after_init = static_cast<std::int64_t>(loop_guard.allocations());
  const std::uint64_t all_thread_allocations = process_guard.allocations();
  const auto pipeline_allocations = static_cast<std::int64_t>(
      pipeline.timing().allocations(static_cast<std::size_t>(lcv::PipelineStage::kFrame)));
  counters.allocations_outside_pipeline = counters.allocations_after_init - pipeline_allocations;
  notifier.stopping().ignore();
  capture.stop();
  counters.rss_after_loop_kb = resident_kb("VmRSS");  // after the count: reading it allocates
  counters.rss_peak_kb = resident_kb("VmHWM");
  const lcv::port::CaptureThreadStatistics capture_statistics = capture.statistics();
  counters.camera_frames = resumed.camera_frames + capture_statistics.camera.frames;
  counters.camera_dropped = resumed.camera_dropped + capture_statistics.camera.dropped;
  counters.camera_corrupt = resumed.camera_corrupt + capture_statistics.camera.corrupt;
  counters.camera_timeouts = resumed.camera_timeouts + capture_statistics.camera.timeouts;
  const lcv::Status camera_last_error = source.camera->last_error();
  source.camera->close();

  // The map's last solve (the map thread still runs it), then the final checkpoint and outputs.
  const std::uint64_t solve_start = clock.now_us();
  lcv::pose_graph::Summary summary;
  status = pipeline.finish_map(&summary);
  counters.map_solve_ms = static_cast<double>(clock.now_us() - solve_start) / 1000.0;
  counters.map_iterations = summary.iterations;
  map_thread.stop();
  warn_realtime("map", map_thread.realtime_status());
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: map solve: %s\n", status.message());
  }
  journal.add_new_loops(pipeline);
  const std::size_t checkpoint_size = journal.snapshot(checkpoint_counters(), checkpoint_header);
  const lcv::Status checkpointed =
      checkpoints.write_now_and_stop(checkpoint_size, checkpoint_header);
  if (!checkpointed.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: checkpoint: %s\n", checkpointed.message());
  }
  const lcv::Status logs_flushed = writer.stop();
  if (!logs_flushed.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: logs: %s\n", logs_flushed.message());
  }

  const lcv::demo::Evaluation evaluation = lcv::demo::evaluate(pipeline, frames, verifications);
  const lcv::OnlineMapStatistics map_statistics = pipeline.online_map().statistics();
  const lcv::DegradeStatistics& ladder = pipeline.ladder().statistics();
  const lcv::PipelineStatistics& pipeline_statistics = pipeline.statistics();
  auto& extra = counters.extra;
  extra.emplace_back("mode", live ? "\"live\"" : "\"deterministic\"");
  extra.emplace_back("stopped_by_signal", stopped_by_signal ? "true" : "false");
  extra.emplace_back("resumed_from_frame", json_number(std::uint64_t{resumed_from}));
  extra.emplace_back("frames_processed_this_run", json_number(frames_processed));
  extra.emplace_back(
      "frames_dropped_capture",
      json_number(resumed.mailbox_dropped + capture_statistics.mailbox.dropped_by_mailbox));
  extra.emplace_back("camera_gaps", json_number(pipeline_statistics.camera_gaps));
  extra.emplace_back("frames_lost", json_number(pipeline_statistics.frames_lost));
  extra.emplace_back("degraded_frames", json_number(ladder.degraded_frames));
  {
    std::string levels = "[";
    for (std::uint32_t level = 0;
         level < pipeline.ladder().levels() && level < lcv::DegradeStatistics::kMaxLevels;
         ++level) {
      levels += (level > 0 ? ", " : "") + json_number(ladder.frames_at_level[level]);
    }
    levels += "]";
    extra.emplace_back(
        "degrade",
        "{\"active\": " + std::string(pipeline.ladder().active() ? "true" : "false") +
            ", \"overruns\": " + json_number(ladder.overruns) + ", \"steps_down\": " +
            json_number(ladder.steps_down) + ", \"steps_up\": " + json_number(ladder.steps_up) +
            ", \"max_level\": " + json_number(std::uint64_t{ladder.max_level}) +
            ", \"verifications_shed\": " + json_number(ladder.verifications_shed) +
            ", \"skipped_database_inserts\": " + json_number(ladder.skipped_database_inserts) +
            ", \"frames_at_level\": " + levels + "}");
  }
  extra.emplace_back("map_thread_allocations", json_number(map_statistics.worker_allocations));
  extra.emplace_back("allocations_all_threads", json_number(all_thread_allocations));
  extra.emplace_back(
      "online_map",
      "{\"solves\": " + json_number(map_statistics.solves) +
          ", \"iterations\": " + json_number(map_statistics.iterations) +
          ", \"reanalyses\": " + json_number(map_statistics.reanalyses) +
          ", \"adopted\": " + json_number(map_statistics.adopted) +
          ", \"waits\": " + json_number(map_statistics.waits) +
          ", \"queue_high_water\": " + json_number(std::uint64_t{map_statistics.queue_high_water}) +
          ", \"queue_full_waits\": " + json_number(map_statistics.queue_full_waits) +
          ", \"loops_dropped_queue_full\": " +
          json_number(map_statistics.loops_dropped_queue_full) +
          ", \"frozen\": " + std::string(map_statistics.frozen ? "true" : "false") +
          ", \"limited_frames\": " + json_number(map_statistics.limited_frames) +
          ", \"final_version\": " + json_number(pipeline.online_map().adopted().version) + "}");
  extra.emplace_back("checkpoints_written", json_number(checkpoints.written()));
  extra.emplace_back("checkpoint_failures", json_number(checkpoints.failures()));
  extra.emplace_back("checkpoint_frames_not_kept", json_number(journal.frames_not_journaled()));
  {
    std::string logs = "{";
    const lcv::port::LogFile* files[] = {frames_csv, verifications_csv, poses_csv};
    const char* names[] = {"frames", "verifications", "poses"};
    for (int i = 0; i < 3; ++i) {
      const lcv::port::LogFileCounters c = files[i]->counters();
      logs += std::string(i > 0 ? ", " : "") + "\"" + names[i] +
              "\": {\"records\": " + json_number(c.records_written) +
              ", \"dropped\": " + json_number(c.records_dropped + c.records_lost) +
              ", \"rotations\": " + json_number(c.rotations) +
              ", \"write_errors\": " + json_number(c.write_errors) + "}";
    }
    extra.emplace_back("logs", logs + "}");
  }
  extra.emplace_back("mailbox_waits", json_number(mailbox_waits));
  extra.emplace_back("frames_not_evaluated", json_number(frames_not_evaluated));
  extra.emplace_back("source_error", json_string(exit_status.ok() ? "" : exit_status.message()));
  {
    const lcv::port::CameraStatistics& c = capture_statistics.camera;
    extra.emplace_back(
        "camera_faults",
        "{\"interrupted\": " + json_number(c.interrupted) +
            ", \"timestamps_other_clock\": " + json_number(c.timestamps_other_clock) +
            ", \"timestamps_zero\": " + json_number(c.timestamps_zero) +
            ", \"timestamps_backwards\": " + json_number(c.timestamps_backwards) +
            ", \"disconnects\": " + json_number(c.disconnects) + ", \"reopens\": " +
            json_number(c.reopens) + ", \"reopen_failures\": " + json_number(c.reopen_failures) +
            ", \"gap_frames\": " + json_number(c.gap_frames) + ", \"last_error\": " +
            json_string(camera_last_error.ok() ? "" : camera_last_error.message()) + "}");
  }
  // Exit code 4: too few frames processed (not after a signal, not a resumed run that found
  // nothing left to do). The reason names the camera's or the decoder's last error.
  const std::uint64_t frames_offered = frames_processed +
                                       (counters.decode_corrupt - resumed.decode_corrupt) +
                                       capture_statistics.camera.corrupt;
  const double processed_fraction = frames_offered > 0 ? static_cast<double>(frames_processed) /
                                                             static_cast<double>(frames_offered)
                                                       : 0.0;
  std::string too_few;
  if (!stopped_by_signal && exit_status.ok() && !(frames_offered == 0 && resumed_from > 0) &&
      (frames_processed == 0 || processed_fraction < demo.min_processed_fraction)) {
    const lcv::Status& reason = !last_process_error.ok() ? last_process_error : camera_last_error;
    char text[768];
    std::snprintf(text, sizeof text,
                  "%llu of %llu frames processed (%.3f, demo.min_processed_fraction %.3f); "
                  "%llu corrupt from the camera, %llu refused by the pipeline; last error: %s",
                  static_cast<unsigned long long>(frames_processed),
                  static_cast<unsigned long long>(frames_offered), processed_fraction,
                  demo.min_processed_fraction,
                  static_cast<unsigned long long>(capture_statistics.camera.corrupt),
                  static_cast<unsigned long long>(counters.decode_corrupt - resumed.decode_corrupt),
                  reason.ok() ? "none (the source gave no frame)" : reason.message());
    too_few = text;
  }
  extra.emplace_back("processed_fraction", std::to_string(processed_fraction));
  extra.emplace_back("too_few_frames", json_string(too_few));
  counters.wall_seconds = static_cast<double>(clock.now_us() - start_us) * 1e-6;
  std::vector<std::string> streamed;  // written during the run: in the manifest when present
  for (const char* name : {"frames.csv", "verifications.csv", "poses.csv", "checkpoint.lcv"}) {
    if (::access((arguments.out + "/" + name).c_str(), F_OK) == 0) {
      streamed.emplace_back(name);
    }
  }
  status =
      lcv::demo::write_outputs(arguments.out, pipeline, frames, counters, evaluation, streamed);
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: %s\n", status.message());
    return 3;
  }

  // Summary.
  const lcv::StageTimingTable& timing = pipeline.timing();
  std::printf("lcv_firmware_demo: %s, %u frames (%.0f m), K = %zu, setting %s, %s mode%s\n",
              counters.source.c_str(), pipeline.frame_count(),
              pipeline.frame_count() == 0 ? 0.0 : pipeline.travelled(pipeline.frame_count() - 1),
              config.sampler_options.pairs_per_frame,
              lcv::setting_name(config.sampler_options.setting), live ? "live" : "deterministic",
              stopped_by_signal ? ", stopped by a signal" : "");
  std::printf(
      "  stage               count     p50 ms   p99 ms   max ms  budget  overruns  allocs\n");
  for (std::size_t s = 0; s < timing.stage_count(); ++s) {
    std::printf("  %-18s %6llu %9.3f %8.3f %8.3f %7.1f %9llu %7llu\n", timing.name(s),
                static_cast<unsigned long long>(timing.count(s)),
                timing.quantile_us(s, 0.5) / 1000.0, timing.quantile_us(s, 0.99) / 1000.0,
                static_cast<double>(timing.max_us(s)) / 1000.0,
                static_cast<double>(timing.budget_us(s)) / 1000.0,
                static_cast<unsigned long long>(timing.overruns(s)),
                static_cast<unsigned long long>(timing.allocations(s)));
  }
  std::printf(
      "  deadline %.1f ms: %llu misses; allocations after init on the processing thread %lld: "
      "odometry (%s ORB) %llu, at most %llu per frame; elsewhere %lld; map thread %llu\n",
      counters.deadline_ms, static_cast<unsigned long long>(counters.deadline_misses),
      static_cast<long long>(counters.allocations_after_init),
      config.odometry.features.implementation == lcv::OrbImplementation::kOwn ? "own" : "OpenCV",
      static_cast<unsigned long long>(
          timing.allocations(static_cast<std::size_t>(lcv::PipelineStage::kOdometry))),
      static_cast<unsigned long long>(
          timing.max_allocations(static_cast<std::size_t>(lcv::PipelineStage::kOdometry))),
      static_cast<long long>(counters.allocations_outside_pipeline),
      static_cast<unsigned long long>(map_statistics.worker_allocations));
  const lcv::StageTimingTable& latency = pipeline.map_latency();
  std::printf(
      "  loops verified %llu, given to the map %zu (dropped, the map full: %llu), kept by the map "
      "%zu; online map: %llu solves, update latency p50 %.0f ms p99 %.0f ms; last solve %.1f ms\n",
      static_cast<unsigned long long>(pipeline.statistics().loops_verified),
      static_cast<std::size_t>(pipeline.statistics().loops),
      static_cast<unsigned long long>(pipeline.statistics().loops_dropped),
      pipeline.kept_loop_count(), static_cast<unsigned long long>(map_statistics.solves),
      latency.quantile_us(0, 0.5) / 1000.0, latency.quantile_us(0, 0.99) / 1000.0,
      counters.map_solve_ms);
  if (evaluation.has_ground_truth) {
    std::printf(
        "  loop precision %.3f recall %.3f; map loop precision %.3f; ATE (aligned) odometry "
        "%.2f m -> corrected %.2f m, online (as given out) %.2f m\n",
        evaluation.loop_precision, evaluation.loop_recall, evaluation.map_loop_precision,
        evaluation.ate_odometry_m, evaluation.ate_corrected_m, evaluation.online_ate_m);
    std::printf("  odometry drift (KITTI segments 100-800 m): %.2f %% and %.4f deg/m\n",
                evaluation.odometry_translation_error_pct,
                evaluation.odometry_rotation_error_deg_per_m);
  }
  std::printf(
      "  camera: %llu frames, %llu dropped by the driver, %llu by the mailbox, %llu corrupt, %llu "
      "timeouts; degraded frames %llu; checkpoints %llu; outputs in %s/\n",
      static_cast<unsigned long long>(counters.camera_frames),
      static_cast<unsigned long long>(counters.camera_dropped),
      static_cast<unsigned long long>(capture_statistics.mailbox.dropped_by_mailbox),
      static_cast<unsigned long long>(counters.camera_corrupt + counters.decode_corrupt),
      static_cast<unsigned long long>(counters.camera_timeouts),
      static_cast<unsigned long long>(ladder.degraded_frames),
      static_cast<unsigned long long>(checkpoints.written()), arguments.out.c_str());
  if (!exit_status.ok()) {
    std::fprintf(stderr, "lcv_firmware_demo: capture stopped: %s\n", exit_status.message());
    return 1;
  }
  if (!too_few.empty()) {
    std::fprintf(stderr, "lcv_firmware_demo: too few frames: %s\n", too_few.c_str());
    return 4;
  }
  return 0;
}

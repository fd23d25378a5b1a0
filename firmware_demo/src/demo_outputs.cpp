#include "demo_outputs.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "lcv/core/det_math.hpp"
#include "lcv/core/json_writer.hpp"
#include "lcv/evaluation/metrics.hpp"
#include "lcv/evaluation/svg_plot.hpp"
#include "lcv/port/durable_file.hpp"
#include "lcv/pose_graph/g2o_io.hpp"

namespace lcv::demo {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Ground truth of frame f in the odometry's start frame (frame 0 at the origin, heading 0).
SE2 truth_in_start_frame(const std::vector<FrameLog>& frames, std::size_t f) {
  const GroundTruthPose& t0 = frames[0].truth;
  const GroundTruthPose& t = frames[f].truth;
  return SE2(t0.x, t0.y, t0.yaw).inverse().compose(SE2(t.x, t.y, t.yaw));
}

bool all_have_truth(const std::vector<FrameLog>& frames) {
  return !frames.empty() &&
         std::all_of(frames.begin(), frames.end(), [](const FrameLog& f) { return f.truth.valid; });
}

double truth_distance(const std::vector<FrameLog>& frames, std::uint32_t a, std::uint32_t b) {
  return det::hypot(frames[a].truth.x - frames[b].truth.x, frames[a].truth.y - frames[b].truth.y);
}

// An output file built in memory and written by close() through port's write_file_atomically
// (temporary file, fsync, rename, folder fsync): an existing file is never left truncated, a
// failed run leaves the old one. Each closed file is listed in the run's manifest.
class File {
 public:
  File(const std::string& path, port::OutputManifest* manifest)
      : file_(path), manifest_(manifest) {}
  [[nodiscard]] std::FILE* get() const { return file_.get(); }
  [[nodiscard]] Status open_status() const { return file_.open_status(); }
  Status close() {
    LCV_RETURN_IF_ERROR(file_.commit());
    manifest_->add(file_);
    return Status();
  }

 private:
  port::OutputFile file_;
  port::OutputManifest* manifest_;
};

// KITTI pose line of a planar pose (x forward at the start, y left, yaw to the left) in KITTI's
// camera convention (x right, y down, z forward) with frame 0 = identity: position (-y, 0, x),
// optical axis (-sin yaw, 0, cos yaw). lcv::load_kitti_route reads it back as the same motion.
void write_kitti_line(std::FILE* file, const SE2& pose) {
  const det::SinCos sc = det::sin_cos(pose.angle());
  const double c = sc.cos;
  const double s = sc.sin;
  const double x = -pose.translation().y();
  const double z = pose.translation().x();
  std::fprintf(file, "%.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e %.9e\n", c, 0.0, -s, x,
               0.0, 1.0, 0.0, 0.0, s, 0.0, c, z);
}

// TUM line: timestamp (s) and the planar pose in a z-up frame (x forward at the start, y left).
void write_tum_line(std::FILE* file, std::uint64_t timestamp_us, const SE2& pose) {
  std::fprintf(file, "%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n",
               static_cast<double>(timestamp_us) * 1e-6, pose.translation().x(),
               pose.translation().y(), 0.0, 0.0, 0.0, det::sin(pose.angle() / 2.0),
               det::cos(pose.angle() / 2.0));
}

template <typename PoseOf>
Status write_trajectory(const std::string& directory, const std::string& stem,
                        const std::vector<FrameLog>& frames, port::OutputManifest* manifest,
                        PoseOf pose_of) {
  File kitti(directory + "/" + stem + "_kitti.txt", manifest);
  LCV_RETURN_IF_ERROR(kitti.open_status());
  File tum(directory + "/" + stem + "_tum.txt", manifest);
  LCV_RETURN_IF_ERROR(tum.open_status());
  std::fprintf(tum.get(), "# timestamp x y z qx qy qz qw (lcv %s, planar, z up)\n", stem.c_str());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const SE2 pose = pose_of(f);
    write_kitti_line(kitti.get(), pose);
    write_tum_line(tum.get(), frames[f].timestamp_us, pose);
  }
  LCV_RETURN_IF_ERROR(kitti.close());
  return tum.close();
}

Status write_plot(const SvgPlot& plot, const std::string& path, port::OutputManifest* manifest) {
  File file(path, manifest);
  LCV_RETURN_IF_ERROR(file.open_status());
  const std::string svg = plot.render();
  if (std::fwrite(svg.data(), 1, svg.size(), file.get()) != svg.size()) {
    return Status::error(StatusCode::kIoError, "%s: write failed: %s", path.c_str(),
                         std::strerror(errno));
  }
  return file.close();
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  return values[std::min(values.size() - 1, rank > 0 ? rank - 1 : 0)];
}

}  // namespace

Evaluation evaluate(const Pipeline& pipeline, const std::vector<FrameLog>& frames,
                    const std::vector<VerificationLog>& verifications, double loop_distance_m) {
  Evaluation evaluation;
  const std::size_t n = std::min<std::size_t>(frames.size(), pipeline.frame_count());
  if (n == 0 || !all_have_truth(frames)) {
    return evaluation;
  }
  evaluation.has_ground_truth = true;
  const double minimum_travel = pipeline.config().sampler_options.minimum_travel_m;
  // Ground-truth travelled distance.
  std::vector<double> travel(n, 0.0);
  for (std::size_t f = 1; f < n; ++f) {
    travel[f] = travel[f - 1] + truth_distance(frames, static_cast<std::uint32_t>(f),
                                               static_cast<std::uint32_t>(f - 1));
  }
  const auto is_loop = [&](std::uint32_t a, std::uint32_t b) {
    return a < n && b < n && truth_distance(frames, a, b) < loop_distance_m;
  };
  // Frames with a partner: an earlier frame within loop_distance_m, at least minimum_travel
  // travelled before.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < i && travel[i] - travel[j] >= minimum_travel; ++j) {
      if (is_loop(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j))) {
        ++evaluation.frames_with_partner;
        break;
      }
    }
  }
  std::vector<VerifiedPair> pairs;
  pairs.reserve(verifications.size());
  for (const VerificationLog& v : verifications) {
    pairs.push_back(VerifiedPair{v.query, v.match, v.inliers, is_loop(v.query, v.match)});
  }
  const PrecisionRecallSummary summary = precision_recall(pairs, evaluation.frames_with_partner, 8);
  const PrecisionRecallPoint* at = summary.at(pipeline.config().sampler_options.inlier_threshold);
  if (at != nullptr) {
    evaluation.loop_precision = at->precision;
    evaluation.loop_recall = at->recall;
    evaluation.loops_correct = at->correct;
  }
  evaluation.recall_at_precision_1 = summary.recall_at_precision_1;
  evaluation.auc = summary.auc;
  for (const PrecisionRecallPoint& point : summary.curve) {
    if (point.threshold > 16) {
      break;
    }
    evaluation.curve.emplace_back(point.recall, point.precision);
    evaluation.curve_thresholds.push_back(point.threshold);
  }
  // The map's loops after robust weighting.
  std::size_t kept = 0;
  for (std::size_t l = 0; l < pipeline.loop_count(); ++l) {
    if (pipeline.loop_kept(l)) {
      ++kept;
      const LoopRecord& loop = pipeline.loop(l);
      evaluation.map_loops_correct += is_loop(loop.query, loop.match) ? 1U : 0U;
    }
  }
  evaluation.map_loop_precision =
      kept > 0 ? static_cast<double>(evaluation.map_loops_correct) / static_cast<double>(kept)
               : 1.0;
  // ATE (J. Sturm et al., "A benchmark for the evaluation of RGB-D SLAM systems", IROS 2012,
  // section VI-A; evo's `evo_ape --align`): RMS position error after the rigid motion that best
  // aligns the estimate with the ground truth (Horn's closed form, planar). Also without it: the
  // error against the ground truth seen from its first pose, where the odometry starts.
  std::vector<SE2> truth_poses(n), odometry_poses(n);
  std::vector<Eigen::Vector2d> truth(n), odometry(n), corrected(n);
  for (std::size_t f = 0; f < n; ++f) {
    const auto frame = static_cast<std::uint32_t>(f);
    truth_poses[f] = truth_in_start_frame(frames, f);
    odometry_poses[f] = pipeline.odometry_pose(frame);
    truth[f] = truth_poses[f].translation();
    odometry[f] = odometry_poses[f].translation();
    corrected[f] = pipeline.corrected_pose(frame).translation();
  }
  evaluation.ate_odometry_m = trajectory_rms_error(truth, odometry, true);
  evaluation.ate_corrected_m = trajectory_rms_error(truth, corrected, true);
  std::vector<Eigen::Vector2d> online(n);
  for (std::size_t f = 0; f < n; ++f) {
    online[f] = frames[f].online_pose.translation();
  }
  evaluation.online_ate_m = trajectory_rms_error(truth, online, true);
  evaluation.ate_odometry_unaligned_m = trajectory_rms_error(truth, odometry, false);
  evaluation.ate_corrected_unaligned_m = trajectory_rms_error(truth, corrected, false);
  const OdometryDrift drift = odometry_drift(truth_poses, odometry_poses);
  evaluation.odometry_translation_error_pct = drift.translation_percent;
  evaluation.odometry_rotation_error_deg_per_m = drift.rotation_deg_per_m;
  return evaluation;
}

Status write_outputs(const std::string& directory, const Pipeline& pipeline,
                     const std::vector<FrameLog>& frames, const RunCounters& counters,
                     const Evaluation& evaluation, const std::vector<std::string>& other_files) {
  if (::mkdir(directory.c_str(), 0755) != 0 && errno != EEXIST) {
    return Status::error(StatusCode::kIoError, "%s: cannot create the folder: %s",
                         directory.c_str(), std::strerror(errno));
  }
  port::OutputManifest manifest(directory);
  LCV_RETURN_IF_ERROR(manifest.begin());  // normally done at start-up already: idempotent
  port::OutputManifest* const m = &manifest;
  const std::size_t n = std::min<std::size_t>(frames.size(), pipeline.frame_count());
  const std::vector<FrameLog> logged(frames.begin(),
                                     frames.begin() + static_cast<std::ptrdiff_t>(n));
  // Trajectories.
  LCV_RETURN_IF_ERROR(write_trajectory(directory, "trajectory", logged, m, [&](std::size_t f) {
    return pipeline.corrected_pose(static_cast<std::uint32_t>(f));
  }));
  LCV_RETURN_IF_ERROR(write_trajectory(directory, "odometry", logged, m, [&](std::size_t f) {
    return pipeline.odometry_pose(static_cast<std::uint32_t>(f));
  }));
  LCV_RETURN_IF_ERROR(write_trajectory(directory, "online", logged, m,
                                       [&](std::size_t f) { return logged[f].online_pose; }));
  if (evaluation.has_ground_truth) {
    LCV_RETURN_IF_ERROR(write_trajectory(directory, "groundtruth", logged, m, [&](std::size_t f) {
      return truth_in_start_frame(logged, f);
    }));
  }
  // The final pose graph.
  {
    File g2o(directory + "/map.g2o", m);
    LCV_RETURN_IF_ERROR(g2o.open_status());
    LCV_RETURN_IF_ERROR(write_g2o_to(g2o.get(), "map.g2o", pipeline.map().graph()));
    LCV_RETURN_IF_ERROR(g2o.close());
  }
  // Loops.
  {
    File csv(directory + "/loops.csv", m);
    LCV_RETURN_IF_ERROR(csv.open_status());
    std::fprintf(csv.get(),
                 "query,match,inliers,verified_at_frame,pose_inliers,pose_x,pose_y,pose_yaw,in_map,"
                 "kept_by_map,correct,"
                 "true_distance_m\n");
    for (std::size_t l = 0; l < pipeline.loop_count(); ++l) {
      const LoopRecord& loop = pipeline.loop(l);
      std::fprintf(csv.get(), "%u,%u,%u,%u,%u,", loop.query, loop.match, loop.inliers, loop.frame,
                   loop.pose_inliers);
      if (loop.has_pose) {
        std::fprintf(csv.get(), "%.3f,%.3f,%.4f,", loop.match_in_query.translation().x(),
                     loop.match_in_query.translation().y(), loop.match_in_query.angle());
      } else {
        std::fprintf(csv.get(), ",,,");
      }
      std::fprintf(csv.get(), "%d,%d,", pipeline.loop_in_map(l) ? 1 : 0,
                   pipeline.loop_kept(l) ? 1 : 0);
      if (evaluation.has_ground_truth && loop.query < n && loop.match < n) {
        const double d = truth_distance(logged, loop.query, loop.match);
        std::fprintf(csv.get(), "%d,%.3f\n", d < 10.0 ? 1 : 0, d);
      } else {
        std::fprintf(csv.get(), ",\n");
      }
    }
    LCV_RETURN_IF_ERROR(csv.close());
  }
  // Plots.
  {
    SvgPlot plot("lcv_firmware_demo: trajectory and verified loops", "x (m)", "y (m)");
    plot.set_equal_aspect(true);
    std::vector<double> x, y;
    const auto add = [&](const std::string& name, const std::string& colour, auto pose_of) {
      x.clear();
      y.clear();
      for (std::size_t f = 0; f < n; ++f) {
        const SE2 p = pose_of(f);
        x.push_back(p.translation().x());
        y.push_back(p.translation().y());
      }
      plot.add_line(name, x, y, colour);
    };
    if (evaluation.has_ground_truth) {
      add("ground truth", "#000000",
          [&](std::size_t f) { return truth_in_start_frame(logged, f); });
    }
    add("odometry", "#e08000",
        [&](std::size_t f) { return pipeline.odometry_pose(static_cast<std::uint32_t>(f)); });
    add("corrected", "#1060d0",
        [&](std::size_t f) { return pipeline.corrected_pose(static_cast<std::uint32_t>(f)); });
    std::vector<double> kx0, ky0, kx1, ky1, rx0, ry0, rx1, ry1;
    for (std::size_t l = 0; l < pipeline.loop_count(); ++l) {
      if (!pipeline.loop_in_map(l)) {
        continue;
      }
      const LoopRecord& loop = pipeline.loop(l);
      const SE2 a = pipeline.corrected_pose(loop.query);
      const SE2 b = pipeline.corrected_pose(loop.match);
      const bool kept = pipeline.loop_kept(l);
      (kept ? kx0 : rx0).push_back(a.translation().x());
      (kept ? ky0 : ry0).push_back(a.translation().y());
      (kept ? kx1 : rx1).push_back(b.translation().x());
      (kept ? ky1 : ry1).push_back(b.translation().y());
    }
    plot.add_segments("loops kept by the map", kx0, ky0, kx1, ky1, "#20a040");
    plot.add_segments("loops rejected (robust kernel)", rx0, ry0, rx1, ry1, "#d02020");
    LCV_RETURN_IF_ERROR(write_plot(plot, directory + "/trajectory.svg", m));
  }
  if (evaluation.has_ground_truth && !evaluation.curve.empty()) {
    SvgPlot plot("verified pairs: precision-recall over TH = 8..16", "recall", "precision");
    std::vector<double> r, p;
    for (const auto& point : evaluation.curve) {
      r.push_back(point.first);
      p.push_back(point.second);
    }
    plot.set_range(0.0, 1.0, 0.0, 1.05);
    plot.add_line("verifier + guided sampling", r, p, "#1060d0");
    plot.add_points("TH", r, p, "#1060d0", 3.0);
    LCV_RETURN_IF_ERROR(write_plot(plot, directory + "/precision_recall.svg", m));
  }
  // report.json.
  File json(directory + "/report.json", m);
  LCV_RETURN_IF_ERROR(json.open_status());
  std::FILE* out = json.get();
  std::vector<double> frame_ms;
  frame_ms.reserve(n);
  for (std::size_t f = 0; f < n; ++f) {
    frame_ms.push_back(logged[f].frame_ms);
  }
  const PipelineConfig& config = pipeline.config();
  const StageTimingTable& timing = pipeline.timing();
  // Every string escaped, every non-finite number null and counted (lcv/core/json_writer.hpp).
  JsonWriter w(out);
  w.begin_object();
  w.key("source");
  w.string(counters.source);
  w.member_unsigned("frames", n);
  w.member_unsigned("image_width", pipeline.camera().width);
  w.member_unsigned("image_height", pipeline.camera().height);
  w.member_unsigned("pairs_per_frame", config.sampler_options.pairs_per_frame);
  w.key("setting");
  w.string(setting_name(config.sampler_options.setting));
  w.member_real("frame_ms_p50", percentile(frame_ms, 0.5), 3);
  w.member_real("frame_ms_p99", percentile(frame_ms, 0.99), 3);
  w.member_real("frame_ms_max",
                frame_ms.empty() ? 0.0 : *std::max_element(frame_ms.begin(), frame_ms.end()), 3);
  w.key("stages");
  w.begin_object();
  for (std::size_t s = 0; s < timing.stage_count(); ++s) {
    w.key(timing.name(s));
    w.begin_object();
    w.member_unsigned("count", timing.count(s));
    w.member_real("p50", timing.quantile_us(s, 0.5) / 1000.0, 3);
    w.member_real("p99", timing.quantile_us(s, 0.99) / 1000.0, 3);
    w.member_real("max", static_cast<double>(timing.max_us(s)) / 1000.0, 3);
    w.member_real("mean",
                  timing.count(s) > 0 ? static_cast<double>(timing.total_us(s)) / 1000.0 /
                                            static_cast<double>(timing.count(s))
                                      : 0.0,
                  3);
    w.member_real("budget_ms", static_cast<double>(timing.budget_us(s)) / 1000.0, 3);
    w.member_unsigned("overruns", timing.overruns(s));
    w.member_unsigned("allocations", timing.allocations(s));
    w.member_unsigned("max_allocations_per_frame", timing.max_allocations(s));
    w.end_object();
  }
  w.end_object();
  w.member_real("deadline_ms", counters.deadline_ms, 3);
  w.member_unsigned("deadline_misses", counters.deadline_misses);
  // Not counted (-1) is null in JSON, never a 0 that would read as "allocation-free".
  w.member_count_or_null("allocations_after_init",
                         static_cast<std::int64_t>(counters.allocations_after_init));
  w.key("allocations_by_stage");
  w.begin_object();
  for (std::size_t s = 0; s < timing.stage_count(); ++s) {
    if (timing.allocations(s) > 0 && std::strcmp(timing.name(s), "frame") != 0) {
      w.member_unsigned(timing.name(s), timing.allocations(s));
    }
  }
  w.member_unsigned("progress_line", counters.progress_allocations);
  w.member_count_or_null("outside_pipeline",
                         static_cast<std::int64_t>(counters.allocations_outside_pipeline));
  w.end_object();
  const PipelineStatistics& statistics = pipeline.statistics();
  w.member_unsigned("verifications", pipeline.sampler().statistics().verifications);
  w.member_unsigned("loops_verified", statistics.loops_verified);
  w.member_unsigned("loops_to_map", statistics.loops);
  w.member_unsigned("loops_dropped_map_full", statistics.loops_dropped);
  w.member_unsigned("loops_kept_out_by_budget", statistics.loops_kept_out);
  w.member_unsigned("map_loops", pipeline.kept_loop_count());
  if (evaluation.has_ground_truth) {
    w.member_real("loop_precision", evaluation.loop_precision, 4);
    w.member_real("loop_recall", evaluation.loop_recall, 4);
    w.member_real("map_loop_precision", evaluation.map_loop_precision, 4);
    w.member_real("ate_odometry_m", evaluation.ate_odometry_m, 3);
    w.member_real("ate_corrected_m", evaluation.ate_corrected_m, 3);
    w.member_real("online_ate_m", evaluation.online_ate_m, 3);
    w.member_real("ate_odometry_unaligned_m", evaluation.ate_odometry_unaligned_m, 3);
    w.member_real("ate_corrected_unaligned_m", evaluation.ate_corrected_unaligned_m, 3);
    w.member_real("odometry_translation_error_pct", evaluation.odometry_translation_error_pct, 3);
    w.member_real("odometry_rotation_error_deg_per_m", evaluation.odometry_rotation_error_deg_per_m,
                  5);
    w.member_unsigned("frames_with_loop_partner", evaluation.frames_with_partner);
    w.member_real("recall_at_precision_1", evaluation.recall_at_precision_1, 4);
    w.member_real("auc", evaluation.auc, 4);
  }
  w.member_unsigned("hypotheses", pipeline.sampler().hypothesis_count());
  w.member_real("travelled_m", n > 0 ? pipeline.travelled(static_cast<std::uint32_t>(n - 1)) : 0.0,
                1);
  w.member_unsigned("odometry_failures", statistics.odometry_failures);
  w.member_unsigned("corrupt_frames", counters.decode_corrupt + counters.camera_corrupt);
  w.key("camera");
  w.begin_object();
  w.member_unsigned("frames", counters.camera_frames);
  w.member_unsigned("dropped", counters.camera_dropped);
  w.member_unsigned("corrupt", counters.camera_corrupt);
  w.member_unsigned("timeouts", counters.camera_timeouts);
  w.end_object();
  w.member_unsigned("constraints_overwritten",
                    pipeline.sampler().constraints().overwritten_count());
  w.member_unsigned("frame_store_overwritten", statistics.frame_store_overwritten);
  const Pipeline::MemoryUse memory = pipeline.memory_use();
  w.key("memory_bytes");
  w.begin_object();
  w.member_unsigned("images", memory.images);
  w.member_unsigned("rectification", memory.rectification);
  w.member_unsigned("frame_store", memory.frame_store);
  w.member_unsigned("vocabulary", memory.vocabulary);
  w.member_unsigned("database", memory.database);
  w.member_unsigned("sampler", memory.sampler);
  w.member_unsigned("trajectory_and_loops", memory.trajectory_and_loops);
  w.member_unsigned("total", memory.total());
  w.end_object();
  w.key("rss_kb");
  w.begin_object();
  w.member_unsigned("after_setup", counters.rss_after_setup_kb);
  w.member_unsigned("after_loop", counters.rss_after_loop_kb);
  w.member_unsigned("peak", counters.rss_peak_kb);
  w.end_object();
  w.member_real("map_solve_ms", counters.map_solve_ms, 3);
  w.key("map_iterations");
  w.integer(counters.map_iterations);
  const StageTimingTable& latency = pipeline.map_latency();
  w.member_real("map_update_latency_ms_p50", latency.quantile_us(0, 0.5) / 1000.0, 3);
  w.member_real("map_update_latency_ms_p99", latency.quantile_us(0, 0.99) / 1000.0, 3);
  w.member_real("map_update_latency_ms_max", static_cast<double>(latency.max_us(0)) / 1000.0, 3);
  w.member_unsigned("map_updates_timed", latency.count(0));
  for (const auto& member : counters.extra) {
    w.key(member.first.c_str());
    w.raw(member.second.c_str());
  }
  w.member_real("setup_s", counters.setup_seconds, 3);
  w.member_real("wall_s", counters.wall_seconds, 3);
  // Counted last, so that it includes every number above.
  w.member_unsigned("non_finite_numbers", w.non_finite_count());
  w.end_object();
  w.finish();
  LCV_RETURN_IF_ERROR(json.close());
  // The files written during the run (streamed logs, checkpoint), then the manifest, last.
  for (const std::string& name : other_files) {
    LCV_RETURN_IF_ERROR(manifest.add_existing(name));
  }
  return manifest.commit();
}

}  // namespace lcv::demo

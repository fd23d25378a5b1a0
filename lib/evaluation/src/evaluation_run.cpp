#include "lcv/evaluation/evaluation_run.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <utility>

#include "lcv/core/json_writer.hpp"
#include "lcv/guided_sampling/pose_graph_cycle_solver.hpp"
#include "lcv/map/main_map.hpp"

namespace lcv {

namespace {

// Fig. T's bin bounds (m): the hypothesis error from 0 to 5, 10, 20, 50, 100, 200 and beyond.
constexpr std::array<double, kFigureTBins + 1> kFigureTBounds = {0, 5, 10, 20, 50, 100, 200, 1e18};
// The paper's minimum threshold: the curve starts at TH = 8 and the headline figures are at it.
constexpr std::uint32_t kPaperThreshold = 8;

// Nearest rank of microsecond counts (exact in a double), through metrics.hpp's.
double percentile(const std::vector<std::uint64_t>& values, double p) {
  return percentile_nearest_rank(std::vector<double>(values.begin(), values.end()), p);
}

double maximum(const std::vector<std::uint64_t>& values, std::size_t count) {
  std::uint64_t best = 0;
  for (std::size_t i = 0; i < std::min(count, values.size()); ++i) {
    best = std::max(best, values[i]);
  }
  return static_cast<double>(best);
}

// A stream whose first failed write is remembered with its errno, so that a writer fails loudly
// (the file and the operation named) rather than leaving a short file behind.
class CheckedOutput {
 public:
  CheckedOutput(std::FILE* out, const char* path) noexcept : out_(out), path_(path) {}

#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  void
  print(const char* format, ...) noexcept {
    if (out_ == nullptr || error_ != 0) {
      return;
    }
    std::va_list arguments;
    va_start(arguments, format);
    const int written = std::vfprintf(out_, format, arguments);
    va_end(arguments);
    if (written < 0) {
      error_ = errno != 0 ? errno : EIO;
    }
  }

  void write(const std::string& text) noexcept {
    if (out_ != nullptr && error_ == 0 &&
        std::fwrite(text.data(), 1, text.size(), out_) != text.size()) {
      error_ = errno != 0 ? errno : EIO;
    }
  }

  /// Ok, or the first failure (no stream, a failed write, the stream's error flag, a failed
  /// flush) naming the file.
  [[nodiscard]] Status status() const noexcept {
    if (out_ == nullptr) {
      return Status::error(StatusCode::kIoError, "%s: cannot write: the file is not open", path_);
    }
    int error = error_;
    if (error == 0 && std::fflush(out_) != 0) {
      error = errno != 0 ? errno : EIO;
    }
    if (error == 0 && std::ferror(out_) != 0) {
      error = EIO;
    }
    if (error != 0) {
      return Status::error(StatusCode::kIoError, "%s: writing failed: %s", path_,
                           std::strerror(error));
    }
    return Status();
  }

 private:
  std::FILE* out_;
  const char* path_;
  int error_ = 0;
};

Status write_svg(const SvgPlot& plot, int width, int height, std::FILE* out, const char* path) {
  CheckedOutput output(out, path);
  output.write(plot.render(width, height));
  return output.status();
}

Status write_pr_curve_csv(const EvaluationReport& report, std::FILE* out, const char* path) {
  CheckedOutput csv(out, path);
  csv.print("threshold,precision,recall,matched,correct\n");
  for (const PrecisionRecallPoint& p : report.summary.curve) {
    csv.print("%u,%.6f,%.6f,%llu,%llu\n", p.threshold, p.precision, p.recall,
              static_cast<unsigned long long>(p.matched),
              static_cast<unsigned long long>(p.correct));
  }
  return csv.status();
}

Status write_pr_curve_svg(const EvaluationReport& report, std::FILE* out, const char* path) {
  SvgPlot plot("precision-recall, " + report.setting_label, "recall", "precision");
  std::vector<double> recall, precision;
  for (const PrecisionRecallPoint& p : report.summary.curve) {
    recall.push_back(p.recall);
    precision.push_back(p.precision);
  }
  plot.add_line(report.setting_label, recall, precision, "#1f77b4", 2.0);
  plot.set_range(0, 1, 0, 1.02);
  return write_svg(plot, 720, 540, out, path);
}

// Ground truth, odometry, the corrected trajectory, verified correct / wrong loops on the truth.
Status write_trajectory_svg(const EvaluationReport& report, std::FILE* out, const char* path) {
  SvgPlot plot("trajectory (" + report.route_name + ")", "x (m)", "y (m)");
  std::vector<double> gx, gy, ox, oy, cx, cy, lx0, ly0, lx1, ly1, fx0, fy0, fx1, fy1;
  for (std::uint32_t f = 0; f < report.frames; ++f) {
    gx.push_back(report.truth[f].x());
    gy.push_back(report.truth[f].y());
    ox.push_back(report.odometry[f].x());
    oy.push_back(report.odometry[f].y());
    cx.push_back(report.corrected[f].x());
    cy.push_back(report.corrected[f].y());
  }
  for (const EvaluationVerification& v : report.verifications) {
    if (v.pair.inliers < report.inlier_threshold) {
      continue;
    }
    const SE2& a = report.truth[v.pair.query];
    const SE2& b = report.truth[v.pair.match];
    (v.pair.correct ? lx0 : fx0).push_back(a.x());
    (v.pair.correct ? ly0 : fy0).push_back(a.y());
    (v.pair.correct ? lx1 : fx1).push_back(b.x());
    (v.pair.correct ? ly1 : fy1).push_back(b.y());
  }
  plot.add_line("ground truth", gx, gy, "#333333", 1.2);
  plot.add_line("odometry", ox, oy, "#d62728", 1.0);
  plot.add_line("corrected (main map)", cx, cy, "#1f77b4", 1.2);
  plot.add_segments("verified loops (correct)", lx0, ly0, lx1, ly1, "#2ca02c");
  plot.add_segments("verified loops (wrong)", fx0, fy0, fx1, fy1, "#ff7f0e");
  plot.set_equal_aspect(true);
  return write_svg(plot, 900, 700, out, path);
}

// (b) times sampled per hypothesis, by creation order.
Status write_hypothesis_samples_csv(const EvaluationReport& report, std::FILE* out,
                                    const char* path) {
  CheckedOutput csv(out, path);
  csv.print("created_frame,times_sampled\n");
  for (const auto& entry : report.hypothesis_samples) {
    csv.print("%u,%u\n", entry.first, entry.second);
  }
  return csv.status();
}

Status write_hypothesis_samples_svg(const EvaluationReport& report, std::FILE* out,
                                    const char* path) {
  std::vector<double> created, sampled;
  for (const auto& entry : report.hypothesis_samples) {
    created.push_back(entry.first);
    sampled.push_back(entry.second);
  }
  SvgPlot plot("(b) times each hypothesis was sampled", "hypothesis created at frame",
               "times sampled");
  plot.add_points(report.setting_label, created, sampled, "#9467bd", 2.0);
  return write_svg(plot, 720, 540, out, path);
}

// (c) matched / verified and (d) correct / verified of window w.
double window_ratio(const std::vector<double>& numerator, const std::vector<double>& verified,
                    std::size_t w) {
  return verified[w] > 0 ? numerator[w] / verified[w] : 0;
}

Status write_window_ratios_csv(const EvaluationReport& report, std::FILE* out, const char* path) {
  CheckedOutput csv(out, path);
  csv.print("window_start_frame,verified,matched_ratio,correct_ratio");
  for (std::size_t r = 0; r < kWindowRules; ++r) {
    const char* name = window_rule_name(r);
    csv.print(",%s_verified,%s_matched_ratio,%s_correct_ratio", name, name, name);
  }
  csv.print("\n");
  for (std::size_t w = 0; w < report.window_verified.size(); ++w) {
    csv.print("%zu,%.0f,%.6f,%.6f", w * report.window_frames, report.window_verified[w],
              window_ratio(report.window_matched, report.window_verified, w),
              window_ratio(report.window_correct, report.window_verified, w));
    for (std::size_t r = 0; r < kWindowRules; ++r) {
      const std::vector<double>& verified = report.rule_window_verified[r];
      csv.print(",%.0f,%.6f,%.6f", verified[w],
                window_ratio(report.rule_window_matched[r], verified, w),
                window_ratio(report.rule_window_correct[r], verified, w));
    }
    csv.print("\n");
  }
  return csv.status();
}

// Fig. P(c) (correct_only false) or (d): one line per rule that chose at least
// kWindowMinimumDraws pairs of a window (its ratio is plotted at the windows where it did), and
// every draw together.
constexpr double kWindowMinimumDraws = 5;

Status write_window_svg(const EvaluationReport& report, bool correct_only, std::FILE* out,
                        const char* path) {
  static const char* const kRuleColours[kWindowRules] = {"#7f7f7f", "#ff7f0e", "#d62728"};
  SvgPlot plot(correct_only ? "(d) matched and correct / verified, per rule and window"
                            : "(c) matched / verified, per rule and window",
               "window start frame (W = " + std::to_string(report.window_frames) + " frames)",
               "ratio");
  auto add = [&](const std::string& name, const std::vector<double>& verified,
                 const std::vector<double>& numerator, const char* colour, double width) {
    std::vector<double> wx, wy;
    for (std::size_t w = 0; w < verified.size(); ++w) {
      if (verified[w] >= kWindowMinimumDraws) {
        wx.push_back(static_cast<double>(w * report.window_frames));
        wy.push_back(numerator[w] / verified[w]);
      }
    }
    if (!wx.empty()) {
      plot.add_line(name, wx, wy, colour, width);
    }
  };
  for (std::size_t r = 0; r < kWindowRules; ++r) {
    add(window_rule_name(r), report.rule_window_verified[r],
        correct_only ? report.rule_window_correct[r] : report.rule_window_matched[r],
        kRuleColours[r], 2.0);
  }
  add("all draws", report.window_verified,
      correct_only ? report.window_correct : report.window_matched, "#1f77b4", 1.2);
  plot.set_range(0, static_cast<double>(report.frames), 0, 1.0);
  return write_svg(plot, 720, 540, out, path);
}

Status write_window_matched_svg(const EvaluationReport& report, std::FILE* out, const char* path) {
  return write_window_svg(report, false, out, path);
}

Status write_window_correct_svg(const EvaluationReport& report, std::FILE* out, const char* path) {
  return write_window_svg(report, true, out, path);
}

double uniform_ratio(const EvaluationReport& report) {
  return report.uniform_draws > 0 ? report.uniform_success / report.uniform_draws : 0.0;
}

double figure_t_ratio(const EvaluationReport& report, std::size_t b) {
  return report.figure_t_draws[b] > 0 ? report.figure_t_success[b] / report.figure_t_draws[b] : 0.0;
}

Status write_figure_t_csv(const EvaluationReport& report, std::FILE* out, const char* path) {
  CheckedOutput csv(out, path);
  csv.print(
      "hypothesis_error_min_m,hypothesis_error_max_m,ts_draws,ts_success_ratio,"
      "uniform_success_ratio,all_success_ratio\n");
  const double all = report.all_draws > 0 ? report.all_success / report.all_draws : 0.0;
  for (std::size_t b = 0; b < kFigureTBins; ++b) {
    csv.print("%.0f,%.0f,%.0f,%.6f,%.6f,%.6f\n", report.figure_t_bounds[b],
              b + 1 < kFigureTBins ? report.figure_t_bounds[b + 1] : -1.0, report.figure_t_draws[b],
              figure_t_ratio(report, b), uniform_ratio(report), all);
  }
  return csv.status();
}

Status write_figure_t_svg(const EvaluationReport& report, std::FILE* out, const char* path) {
  std::vector<double> tx, ty, ux, uy;
  for (std::size_t b = 0; b < kFigureTBins; ++b) {
    if (report.figure_t_draws[b] > 0) {
      // The last, open bin is drawn at 300 m.
      const double centre = b + 1 < kFigureTBins
                                ? 0.5 * (report.figure_t_bounds[b] + report.figure_t_bounds[b + 1])
                                : 300;
      tx.push_back(centre);
      ty.push_back(figure_t_ratio(report, b));
      ux.push_back(centre);
      uy.push_back(uniform_ratio(report));
    }
  }
  SvgPlot plot("Fig. T: success ratio, TS-guided vs this run's uniform draws",
               "hypothesis trajectory error (m; the open last bin at 300)", "success ratio");
  plot.add_line("TS guided", tx, ty, "#d62728", 2.0);
  plot.add_line("uniform draws", ux, uy, "#7f7f7f", 1.5);
  return write_svg(plot, 720, 540, out, path);
}

// Appends one printf-formatted "key value" line to the digest text.
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void field(std::string* text, const char* format, ...) {
  char line[512];
  std::va_list arguments;
  va_start(arguments, format);
  std::vsnprintf(line, sizeof line, format, arguments);
  va_end(arguments);
  *text += line;
  *text += '\n';
}

// EvaluationVerification::hypothesis_error_m of the hypothesis in `slot` (built, its frames
// driven: their odometry is in report.odometry).
double hypothesis_trajectory_error(const HypothesisPool& pool, std::uint32_t slot,
                                   const Route& route, const EvaluationReport& report) {
  const Hypothesis& h = pool.at(slot);
  const SE2& odometry_m = report.odometry[h.match];
  const Eigen::Vector2d origin = pool.map_position(slot, h.match, odometry_m.translation());
  const Eigen::Rotation2Dd to_odometry_m(-odometry_m.angle());
  const SE2 truth_m_inverse = route.poses[h.match].inverse();
  double sum = 0.0;
  const std::size_t nodes = pool.cycle_nodes();
  for (std::size_t k = 0; k < nodes; ++k) {
    const std::uint32_t n = pool.node_frame(h.query, h.match, k);
    const Eigen::Vector2d reconstructed =
        to_odometry_m * (pool.map_position(slot, n, report.odometry[n].translation()) - origin);
    const Eigen::Vector2d truth = truth_m_inverse.compose(route.poses[n]).translation();
    sum += (reconstructed - truth).squaredNorm();
  }
  return nodes > 0 ? std::sqrt(sum / static_cast<double>(nodes)) : 0.0;
}

// Fills the figures computed after the run from the verifications.
void evaluate(EvaluationReport* report) {
  const std::uint32_t frames = report->frames;
  std::vector<VerifiedPair> pairs;
  pairs.reserve(report->verifications.size());
  for (const EvaluationVerification& v : report->verifications) {
    pairs.push_back(v.pair);
  }
  report->summary = precision_recall(pairs, report->frames_with_partner, kPaperThreshold);
  const PrecisionRecallPoint* at_threshold = report->summary.at(report->inlier_threshold);
  report->precision = at_threshold != nullptr ? at_threshold->precision : 1.0;
  report->recall = at_threshold != nullptr ? at_threshold->recall : 0.0;
  const PrecisionRecallPoint* at_th8 = report->summary.at(kPaperThreshold);
  report->precision_at_th8 = at_th8 != nullptr ? at_th8->precision : 1.0;
  report->recall_at_th8 = at_th8 != nullptr ? at_th8->recall : 0.0;
  const GuidedSamplerStatistics& statistics = report->statistics;
  report->exhaustive_ratio = report->exhaustive_verifications > 0
                                 ? static_cast<double>(statistics.verifications) /
                                       static_cast<double>(report->exhaustive_verifications)
                                 : 0.0;
  report->ts_fallback_rate = statistics.trajectory_draws > 0
                                 ? static_cast<double>(statistics.trajectory_fallbacks) /
                                       static_cast<double>(statistics.trajectory_draws)
                                 : 0.0;
  // Figures (c), (d): per time window, matched / verified and correct / verified.
  report->window_frames = std::max<std::uint32_t>(1, (frames + 19) / 20);  // 20 windows at most
  const std::size_t windows = (frames + report->window_frames - 1) / report->window_frames;
  report->window_verified.assign(windows, 0);
  report->window_matched.assign(windows, 0);
  report->window_correct.assign(windows, 0);
  for (std::size_t r = 0; r < kWindowRules; ++r) {
    report->rule_window_verified[r].assign(windows, 0);
    report->rule_window_matched[r].assign(windows, 0);
    report->rule_window_correct[r].assign(windows, 0);
  }
  for (const EvaluationVerification& v : report->verifications) {
    const std::size_t w = v.step_frame / report->window_frames;
    const std::size_t r = window_rule_index(v.rule);
    const bool matched = v.pair.inliers >= report->inlier_threshold;
    const double correct = matched && v.pair.correct ? 1 : 0;
    report->window_verified[w] += 1;
    report->window_matched[w] += matched ? 1 : 0;
    report->window_correct[w] += correct;
    if (r < kWindowRules) {
      report->rule_window_verified[r][w] += 1;
      report->rule_window_matched[r][w] += matched ? 1 : 0;
      report->rule_window_correct[r][w] += correct;
    }
    report->all_draws += 1;
    report->all_success += correct;
  }
  // Fig. T: success (a correct loop verified) of TS-guided draws by the guiding hypothesis'
  // error, against uniform draws.
  report->figure_t_bounds = kFigureTBounds;
  for (const EvaluationVerification& v : report->verifications) {
    const bool success = v.pair.correct && v.pair.inliers >= report->inlier_threshold;
    if (v.rule == DrawRule::kTrajectory) {
      for (std::size_t b = 0; b < kFigureTBins; ++b) {
        if (v.hypothesis_error_m >= kFigureTBounds[b] &&
            v.hypothesis_error_m < kFigureTBounds[b + 1]) {
          report->figure_t_draws[b] += 1;
          report->figure_t_success[b] += success ? 1 : 0;
        }
      }
    } else if (v.rule == DrawRule::kUniform || v.rule == DrawRule::kFallbackUniform) {
      report->uniform_draws += 1;
      report->uniform_success += success ? 1 : 0;
    }
  }
}

}  // namespace

std::size_t window_rule_index(DrawRule rule) noexcept {
  switch (rule) {
    case DrawRule::kUniform:
    case DrawRule::kFallbackUniform:
      return 0;
    case DrawRule::kNeighbour:
      return 1;
    case DrawRule::kTrajectory:
      return 2;
    case DrawRule::kNewestFirst:
    case DrawRule::kExhaustive:
      break;
  }
  return kWindowRules;
}

const char* window_rule_name(std::size_t index) noexcept {
  static const char* const kNames[kWindowRules] = {"uniform", "NS", "TS"};
  return index < kWindowRules ? kNames[index] : "other";
}

void EvaluationOptions::set_seed(std::uint64_t seed) noexcept {
  sampler.values.seed = seed;
  simulator.seed = seed;
  campus.seed = seed;
}

void declare_evaluation_config(ConfigSchema* schema, EvaluationOptions* options) {
  CampusRouteOptions& campus = options->campus;
  declare_guided_sampler_config(schema, &options->sampler);
  declare_simulator_config(schema, &options->simulator);
  schema->add_integer<std::size_t>("route.frames", &campus.frames, campus.frames, 2, 100000000,
                                   "frames of the built-in campus route");
  schema->add_real("route.metres_per_frame", &campus.metres_per_frame, campus.metres_per_frame,
                   0.01, 100.0, "campus route: metres per frame");
  schema->add_real("route.block_metres", &campus.block_metres, campus.block_metres, 5.0, 1e4,
                   "campus route: street grid spacing (m)");
  schema->add_integer("route.blocks_x", &campus.blocks_x, campus.blocks_x, 1, 1000, "blocks in x");
  schema->add_integer("route.blocks_y", &campus.blocks_y, campus.blocks_y, 1, 1000, "blocks in y");
}

Result<Route> evaluation_route(const EvaluationOptions& options, const std::string& trajectory,
                               std::size_t max_frames) {
  if (trajectory.empty()) {
    CampusRouteOptions campus = options.campus;
    if (max_frames > 0) {
      campus.frames = max_frames;
    }
    return campus_route(campus);
  }
  Result<Route> loaded = load_kitti_route(trajectory);
  if (loaded.ok() && max_frames > 0 && max_frames < loaded->poses.size()) {
    loaded->poses.resize(max_frames);
  }
  return loaded;
}

Result<EvaluationReport> run_evaluation(const Route& route, const EvaluationOptions& evaluation,
                                        const EvaluationHooks& hooks) {
  if (route.poses.empty()) {
    return Status::error(StatusCode::kInvalidArgument, "evaluation: the route '%s' has no poses",
                         route.name.c_str());
  }
  EvaluationReport report;
  GuidedSamplerConfig sampler_config = evaluation.sampler;
  // "default" (or none configured): the shipped default.
  report.default_setting =
      sampler_config.setting == "default" || sampler_config.setting == kDefaultSettingName;
  if (sampler_config.setting == "default") {
    sampler_config.setting = kDefaultSettingName;
  }
  Result<GuidedSamplerOptions> options = sampler_config.options();
  if (!options.ok()) {
    return options.status();
  }
  SimulatorOptions simulator_options = evaluation.simulator;
  simulator_options.candidates_per_frame = options->candidates_per_frame;
  simulator_options.minimum_travel_m = options->minimum_travel_m;
  // The sampler's horizon is the simulated frame store's (as the pipeline's is its frame store's).
  options->verifier_horizon =
      evaluation.sampler_horizon ? simulator_options.frame_store_capacity : 0;
  options->audit_fallbacks = evaluation.audit_fallbacks;
  options->clock = hooks.clock;
  const ClockView& clock = hooks.clock;
  const auto frames = static_cast<std::uint32_t>(route.poses.size());

  ConstraintSimulator simulator;
  LCV_RETURN_IF_ERROR(simulator.init(route, simulator_options));
  PoseGraphCycleSolver cycle_solver;
  LCV_RETURN_IF_ERROR(cycle_solver.init(options->hypotheses.cycle_nodes));
  GuidedSampler sampler;
  LCV_RETURN_IF_ERROR(sampler.init(*options, &cycle_solver));

  // The main map: odometry + every matched loop, DCS on the loops.
  MainMap main_map;
  MainMapOptions map_options;
  map_options.window = options->window;
  map_options.max_windows = frames / options->window + 2;
  map_options.max_loops = static_cast<std::size_t>(frames) * options->candidates_per_frame / 4 + 16;
  map_options.noise = OdometryNoise{
      options->hypotheses.translation_sigma_per_metre, options->hypotheses.rotation_sigma_per_metre,
      options->hypotheses.minimum_translation_sigma, options->hypotheses.minimum_rotation_sigma};
  LCV_RETURN_IF_ERROR(main_map.init(map_options));
  std::vector<std::pair<std::uint32_t, std::uint32_t>> map_loops;

  // The run.
  std::vector<RetrievalCandidate> candidates;
  candidates.reserve(options->candidates_per_frame + 8);
  report.step_us.reserve(frames);
  report.step_work.reserve(frames);
  report.verifications.reserve(static_cast<std::size_t>(frames) *
                               std::max(options->pairs_per_frame, options->candidates_per_frame) /
                               4);
  report.odometry.reserve(frames);
  // Detection latency: per query frame, the first frame a correct candidate of it was held.
  std::vector<std::uint32_t> first_candidate_frame(frames, kNoCandidateFrame);
  const EvaluationAllocationCounter& allocations = hooks.allocations;
  report.allocations_after_init = allocations.count != nullptr ? 0 : -1;
  SE2 odometry_pose;
  const std::uint32_t progress_every = std::max<std::uint32_t>(1, frames / 20);
  const std::uint32_t map_solve_every =
      evaluation.map_solves > 1
          ? std::max<std::uint32_t>(1, frames / static_cast<std::uint32_t>(evaluation.map_solves))
          : 0;
  DecisionDigest digest;
  digest.set_sink(hooks.digest_sink, hooks.digest_context);
  for (std::uint32_t frame = 0; frame < frames; ++frame) {
    const SE2 motion = simulator.odometry(frame);
    odometry_pose = frame == 0 ? SE2() : odometry_pose.compose(motion);
    report.odometry.push_back(odometry_pose);
    simulator.candidates(frame, &candidates);
    // The simulator's decisions too (odometry, retrieval candidates), so that a difference between
    // two runs is located before it reaches the verifications.
    digest.add("o %u %a %a %a", frame, motion.translation().x(), motion.translation().y(),
               motion.angle());
    for (const RetrievalCandidate& c : candidates) {
      digest.add("c %u %llu %a", frame, static_cast<unsigned long long>(c.frame),
                 static_cast<double>(c.score));
    }
    report.frames_with_partner += simulator.has_loop_partner(frame) ? 1U : 0U;
    for (const RetrievalCandidate& candidate : candidates) {
      const bool held = options->verifier_horizon == 0 ||
                        std::uint64_t{candidate.frame} + options->verifier_horizon > frame;
      if (held && simulator.is_loop(frame, candidate.frame)) {
        first_candidate_frame[frame] = frame;
        break;
      }
    }
    const std::uint64_t allocations_before =
        allocations.count != nullptr ? allocations.count(allocations.context) : 0;
    const std::uint64_t start = clock();
    const StepReport& step = sampler.step(motion, candidates.data(), candidates.size(), simulator);
    const std::uint64_t elapsed = clock() - start;
    if (allocations.count != nullptr) {
      report.allocations_after_init +=
          static_cast<std::int64_t>(allocations.count(allocations.context) - allocations_before);
    }
    report.step_us.push_back(elapsed - std::min(elapsed, step.verifier_us + step.solve_us));
    report.exhaustive_verifications += step.constraints_added;
    report.step_work.push_back({step.blocks_probed, step.constraints_scanned,
                                step.consistency_checks, step.weight_checks,
                                step.hypothesis_built ? 1U : 0U});
    main_map.add_frame(odometry_pose, sampler.trajectory().distance(frame));
    if (step.hypothesis_built) {
      report.solve_us.push_back(step.solve_us);
    }
    for (std::size_t n = 0; n < step.verification_count; ++n) {
      const VerificationRecord& record = step.verifications[n];
      // Every verification decision: step frame, pair, inliers, accepted, draw rule.
      digest.add("v %u %u %u %u %d %d", frame, record.query, record.match, record.inliers,
                 record.matched ? 1 : 0, static_cast<int>(record.rule));
      EvaluationVerification v;
      v.step_frame = frame;
      v.pair.query = record.query;
      v.pair.match = record.match;
      v.pair.inliers = record.inliers;
      v.pair.correct = simulator.is_loop(record.query, record.match);
      v.pair.verified_at = frame;
      v.rule = record.rule;
      if (record.matched && main_map.add_loop(record.query, record.match)) {
        map_loops.emplace_back(record.query, record.match);
      }
      if (record.hypothesis != VerificationRecord::kNoHypothesis) {
        const Hypothesis& h = sampler.hypotheses().at(record.hypothesis);
        v.hypothesis_error_m =
            hypothesis_trajectory_error(sampler.hypotheses(), record.hypothesis, route, report);
        v.hypothesis_true_loop = simulator.is_loop(h.query, h.match);
      }
      report.verifications.push_back(v);
    }
    // The main map is solved on demand; here map_solves times over the run, so that each solve
    // starts from the previous correction and the robust kernel sees residuals of a corrected map.
    if (map_solve_every > 0 && (frame + 1) % map_solve_every == 0 && frame + 1 < frames) {
      const Status solved = main_map.solve(nullptr);
      if (!solved.ok() && hooks.warning) {
        char message[640];
        std::snprintf(message, sizeof message, "main map at frame %u: %s", frame, solved.message());
        hooks.warning(message);
      }
    }
    if (hooks.progress && (frame + 1) % progress_every == 0) {
      hooks.progress(EvaluationProgress{frame + 1, frames, sampler.statistics().verifications,
                                        sampler.hypothesis_count()});
    }
  }

  // The run's identity and the sampler's figures.
  report.route_name = route.name;
  report.frames = frames;
  report.metres = simulator.travelled(frames - 1);
  report.setting = sampler_config.setting;
  report.setting_label = setting_name(options->setting);
  report.pairs_per_frame = options->pairs_per_frame;
  report.seed = options->seed;
  report.inlier_threshold = options->inlier_threshold;
  report.frame_store_capacity = simulator_options.frame_store_capacity;
  report.verifier_horizon = options->verifier_horizon;
  report.audit_fallbacks = options->audit_fallbacks;
  report.statistics = sampler.statistics();
  report.hypotheses = sampler.hypothesis_count();
  report.constraints_overwritten = sampler.constraints().overwritten_count();
  report.memory_bytes = sampler.storage_bytes();
  char hex[19];
  digest.hex(hex);
  report.decision_digest = hex;
  report.decision_lines = digest.lines();
  for (std::uint32_t slot = 0; slot < sampler.hypothesis_count(); ++slot) {
    report.hypothesis_samples.emplace_back(sampler.hypotheses().at(slot).created_frame,
                                           sampler.times_sampled(slot));
  }
  std::sort(report.hypothesis_samples.begin(), report.hypothesis_samples.end());
  evaluate(&report);
  std::vector<VerifiedPair> pairs;
  pairs.reserve(report.verifications.size());
  for (const EvaluationVerification& v : report.verifications) {
    pairs.push_back(v.pair);
  }
  report.latency = detection_latency(first_candidate_frame, pairs, options->inlier_threshold);

  // The final solve, then ATE: RMS position error against the ground truth expressed from its
  // first pose (where the odometry starts), odometry and corrected.
  pose_graph::Summary map_summary;
  const std::uint64_t map_start = clock();
  const Status solved = evaluation.map_solves > 0 ? main_map.solve(&map_summary) : Status();
  report.map_solve_ms = static_cast<double>(clock() - map_start) / 1000.0;
  report.map_iterations = map_summary.iterations;
  if (!solved.ok() && hooks.warning) {
    char message[640];
    std::snprintf(message, sizeof message, "main map: %s", solved.message());
    hooks.warning(message);
  }
  report.corrected.resize(frames);
  report.truth.resize(frames);
  std::vector<Eigen::Vector2d> truth_positions(frames), odometry_positions(frames),
      corrected_positions(frames);
  const SE2 truth_origin_inverse = route.poses[0].inverse();
  for (std::uint32_t f = 0; f < frames; ++f) {
    report.corrected[f] = main_map.corrected_pose(f, report.odometry[f]);
    report.truth[f] = truth_origin_inverse.compose(route.poses[f]);
    truth_positions[f] = report.truth[f].translation();
    odometry_positions[f] = report.odometry[f].translation();
    corrected_positions[f] = report.corrected[f].translation();
  }
  report.ate_odometry_m = trajectory_rms_error(truth_positions, odometry_positions, false);
  report.ate_corrected_m = trajectory_rms_error(truth_positions, corrected_positions, false);
  // The simulated odometry's drift in the KITTI benchmark's terms, to compare with published VOs.
  report.drift = odometry_drift(report.truth, report.odometry);
  std::size_t map_kept_correct = 0;
  report.map_loops = map_loops.size();
  for (std::size_t l = 0; l < map_loops.size(); ++l) {
    if (main_map.loop_kept(l)) {
      ++report.map_loops_kept;
      map_kept_correct += simulator.is_loop(map_loops[l].first, map_loops[l].second) ? 1U : 0U;
    }
  }
  report.map_loop_precision =
      report.map_loops_kept > 0
          ? static_cast<double>(map_kept_correct) / static_cast<double>(report.map_loops_kept)
          : 1.0;
  return report;
}

Status write_evaluation_json(const EvaluationReport& report, std::FILE* out, const char* path) {
  if (out == nullptr) {
    return Status::error(StatusCode::kIoError, "%s: cannot write: the file is not open", path);
  }
  const GuidedSamplerStatistics& statistics = report.statistics;
  const std::vector<std::uint64_t>& step_us = report.step_us;
  JsonWriter w(out);
  w.begin_object();
  w.member_string("route", report.route_name);
  w.member_unsigned("frames", report.frames);
  w.member_real("metres", report.metres, 1);
  w.member_unsigned("pairs_per_frame", report.pairs_per_frame);
  w.member_string("setting", report.setting);
  w.key("default");
  w.boolean(report.default_setting);
  w.member_unsigned("seed", report.seed);
  w.member_real("recall_at_th8", report.recall_at_th8, 6);
  w.member_real("precision_at_th8", report.precision_at_th8, 6);
  w.member_unsigned("exhaustive_verifications", report.exhaustive_verifications);
  w.member_real("verifications_ratio_to_exhaustive", report.exhaustive_ratio, 6);
  w.member_real("detection_latency_frames_p50", report.latency.p50_frames, 0);
  w.member_real("detection_latency_frames_p90", report.latency.p90_frames, 0);
  w.member_unsigned("loops_with_candidate", report.latency.loops_with_candidate);
  w.member_unsigned("loops_detected", report.latency.loops_detected);
  w.member_real("ts_fallback_rate", report.ts_fallback_rate, 6);
  w.member_unsigned("ts_draws", statistics.trajectory_draws);
  w.member_unsigned("ts_fallbacks", statistics.trajectory_fallbacks);
  if (report.audit_fallbacks) {
    const GuidedSamplerStatistics::FallbackAudit& audit = statistics.fallback_audit;
    w.key("ts_fallback_audit");
    w.begin_object();
    w.member_unsigned("invalid_hypothesis", audit.invalid_hypothesis);
    w.member_unsigned("none_consistent", audit.none_consistent);
    w.member_unsigned("missed_no_blocks", audit.missed_no_blocks);
    w.member_unsigned("missed", audit.missed);
    w.member_unsigned("checked_every_hypothesis", audit.checked_every_hypothesis);
    w.member_unsigned("none_for_any_hypothesis", audit.none_for_any_hypothesis);
    w.end_object();
  }
  w.member_unsigned("ns_draws", statistics.neighbour_draws);
  w.member_unsigned("ns_fallbacks", statistics.neighbour_fallbacks);
  w.member_unsigned("frame_store_capacity", report.frame_store_capacity);
  w.member_unsigned("unavailable_draws", statistics.unavailable_draws);
  w.member_unsigned("horizon_retired", statistics.horizon_retired);
  w.member_unsigned("horizon_retired_at_draw", statistics.horizon_retired_at_draw);
  w.member_unsigned("horizon_refused", statistics.horizon_refused);
  w.member_unsigned("verifications", statistics.verifications);
  w.member_unsigned("matched", statistics.matched);
  w.member_real("precision", report.precision, 6);
  w.member_real("recall", report.recall, 6);
  w.member_real("recall_at_precision_1", report.summary.recall_at_precision_1, 6);
  w.member_real("recall_at_precision_095", report.summary.recall_at_precision_095, 6);
  w.member_real("auc", report.summary.auc, 6);
  w.member_real("step_us_p50", percentile(step_us, 0.5), 0);
  w.member_real("step_us_p99", percentile(step_us, 0.99), 0);
  w.member_real("step_us_max", maximum(step_us, step_us.size()), 0);
  w.member_real("step_us_max_first_1000", maximum(step_us, 1000), 0);
  w.member_real("solve_us_p99", percentile(report.solve_us, 0.99), 0);
  w.member_real("solve_us_max", maximum(report.solve_us, report.solve_us.size()), 0);
  {
    // The tail of the step cost: how many frames exceed twice the first-1000 maximum, and where
    // the largest ones fall (an isolated OS hiccup versus a cost that grows with the run).
    const double early_max = maximum(step_us, 1000);
    std::size_t above = 0;
    std::vector<std::size_t> order(step_us.size());
    for (std::size_t f = 0; f < step_us.size(); ++f) {
      order[f] = f;
      above += static_cast<double>(step_us[f]) > 2.0 * early_max ? 1U : 0U;
    }
    const std::size_t top = std::min<std::size_t>(10, order.size());
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(top), order.end(),
                      [&](std::size_t a, std::size_t b) { return step_us[a] > step_us[b]; });
    w.member_real("step_us_p999", percentile(step_us, 0.999), 0);
    w.member_unsigned("step_us_frames_above_2x_first_1000", above);
    w.key("step_us_top");
    w.begin_array();
    for (std::size_t n = 0; n < top; ++n) {
      w.begin_object();
      w.member_unsigned("frame", order[n]);
      w.member_unsigned("us", step_us[order[n]]);
      w.end_object();
    }
    w.end_array();
  }
  // Not counted (-1) is null, never a 0 that reads "allocation-free".
  w.member_count_or_null("allocations_after_init", report.allocations_after_init);
  w.member_unsigned("constraints_overwritten", report.constraints_overwritten);
  w.member_unsigned("hypotheses", report.hypotheses);
  w.member_unsigned("hypotheses_built", statistics.hypotheses_built);
  w.member_unsigned("memory_bytes", report.memory_bytes);
  w.member_unsigned("frames_with_loop_partner", report.frames_with_partner);
  w.member_unsigned("map_loops", report.map_loops);
  w.member_unsigned("map_loops_kept", report.map_loops_kept);
  w.member_real("map_loop_precision", report.map_loop_precision, 6);
  w.member_real("ate_odometry_m", report.ate_odometry_m, 4);
  w.member_real("ate_corrected_m", report.ate_corrected_m, 4);
  w.member_real("map_solve_ms", report.map_solve_ms, 2);
  w.member_real("odometry_translation_error_pct", report.drift.translation_percent, 4);
  w.member_real("odometry_rotation_error_deg_per_m", report.drift.rotation_deg_per_m, 6);
  w.key("draws");
  w.begin_object();
  static const char* const kRuleKeys[6] = {"uniform",          "trajectory",   "neighbour",
                                           "fallback_uniform", "newest_first", "exhaustive"};
  for (std::size_t r = 0; r < 6; ++r) {
    w.member_unsigned(kRuleKeys[r], statistics.draws_by_rule[r]);
  }
  w.end_object();
  w.key("pr_curve");
  w.begin_array();
  for (const PrecisionRecallPoint& p : report.summary.curve) {
    w.begin_object();
    w.member_unsigned("threshold", p.threshold);
    w.member_real("precision", p.precision, 6);
    w.member_real("recall", p.recall, 6);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  w.finish();
  if (std::fflush(out) != 0 || std::ferror(out) != 0) {
    return Status::error(StatusCode::kIoError, "%s: writing failed: %s", path,
                         std::strerror(errno != 0 ? errno : EIO));
  }
  return Status();
}

Status write_evaluation_summary(const EvaluationReport& report, std::FILE* out, const char* path) {
  const GuidedSamplerStatistics& statistics = report.statistics;
  const std::vector<std::uint64_t>& step_us = report.step_us;
  const std::vector<std::uint64_t>& solve_us = report.solve_us;
  CheckedOutput text(out, path);
  text.print("lcv_eval: %s, %u frames (%.0f m), K = %zu, %s, seed %llu\n",
             report.route_name.c_str(), report.frames, report.metres, report.pairs_per_frame,
             report.setting_label.c_str(), static_cast<unsigned long long>(report.seed));
  text.print("  verifications %llu, matched (TH=%u) %llu, hypotheses %zu built %llu\n",
             static_cast<unsigned long long>(statistics.verifications), report.inlier_threshold,
             static_cast<unsigned long long>(statistics.matched), report.hypotheses,
             static_cast<unsigned long long>(statistics.hypotheses_built));
  text.print("  TH   precision  recall   matched  correct\n");
  for (std::uint32_t threshold = 8; threshold <= 16; ++threshold) {
    const PrecisionRecallPoint* point = report.summary.at(threshold);
    if (point != nullptr) {
      text.print("  %-4u %-10.4f %-8.4f %-8llu %llu\n", threshold, point->precision, point->recall,
                 static_cast<unsigned long long>(point->matched),
                 static_cast<unsigned long long>(point->correct));
    }
  }
  text.print(
      "  recall@P=1 %.4f  recall@P=0.95 %.4f  AUC %.4f  at TH=8: recall %.4f precision %.4f\n",
      report.summary.recall_at_precision_1, report.summary.recall_at_precision_095,
      report.summary.auc, report.recall_at_th8, report.precision_at_th8);
  text.print(
      "  verifications %llu = %.4f x exhaustive's %llu; detection latency p50 %.0f p90 %.0f frames "
      "(%llu of %llu loops detected)\n",
      static_cast<unsigned long long>(statistics.verifications), report.exhaustive_ratio,
      static_cast<unsigned long long>(report.exhaustive_verifications), report.latency.p50_frames,
      report.latency.p90_frames, static_cast<unsigned long long>(report.latency.loops_detected),
      static_cast<unsigned long long>(report.latency.loops_with_candidate));
  text.print(
      "  TS fallback rate %.4f (%llu of %llu), NS fallbacks %llu of %llu; horizon %zu frames: "
      "unavailable draws %llu, retired %llu (%llu at a draw), refused %llu\n",
      report.ts_fallback_rate, static_cast<unsigned long long>(statistics.trajectory_fallbacks),
      static_cast<unsigned long long>(statistics.trajectory_draws),
      static_cast<unsigned long long>(statistics.neighbour_fallbacks),
      static_cast<unsigned long long>(statistics.neighbour_draws), report.verifier_horizon,
      static_cast<unsigned long long>(statistics.unavailable_draws),
      static_cast<unsigned long long>(statistics.horizon_retired),
      static_cast<unsigned long long>(statistics.horizon_retired_at_draw),
      static_cast<unsigned long long>(statistics.horizon_refused));
  if (report.audit_fallbacks) {
    const GuidedSamplerStatistics::FallbackAudit& audit = statistics.fallback_audit;
    text.print(
        "  TS fallbacks audited: invalid hypothesis %llu; no consistent unverified constraint "
        "%llu; one, but no probe blocks left %llu; one, missed by the probes %llu; of %llu also "
        "checked against every hypothesis, none had one for %llu\n",
        static_cast<unsigned long long>(audit.invalid_hypothesis),
        static_cast<unsigned long long>(audit.none_consistent),
        static_cast<unsigned long long>(audit.missed_no_blocks),
        static_cast<unsigned long long>(audit.missed),
        static_cast<unsigned long long>(audit.checked_every_hypothesis),
        static_cast<unsigned long long>(audit.none_for_any_hypothesis));
  }
  text.print(
      "  step_us p50 %.0f p99 %.0f max %.0f (first 1000: %.0f); solve_us p99 %.0f max %.0f\n",
      percentile(step_us, 0.5), percentile(step_us, 0.99), maximum(step_us, step_us.size()),
      maximum(step_us, 1000), percentile(solve_us, 0.99), maximum(solve_us, solve_us.size()));
  text.print(
      "  main map: %zu loops, %zu kept (precision %.4f), ATE odometry %.2f m -> corrected "
      "%.2f m (solve %.1f ms, %d iterations)\n",
      report.map_loops, report.map_loops_kept, report.map_loop_precision, report.ate_odometry_m,
      report.ate_corrected_m, report.map_solve_ms, report.map_iterations);
  text.print("  odometry drift (KITTI segments 100-800 m): %.2f %% and %.4f deg/m\n",
             report.drift.translation_percent, report.drift.rotation_deg_per_m);
  text.print("  memory %zu bytes, allocations after init %lld, constraints overwritten %llu\n",
             report.memory_bytes, static_cast<long long>(report.allocations_after_init),
             static_cast<unsigned long long>(report.constraints_overwritten));
  return text.status();
}

Status write_step_times_csv(const EvaluationReport& report, std::FILE* out, const char* path) {
  CheckedOutput csv(out, path);
  csv.print(
      "frame,step_us,blocks_probed,constraints_scanned,consistency_checks,weight_checks,"
      "hypothesis_built\n");
  for (std::size_t f = 0; f < report.step_us.size(); ++f) {
    const std::array<std::uint32_t, 5>& w = report.step_work[f];
    csv.print("%zu,%llu,%u,%u,%u,%u,%u\n", f, static_cast<unsigned long long>(report.step_us[f]),
              w[0], w[1], w[2], w[3], w[4]);
  }
  return csv.status();
}

std::string evaluation_digest_text(const EvaluationReport& report) {
  const GuidedSamplerStatistics& statistics = report.statistics;
  std::string text;
  field(&text, "route %s", report.route_name.c_str());
  field(&text, "frames %u", report.frames);
  field(&text, "metres %.1f", report.metres);
  field(&text, "pairs_per_frame %zu", report.pairs_per_frame);
  field(&text, "setting %s", report.setting.c_str());
  field(&text, "seed %llu", static_cast<unsigned long long>(report.seed));
  field(&text, "decision_lines %llu", static_cast<unsigned long long>(report.decision_lines));
  field(&text, "decision_digest %s", report.decision_digest.c_str());
  field(&text, "verifications %llu", static_cast<unsigned long long>(statistics.verifications));
  field(&text, "matched %llu", static_cast<unsigned long long>(statistics.matched));
  field(&text, "precision %.6f", report.precision);
  field(&text, "recall %.6f", report.recall);
  field(&text, "recall_at_precision_1 %.6f", report.summary.recall_at_precision_1);
  field(&text, "recall_at_precision_095 %.6f", report.summary.recall_at_precision_095);
  field(&text, "auc %.6f", report.summary.auc);
  field(&text, "constraints_overwritten %llu",
        static_cast<unsigned long long>(report.constraints_overwritten));
  field(&text, "hypotheses %zu", report.hypotheses);
  field(&text, "hypotheses_built %llu",
        static_cast<unsigned long long>(statistics.hypotheses_built));
  field(&text, "memory_bytes %zu", report.memory_bytes);
  field(&text, "frames_with_loop_partner %llu",
        static_cast<unsigned long long>(report.frames_with_partner));
  field(&text, "map_loops %zu", report.map_loops);
  field(&text, "map_loops_kept %zu", report.map_loops_kept);
  field(&text, "map_loop_precision %.6f", report.map_loop_precision);
  field(&text, "ate_odometry_m %.4f", report.ate_odometry_m);
  field(&text, "ate_corrected_m %.4f", report.ate_corrected_m);
  field(&text, "odometry_translation_error_pct %.4f", report.drift.translation_percent);
  field(&text, "odometry_rotation_error_deg_per_m %.6f", report.drift.rotation_deg_per_m);
  for (std::size_t r = 0; r < 6; ++r) {
    field(&text, "draws_%zu %llu", r, static_cast<unsigned long long>(statistics.draws_by_rule[r]));
  }
  for (const PrecisionRecallPoint& p : report.summary.curve) {
    field(&text, "pr_%u %.6f %.6f", p.threshold, p.precision, p.recall);
  }
  return text;
}

const std::vector<EvaluationFile>& evaluation_files() {
  static const std::vector<EvaluationFile> kFiles = {
      {"pr_curve.csv", write_pr_curve_csv},
      {"pr_curve.svg", write_pr_curve_svg},
      {"trajectory.svg", write_trajectory_svg},
      {"hypothesis_samples.csv", write_hypothesis_samples_csv},
      {"hypothesis_samples.svg", write_hypothesis_samples_svg},
      {"window_ratios.csv", write_window_ratios_csv},
      {"window_matched.svg", write_window_matched_svg},
      {"window_correct.svg", write_window_correct_svg},
      {"fig_t.csv", write_figure_t_csv},
      {"fig_t.svg", write_figure_t_svg},
  };
  return kFiles;
}

}  // namespace lcv

// The evaluation run of lcv_eval, as a library: the guided sampler on the constraint-level
// simulator with the main map beside it, evaluated as the paper's section IV and MISSION.md
// ("Evaluation protocol") define it, and the writers of its report (JSON, CSV, SVG, the summary
// text and the decision digest of docs/determinism.md).
//
//   EvaluationOptions options;                      // or declare_evaluation_config + a file
//   options.sampler.setting = "7";
//   Result<Route> route = evaluation_route(options, "");            // the campus route
//   Result<EvaluationReport> report = run_evaluation(*route, options, hooks);
//   write_evaluation_json(*report, file, "report.json");
//
// One run, per frame: the simulator's odometry and retrieval candidates, the sampler's step()
// (timed through hooks.clock, its allocations counted through hooks.allocations), every
// verification kept with its ground truth, every matched loop added to the main map, which is
// solved options.map_solves times over the run (the last one after it). Then the figures:
// precision-recall over TH (metrics.hpp), recall and precision at TH = 8, the verifications
// against exhaustive's (every admitted candidate), the detection latency, the TS fallback rate,
// ATE of the odometry and of the corrected trajectory (trajectory_rms_error, unaligned, against
// the ground truth expressed from its first pose), the odometry drift, and the data of the
// plots: (b) times sampled per hypothesis, (c) and (d) ratios per window, Fig. T.
//
// Contract
// - Offline code: allocates freely (the report holds per-frame vectors); not on the robot's
//   per-frame path. lib/ rules hold: no wall clock (time only through hooks.clock; without one
//   every time is 0), no port headers, no exceptions, no printing (hooks.progress and
//   hooks.warning receive what a tool prints).
// - Deterministic: the report's non-timing fields and the decision digest depend only on the
//   route and the options (the golden test lcv_eval_golden_kitti00 holds them).
// - Cost: O(frames x (N_t + K)) sampler work plus the main map's solves; about 1 s for the first
//   1600 frames of KITTI 00 on the host.
// - Writers: each writes to a stream the caller opened (lcv_eval commits it atomically) and
//   returns a Status naming `path` and the failing operation (with strerror) when a write fails.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "lcv/core/clock.hpp"
#include "lcv/core/config.hpp"
#include "lcv/core/decision_digest.hpp"
#include "lcv/core/status.hpp"
#include "lcv/evaluation/constraint_simulator.hpp"
#include "lcv/evaluation/metrics.hpp"
#include "lcv/evaluation/route.hpp"
#include "lcv/evaluation/svg_plot.hpp"
#include "lcv/geometry/se2.hpp"
#include "lcv/guided_sampling/guided_sampler.hpp"
#include "lcv/guided_sampling/sampler_config.hpp"

namespace lcv {

/// What lcv_eval's configuration file and command line set.
struct EvaluationOptions {
  GuidedSamplerConfig sampler;  ///< guided_sampling.*: the setting's name, K, N_t, the seed...
  SimulatorOptions simulator;   ///< simulator.*, frame_store.capacity
  CampusRouteOptions campus;    ///< route.*: the built-in route (when no trajectory is given)
  /// Main-map solves spread over the run, the last one after it (0: never solved).
  std::size_t map_solves = 20;
  /// The sampler is given the simulated frame store's horizon (GuidedSamplerOptions::
  /// verifier_horizon). False: the rule before issue 14 (such draws spend a K slot and come back
  /// unavailable).
  bool sampler_horizon = true;
  /// GuidedSamplerOptions::audit_fallbacks: classify every TS fallback (slow; the report gains
  /// `ts_fallback_audit`).
  bool audit_fallbacks = false;

  /// One seed for the sampler, the simulator and the campus route.
  void set_seed(std::uint64_t seed) noexcept;
};

/// Declares every key of the evaluation (guided_sampling.*, the simulator's, route.*) with
/// `options` as their storage.
void declare_evaluation_config(ConfigSchema* schema, EvaluationOptions* options);

/// The route to drive: the KITTI pose file `trajectory`, or the campus route of options.campus
/// when it is empty; at most `max_frames` frames (0: all).
[[nodiscard]] Result<Route> evaluation_route(const EvaluationOptions& options,
                                             const std::string& trajectory,
                                             std::size_t max_frames = 0);

/// Heap allocations counted by the application (cumulative, every thread); optional.
struct EvaluationAllocationCounter {
  std::uint64_t (*count)(void* context) = nullptr;
  void* context = nullptr;
};

struct EvaluationProgress {
  std::uint32_t frames_done = 0;
  std::uint32_t frames = 0;
  std::uint64_t verifications = 0;
  std::size_t hypotheses = 0;
};

/// What the run takes from its application: time, allocation counts, and where its messages go.
struct EvaluationHooks {
  ClockView clock;  ///< times step(), the hypothesis solves and the final map solve; optional
  EvaluationAllocationCounter allocations;  ///< counted around step(); none: reported as -1
  /// Called every frames / 20 frames; optional.
  std::function<void(const EvaluationProgress&)> progress;
  /// A main-map solve that failed (the run goes on); optional.
  std::function<void(const char* message)> warning;
  /// Receives every canonical line of the decision digest (docs/determinism.md); optional.
  DecisionDigest::LineSink digest_sink = nullptr;
  void* digest_context = nullptr;
};

/// One verification as the evaluation keeps it.
struct EvaluationVerification {
  std::uint32_t step_frame = 0;
  VerifiedPair pair;
  DrawRule rule = DrawRule::kUniform;
  /// The guiding hypothesis' trajectory error (Fig. T's x-axis; -1 without a hypothesis): RMS over
  /// its cycle nodes n of |p_h(n) - t(n)|, the hypothesis' reconstructed position against the
  /// ground truth, both expressed in the frame of the loop's match node m (its position and
  /// heading: odometry for p_h, truth for t), so that the drift accumulated before m is left out
  /// and a correct loop scores the odometry error left in its corrected cycle.
  double hypothesis_error_m = -1.0;
  /// The guiding hypothesis' loop is a true loop (meaningful when hypothesis_error_m >= 0).
  bool hypothesis_true_loop = false;
};

/// Fig. T's bins of the guiding hypothesis' error (m): [bound b, bound b + 1).
inline constexpr std::size_t kFigureTBins = 7;

/// Fig. P(c)/(d)'s draw rules: uniform (fallback draws of TS/NS included: their pair is drawn
/// uniformly), NS, TS.
inline constexpr std::size_t kWindowRules = 3;
/// Index of a draw rule in the per-rule window arrays, or kWindowRules for newest-first and
/// exhaustive (not a rule of the paper's mix).
[[nodiscard]] std::size_t window_rule_index(DrawRule rule) noexcept;
/// "uniform", "NS", "TS".
[[nodiscard]] const char* window_rule_name(std::size_t index) noexcept;

/// Every figure lcv_eval prints or writes.
struct EvaluationReport {
  // The run.
  std::string route_name;
  std::uint32_t frames = 0;
  double metres = 0.0;        ///< travelled over the run
  std::string setting;        ///< the setting's name as configured ("default" resolved)
  std::string setting_label;  ///< setting_name(): "setting 7 (BF, TS)"
  bool default_setting = false;
  std::size_t pairs_per_frame = 0;
  std::uint64_t seed = 0;
  std::uint32_t inlier_threshold = 0;
  std::size_t frame_store_capacity = 0;
  std::size_t verifier_horizon = 0;
  /// The run classified its TS fallbacks (statistics.fallback_audit).
  bool audit_fallbacks = false;
  // The sampler.
  GuidedSamplerStatistics statistics;
  std::size_t hypotheses = 0;
  std::uint64_t constraints_overwritten = 0;
  std::size_t memory_bytes = 0;
  std::int64_t allocations_after_init = -1;  ///< in step(); -1: not counted
  // Precision and recall.
  std::uint64_t frames_with_partner = 0;
  PrecisionRecallSummary summary;
  double precision = 1.0;  ///< at inlier_threshold
  double recall = 0.0;
  double precision_at_th8 = 1.0;
  double recall_at_th8 = 0.0;
  std::uint64_t exhaustive_verifications = 0;  ///< every admitted candidate
  double exhaustive_ratio = 0.0;               ///< verifications / exhaustive_verifications
  DetectionLatency latency;
  double ts_fallback_rate = 0.0;
  // The main map and the odometry.
  std::size_t map_loops = 0;
  std::size_t map_loops_kept = 0;
  double map_loop_precision = 1.0;
  double ate_odometry_m = 0.0;
  double ate_corrected_m = 0.0;
  double map_solve_ms = 0.0;  ///< timing: the final solve
  int map_iterations = 0;
  OdometryDrift drift;
  // The decision digest of every simulator and verification decision.
  std::string decision_digest;  ///< "0x" and 16 hex digits
  std::uint64_t decision_lines = 0;
  // Timing (hooks.clock; 0 without one) and the engine's work per frame.
  std::vector<std::uint64_t> step_us;   ///< per frame, step() less verifier and solve time
  std::vector<std::uint64_t> solve_us;  ///< per hypothesis built
  /// Per frame: blocks probed, constraints scanned, consistency checks, weight checks,
  /// hypothesis built (0/1).
  std::vector<std::array<std::uint32_t, 5>> step_work;
  // The data of the plots.
  std::vector<SE2> truth;      ///< ground truth from its first pose
  std::vector<SE2> odometry;   ///< dead reckoning
  std::vector<SE2> corrected;  ///< the main map's correction of the odometry
  std::vector<EvaluationVerification> verifications;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> hypothesis_samples;  ///< created, sampled
  std::uint32_t window_frames = 1;  ///< (c), (d): frames per window
  std::vector<double> window_verified, window_matched, window_correct;
  /// The same per rule (window_rule_index): (c) matched / verified and (d) matched and correct /
  /// verified of the pairs that rule chose.
  std::array<std::vector<double>, kWindowRules> rule_window_verified, rule_window_matched,
      rule_window_correct;
  double all_draws = 0.0, all_success = 0.0;  ///< every verification, for Fig. T(b)
  std::array<double, kFigureTBins + 1> figure_t_bounds{};
  std::array<double, kFigureTBins> figure_t_draws{}, figure_t_success{};
  double uniform_draws = 0.0, uniform_success = 0.0;
};

/// Runs the evaluation. Fails when the options are invalid (the setting's name, a range) or a
/// component cannot be initialised; a failed map solve is only a warning.
[[nodiscard]] Result<EvaluationReport> run_evaluation(const Route& route,
                                                      const EvaluationOptions& options,
                                                      const EvaluationHooks& hooks = {});

/// The JSON report (fields: docs/results.md), through JsonWriter.
[[nodiscard]] Status write_evaluation_json(const EvaluationReport& report, std::FILE* out,
                                           const char* path);
/// The summary table lcv_eval prints.
[[nodiscard]] Status write_evaluation_summary(const EvaluationReport& report, std::FILE* out,
                                              const char* path);
/// frame,step_us,blocks_probed,... per frame (--step-times).
[[nodiscard]] Status write_step_times_csv(const EvaluationReport& report, std::FILE* out,
                                          const char* path);
/// The decision digest's text: the run's identity, the digest and every non-timing field of the
/// report (the report's own rounding), one "key value" line each (docs/determinism.md).
[[nodiscard]] std::string evaluation_digest_text(const EvaluationReport& report);

/// One file of the curves folder (--out) and its writer.
struct EvaluationFile {
  const char* name;  ///< e.g. "pr_curve.csv"
  Status (*write)(const EvaluationReport& report, std::FILE* out, const char* path);
};
/// The curves folder's files, in the order they are written: pr_curve.csv/.svg, trajectory.svg,
/// hypothesis_samples.csv/.svg, window_ratios.csv, window_matched.svg (c), window_correct.svg (d),
/// fig_t.csv/.svg.
[[nodiscard]] const std::vector<EvaluationFile>& evaluation_files();

}  // namespace lcv

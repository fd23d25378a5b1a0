// GuidedSampler: the per-frame engine of K. Tanaka, "Incremental Loop Closure Verification by
// Guided Sampling" — exactly K verifications per frame, chosen from every constraint collected so
// far by the strategies of section III-B, guided by the trajectory hypotheses of section III-A,
// updated incrementally as in section III-C.
//
// Per frame t, step():
//   1. appends the odometry motion u_t to the trajectory;
//   2. adds the N_t retrieval candidates (t, t', score) as constraints, dropping trivial pairs
//      (less than minimum_travel_m of travel between t' and t), frames the trajectory no longer
//      holds and frames beyond the verifier's horizon (below);
//   3. verifies K constraints through the Verifier (fewer only when fewer unverified pairs exist);
//      matched iff inliers >= TH; sample counts and the matched log update after each verification;
//   4. spends at most weight_checks_per_frame consistency checks bringing the importance weights
//      (matched constraints consistent with each hypothesis) up to date — fewer when the draws
//      probed many blocks (weight_checks_per_block each), never fewer than weight_checks_minimum;
//   5. at the last frame of every window of W frames, builds one hypothesis from the window's
//      best-scoring constraint (solving its cycle with the CycleSolver), replacing, when the pool
//      is full, the hypothesis of lowest importance weight (the oldest among equals).
//
// The horizon (verifier_horizon = H > 0; the pipeline sets it to frame_store.capacity): at frame
// t the verifier holds the frames (t - H, t] only, so a constraint with a frame at or below t - H
// can never be verified. Such a constraint leaves the draw pool without spending a K slot, and
// is counted (statistics: horizon_retired, horizon_refused):
//   - candidates and NS neighbours beyond the horizon are never added;
//   - at the start of every step, the constraints whose match frame just left the horizon are
//     retired through the store's match-frame chains, at most horizon_retirements_per_frame
//     chain steps per frame (the rest continue next frame);
//   - a uniform draw that still meets one (the chains' backlog) retires it and draws again
//     uniformly, at most 2K such redraws per frame; TS blocks and NS skip them like
//     inconsistent pairs, so only uniform draws (and TS / NS fallbacks) can meet one.
// A verification the verifier reports unavailable anyway (e.g. a frame that was never stored)
// still takes its slot and is counted in unavailable_draws; with the horizon set and every frame
// stored, it stays 0.
//
// Contract
// - init() allocates everything; step() allocates nothing (tests/guided_sampling prove it over
//   thousands of frames with every ring wrapped) — provided the Verifier and CycleSolver do not.
// - Worst-case work of step() is bounded by constants of the configuration, not by the length of
//   the run: N_t insertions; at most 2K draws sharing 2K probe_limit probe blocks, one draw at
//   most draw_probe_limit of them (a TS probe block reads at most 2 N_t + 1 entries of 8 bytes,
//   and one block per draw is read ahead);
//   weight_checks_per_frame weight checks (each reads one sequential matched-log entry and the
//   hypothesis' own node table, never the trajectory); one hypothesis per window (a solve of
//   cycle_nodes nodes, plus RankedIndex insert/remove, O(M) moves of 4-byte entries); with a
//   horizon, at most horizon_retirements_per_frame chain steps and 2K uniform redraws (each
//   O(constraint_capacity / 32768), no probe blocks) for retired constraints. StepReport counts the
//   work (blocks_probed, constraints_scanned, consistency_checks, weight_checks, horizon_steps).
//   Memory traffic is kept to compact arrays (see constraint_store.hpp) and the TS probe blocks
//   are pipelined so that their cache misses overlap (docs/guided_sampling.md, cost per frame).
// - Deterministic: one Pcg32 seeded by `seed` makes every random choice.
// - Time: lib/ reads no clock. When `clock` is set, step() measures the time spent inside the
//   verifier and the cycle solver so that the caller can report the engine's own cost.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/clock.hpp"
#include "lcv/core/random.hpp"
#include "lcv/core/status.hpp"
#include "lcv/core/verifier.hpp"
#include "lcv/geometry/se2.hpp"
#include "lcv/guided_sampling/constraint_store.hpp"
#include "lcv/guided_sampling/hypothesis_pool.hpp"
#include "lcv/guided_sampling/ranked_index.hpp"
#include "lcv/guided_sampling/strategy.hpp"

namespace lcv {

struct GuidedSamplerOptions {
  SamplingSetting setting;                    ///< strategy mix or baseline
  std::size_t pairs_per_frame = 5;            ///< K
  std::size_t candidates_per_frame = 50;      ///< N_t: most candidates accepted per frame
  std::size_t window = 10;                    ///< W: frames per hypothesis
  std::uint32_t inlier_threshold = 8;         ///< TH: matched iff inliers >= TH
  double consistency_threshold_m = 10.0;      ///< T_p
  double minimum_travel_m = 100.0;            ///< pairs with less travel between them are trivial
  std::size_t constraint_capacity = 2500000;  ///< constraints held (50,000 frames x N_t = 50)
  std::size_t verified_history = 500000;      ///< verified pairs remembered
  std::size_t frame_capacity = 60000;         ///< odometry frames held
  HypothesisOptions hypotheses;               ///< M, cycle nodes, odometry noise model
  /// TS / NS rejection sampling: a frame's draws probe at most 2 K probe_limit blocks in all.
  std::size_t probe_limit = 64;
  /// The most blocks one TS / NS draw may probe of what its frame has left; 0 (the default): all
  /// of it. A draw that finds nothing falls back to a uniform draw; a draw made when nothing is
  /// left falls back at once. The frame's bound (2 K probe_limit) is the same whatever this is.
  /// Before issue 14 every draw had probe_limit blocks (draw_probe_limit = probe_limit); letting a
  /// draw use the blocks the frame's other draws did not need raised KITTI 00's AUC at K = 5 from
  /// 0.707 to 0.758 (setting 7, seed 1; docs/guided_sampling.md, TS).
  std::size_t draw_probe_limit = 0;
  std::size_t weight_checks_per_frame = 4096;  ///< importance-weight consistency checks per frame
  /// The weight upkeep yields to the draws: a frame's weight budget shrinks by this many checks
  /// per block its TS / NS draws probed (one block costs about as much as 15 weight checks), so
  /// that a frame whose draws reach their probe bound does not also spend the full weight budget.
  std::size_t weight_checks_per_block = 12;
  std::size_t weight_checks_minimum = 512;   ///< the weights always get at least this many checks
  std::size_t matched_log_capacity = 16384;  ///< latest matched pairs the weights count
  /// H: frames the verifier holds, (t - H, t] at frame t (the frame store's capacity); 0 = every
  /// frame the trajectory holds. See "The horizon" above.
  std::size_t verifier_horizon = 0;
  /// Chain steps per frame retiring constraints that left the horizon (about 4 x (N_t + K): the
  /// constraints added per frame are at most N_t + K, so the walk keeps up on average).
  std::size_t horizon_retirements_per_frame = 256;
  /// Evaluation only (lcv_eval; never on a robot): each TS fallback scans every held unverified
  /// constraint to say why it fell back (GuidedSamplerStatistics::fallback_audit). Unbounded work
  /// per draw; it changes no decision (no random number, no state the draws read).
  bool audit_fallbacks = false;
  /// With audit_fallbacks: every this-many-th audited fallback also checks every other valid
  /// hypothesis (M times the scan).
  std::size_t audit_every_hypothesis_period = 16;
  std::uint64_t seed = 1;
  ClockView clock;  ///< optional, see the contract
};

/// One retrieval candidate of the current frame.
struct RetrievalCandidate {
  std::uint32_t frame = 0;  ///< t' (an earlier frame)
  float score = 0.0F;
};

/// How a verified constraint was chosen.
enum class DrawRule : std::uint8_t {
  kUniform,
  kTrajectory,       ///< TS found a consistent constraint
  kNeighbour,        ///< NS proposed a neighbour
  kFallbackUniform,  ///< TS/NS found nothing within probe_limit: uniform instead
  kNewestFirst,
  kExhaustive,
};

struct VerificationRecord {
  ConstraintId id = ConstraintStore::kNone;
  std::uint32_t query = 0;
  std::uint32_t match = 0;
  std::uint32_t inliers = 0;
  bool matched = false;
  bool available = false;  ///< the verifier held both frames
  DrawRule rule = DrawRule::kUniform;
  std::uint32_t hypothesis = kNoHypothesis;  ///< guiding hypothesis slot, if any
  static constexpr std::uint32_t kNoHypothesis = ~std::uint32_t{0};
};

struct StepReport {
  std::uint32_t frame = 0;
  const VerificationRecord* verifications = nullptr;  ///< valid until the next step()
  std::size_t verification_count = 0;
  std::size_t constraints_added = 0;
  std::size_t candidates_dropped = 0;  ///< trivial, unknown frame, or beyond N_t
  bool hypothesis_built = false;
  std::uint32_t hypothesis_slot = VerificationRecord::kNoHypothesis;
  std::uint64_t verifier_us = 0;  ///< time inside the verifier (when a clock is set)
  std::uint64_t solve_us = 0;     ///< time inside the cycle solver (when a clock is set)
  // The engine's own work this frame (each bounded by the configuration, see the contract).
  std::uint32_t blocks_probed = 0;        ///< TS blocks and NS matched constraints probed
  std::uint32_t constraints_scanned = 0;  ///< probe entries read (TS blocks)
  std::uint32_t consistency_checks = 0;   ///< consistency tests of TS / NS draws
  std::uint32_t weight_checks = 0;        ///< importance-weight consistency tests
  std::uint32_t horizon_steps = 0;    ///< horizon chain steps (<= horizon_retirements_per_frame)
  std::uint32_t horizon_retired = 0;  ///< constraints retired by the horizon this frame
};

/// Counters over the whole run.
struct GuidedSamplerStatistics {
  std::uint64_t frames = 0;
  std::uint64_t verifications = 0;
  std::uint64_t matched = 0;
  std::uint64_t draws_by_rule[6] = {};  ///< indexed by DrawRule
  std::uint64_t hypotheses_built = 0;
  std::uint64_t hypotheses_replaced = 0;
  std::uint64_t hypothesis_solve_failures = 0;
  std::uint64_t weight_checks = 0;
  std::uint64_t weight_backlog = 0;    ///< matched-log entries not yet counted, after the last step
  std::uint64_t matched_log_lost = 0;  ///< entries overwritten before every weight counted them
  /// TS draws with a hypothesis to guide them, and those of them that found no consistent
  /// constraint within probe_limit blocks and fell back to a uniform draw.
  std::uint64_t trajectory_draws = 0;
  std::uint64_t trajectory_fallbacks = 0;
  /// NS draws with a hypothesis, and those that fell back to a uniform draw.
  std::uint64_t neighbour_draws = 0;
  std::uint64_t neighbour_fallbacks = 0;
  /// Verifications the verifier reported unavailable (a K slot spent on nothing).
  std::uint64_t unavailable_draws = 0;
  /// Constraints that left the draw pool unverified because a frame left the verifier's horizon
  /// (by the per-frame walk or at a draw), and candidates refused for being beyond it.
  std::uint64_t horizon_retired = 0;
  std::uint64_t horizon_retired_at_draw = 0;  ///< of horizon_retired: met by a draw
  std::uint64_t horizon_refused = 0;
  /// Why TS draws fell back (GuidedSamplerOptions::audit_fallbacks; all 0 without it). Each
  /// fallback is one of: the drawn hypothesis had no valid cycle solution; it was valid and no
  /// held unverified constraint within the horizon was consistent with it (exact scan); one was,
  /// but the frame's probe blocks were spent before the draw; or one was, and the draw's probe
  /// blocks missed it.
  struct FallbackAudit {
    std::uint64_t invalid_hypothesis = 0;
    std::uint64_t none_consistent = 0;
    std::uint64_t missed_no_blocks = 0;
    std::uint64_t missed = 0;
    /// Of the fallbacks also checked against every valid hypothesis (every
    /// audit_every_hypothesis_period-th): how many, and of them those for which no valid
    /// hypothesis had a consistent unverified constraint.
    std::uint64_t checked_every_hypothesis = 0;
    std::uint64_t none_for_any_hypothesis = 0;
  } fallback_audit;
};

class GuidedSampler {
 public:
  GuidedSampler() = default;
  GuidedSampler(const GuidedSampler&) = delete;
  GuidedSampler& operator=(const GuidedSampler&) = delete;

  /// Allocates every structure. `solver` must outlive the sampler.
  Status init(const GuidedSamplerOptions& options, CycleSolver* solver);

  /// Processes frame t = frames so far. See the contract above.
  const StepReport& step(const SE2& odometry_motion, const RetrievalCandidate* candidates,
                         std::size_t candidate_count, Verifier& verifier) noexcept;

  /// Verifications of the following steps at most (the overload ladder): min(limit, K); 0 = K.
  /// Exhaustive ignores it. Deterministic: the same limits on the same frames give the same
  /// decisions.
  void set_pair_limit(std::size_t limit) noexcept { pair_limit_ = limit; }
  [[nodiscard]] std::size_t pairs_this_frame() const noexcept {
    return pair_limit_ == 0
               ? options_.pairs_per_frame
               : (pair_limit_ < options_.pairs_per_frame ? pair_limit_ : options_.pairs_per_frame);
  }

  [[nodiscard]] const ConstraintStore& constraints() const noexcept { return store_; }
  [[nodiscard]] const HypothesisPool& hypotheses() const noexcept { return pool_; }
  [[nodiscard]] const OdometryTrajectory& trajectory() const noexcept { return trajectory_; }
  [[nodiscard]] const GuidedSamplerStatistics& statistics() const noexcept { return statistics_; }
  [[nodiscard]] const GuidedSamplerOptions& options() const noexcept { return options_; }
  /// The report of the last step() (empty before the first).
  [[nodiscard]] const StepReport& last_report() const noexcept { return report_; }
  /// Hypothesis slots in use (<= M).
  [[nodiscard]] std::size_t hypothesis_count() const noexcept { return times_sampled_.size(); }
  /// Times hypothesis `slot` guided a verification / its importance weight.
  [[nodiscard]] std::uint32_t times_sampled(std::uint32_t slot) const noexcept {
    return times_sampled_.key(slot);
  }
  [[nodiscard]] std::uint32_t importance_weight(std::uint32_t slot) const noexcept {
    return weights_.key(slot);
  }
  /// Memory held by the engine's structures (bytes).
  [[nodiscard]] std::size_t storage_bytes() const noexcept;

 private:
  void add_candidates(const RetrievalCandidate* candidates, std::size_t count) noexcept;
  void verify_guided(Verifier& verifier) noexcept;
  void verify_current_frame(Verifier& verifier, std::size_t limit, DrawRule rule) noexcept;
  /// False (nothing verified, no slot spent) when the constraint is not held unverified or was
  /// retired for the horizon.
  bool verify(ConstraintId id, DrawRule rule, std::uint32_t hypothesis,
              Verifier& verifier) noexcept;
  /// The verifier holds `frame` (within the horizon of the current frame).
  [[nodiscard]] bool within_horizon(std::uint32_t frame) const noexcept {
    return options_.verifier_horizon == 0 ||
           std::uint64_t{frame} + options_.verifier_horizon > std::uint64_t{report_.frame};
  }
  [[nodiscard]] std::uint32_t draw_hypothesis() noexcept;
  [[nodiscard]] ConstraintId draw_uniform() noexcept;
  [[nodiscard]] ConstraintId draw_trajectory(std::uint32_t hypothesis,
                                             std::size_t probe_limit) noexcept;
  /// audit_fallbacks: classifies one TS fallback of `hypothesis` (see FallbackAudit).
  void audit_trajectory_fallback(std::uint32_t hypothesis, bool probed) noexcept;
  /// Whether some held unverified constraint within the horizon is consistent with `hypothesis`.
  [[nodiscard]] bool has_consistent_unverified(std::uint32_t hypothesis) const noexcept;
  [[nodiscard]] ConstraintId draw_neighbour(std::uint32_t hypothesis,
                                            std::size_t probe_limit) noexcept;
  [[nodiscard]] bool is_trivial(std::uint32_t query, std::uint32_t match) const noexcept;
  void update_weights() noexcept;
  void build_window_hypothesis() noexcept;
  [[nodiscard]] std::uint64_t now_us() const noexcept { return options_.clock(); }

  std::size_t pair_limit_ = 0;
  GuidedSamplerOptions options_;
  CycleSolver* solver_ = nullptr;
  Pcg32 random_;
  ConstraintStore store_;
  OdometryTrajectory trajectory_;
  HypothesisPool pool_;
  RankedIndex times_sampled_;  // BF: least sampled at rank 0
  RankedIndex weights_;        // DF: upper half at the top ranks
  // The matched log: the latest matched pairs, for the importance weights, with the odometry
  // positions of both frames so that a weight check reads one sequential entry and the
  // hypothesis' own corrections, never the trajectory. Storage a power of two (a mask per
  // look-up); it holds the last matched_log_capacity entries.
  struct MatchedEntry {
    std::uint32_t query = 0;
    std::uint32_t match = 0;
    double query_x = 0.0;
    double query_y = 0.0;
    double match_x = 0.0;
    double match_y = 0.0;
  };
  [[nodiscard]] std::uint64_t matched_oldest() const noexcept {
    return matched_next_ - std::min(matched_next_, matched_capacity_);
  }
  void push_matched(std::uint32_t query, std::uint32_t match) noexcept;
  std::unique_ptr<MatchedEntry[]> matched_log_;
  std::uint64_t matched_mask_ = 0;
  std::uint64_t matched_capacity_ = 0;
  std::uint64_t matched_next_ = 0;
  // A TS probe block: its seed, the window [begin, end) around it and its unverified
  // constraints of the seed's query frame.
  struct ProbeBlock {
    ConstraintId seed = ConstraintStore::kNone;
    std::uint32_t query = 0;
    std::size_t count = 0;
    ConstraintStore::ProbeHit* hits = nullptr;
  };
  void prefetch_block(ConstraintId seed) const noexcept;
  void collect_block(ConstraintId seed, ProbeBlock* block) noexcept;
  std::unique_ptr<ConstraintStore::ProbeHit[]> probe_hits_;  // two TS blocks, 2 N_t + 1 each
  double squared_threshold_ = 0.0;                           // T_p^2
  std::unique_ptr<VerificationRecord[]> records_;
  std::unique_ptr<ConstraintId[]> frame_constraints_;  // this frame's retrieval constraints
  std::size_t frame_constraint_count_ = 0;
  std::uint32_t next_free_slot_ = 0;
  std::uint32_t weight_cursor_slot_ = 0;
  // Best-scoring constraint of the current window.
  bool window_has_best_ = false;
  std::uint32_t window_best_query_ = 0;
  std::uint32_t window_best_match_ = 0;
  float window_best_score_ = 0.0F;
  StepReport report_;
  GuidedSamplerStatistics statistics_;
  bool initialised_ = false;
};

}  // namespace lcv

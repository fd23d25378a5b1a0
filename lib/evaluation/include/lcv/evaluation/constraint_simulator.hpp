// ConstraintSimulator: a constraint-level model of the robot, its retrieval and its verifier, for
// evaluating the guided sampler at scale (tens of thousands of frames) with known ground truth.
//
// The model (every number is an option; docs/guided_sampling.md explains the defaults):
// - Odometry: the true relative motion of each frame with a systematic scale error, per-frame
//   translation noise and a heading random walk with a bias, so that the dead-reckoned trajectory
//   drifts by a few % of the distance travelled — the regime of the paper's Fig. 1. The defaults
//   are calibrated to real stereo odometry in the KITTI benchmark's terms (odometry_drift in
//   metrics.hpp; lcv_eval prints it): on KITTI 00 they give 3.6 % and 0.015 deg/m, against the
//   published 2.44 % and 0.0114 deg/m of libviso2 (VISO2-S) and 1.66 % and 0.0145 deg/m of this
//   project's own stereo VO on the simulated campus (lcv_firmware_demo --source sim).
// - Retrieval (N_t candidates per frame, the stand-in for FAB-MAP / bag of words): every earlier
//   pass within loop_distance_m (with at least minimum_travel_m of travel in between) is detected
//   with revisit_detection_probability and then proposes revisit_frames frames around its closest
//   frame, offset by rank noise; look-alike places (a fraction of the world's cells have a twin
//   cell elsewhere, e.g. repeated facades) propose frames of the twin; the rest are distractors
//   drawn uniformly from all eligible earlier frames. Scores: true > look-alike > distractor on
//   average, with overlapping normal distributions; candidates come sorted by score.
// - Verification oracle (a Verifier): deterministic per pair (a hash of the seed and the pair
//   seeds its draws). True pairs give about true_inliers x exp(-distance / true_inliers_decay_m)
//   inliers (127 at zero distance: the EuRoC loop pair of ../shared/data/images measured with
//   OpenCV) and fail (few inliers) with true_failure_probability; different places give an
//   exponential count of mean false_inliers_mean (the EuRoC different-place pairs kept 13 inliers,
//   so a threshold of 8 passes some); look-alike places give normal counts around
//   lookalike_inliers_mean, high enough to pass TH = 8.
// - The verifier's horizon: like the pipeline's frame store, the oracle holds the features of the
//   last frame_store_capacity frames only (key `frame_store.capacity`, default the demo's 4000;
//   0 = every frame): once frame t has been driven (odometry() or candidates()), a pair with a
//   frame at or below t - frame_store_capacity is unavailable. lcv_eval gives the sampler the
//   same horizon (GuidedSamplerOptions::verifier_horizon), so the rule is exercised and reported.
// - Realism (docs/guided_sampling.md "Realism switches"; each a switch, on by default, its
//   parameters measured before any setting was compared): retrieval misses come in runs along a
//   revisit (correlated_misses: a two-state Markov chain per pass with the same marginal detection
//   probability); true-pair verification fades with the viewing-direction difference of the two
//   frames (view_direction: full below view_full_overlap_deg, none above view_no_overlap_deg, where
//   a revisit verifies as a different place) and retrieval with it down to view_retrieval_floor
//   (the rendered campus retrieves half of its opposite-direction revisits); different places draw
//   their inliers from the percentiles measured on the shared real pairs (measured_false_inliers:
//   rtabmap_samples with the pipeline's default verifier, instead of an exponential of mean
//   false_inliers_mean). Off, each gives back the simulator as it was, draw for draw.
// The simulator knows the ground truth; nothing of it leaks to the sampler except through these
// three channels. init() precomputes (allocates); per-frame calls do not allocate except
// candidates(), which fills a caller-owned vector (reserve N_t to keep it allocation-free).
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "lcv/core/random.hpp"
#include "lcv/core/status.hpp"
#include "lcv/core/verifier.hpp"
#include "lcv/evaluation/route.hpp"
#include "lcv/geometry/se2.hpp"
#include "lcv/guided_sampling/guided_sampler.hpp"

namespace lcv {

struct SimulatorOptions {
  double loop_distance_m = 10.0;          ///< ground truth: same place when closer (MISSION.md)
  double minimum_travel_m = 100.0;        ///< pairs with less travel between them are trivial
  std::size_t candidates_per_frame = 50;  ///< N_t
  // Odometry drift.
  double odometry_scale_bias = 0.01;                ///< systematic scale error (fraction)
  double odometry_translation_sigma = 0.02;         ///< per-frame translation noise (fraction)
  double odometry_heading_bias_per_metre = 0.0003;  ///< yaw bias (rad per metre)
  double odometry_heading_sigma_per_metre = 0.002;  ///< yaw random walk (rad per sqrt(metre))
  // Retrieval.
  double revisit_detection_probability = 0.98;  ///< same direction (measured; was 0.6 assumed)
  std::size_t revisit_frames = 3;
  double rank_noise_frames = 3.0;
  double true_score_mean = 0.55;
  double true_score_sigma = 0.15;
  double lookalike_cell_m = 25.0;
  double lookalike_fraction = 0.15;
  double lookalike_proposal_probability = 0.5;
  double lookalike_score_mean = 0.5;
  double distractor_score_mean = 0.3;
  double distractor_score_sigma = 0.12;
  // Verification oracle.
  double true_inliers = 127.0;
  double true_inliers_decay_m = 6.0;
  double true_failure_probability = 0.2;
  double false_inliers_mean = 3.0;
  double lookalike_inliers_mean = 22.0;
  double lookalike_inliers_sigma = 8.0;
  // Realism switches (measured: docs/guided_sampling.md "Realism switches").
  /// Retrieval misses correlated along a revisit: per pass, P(hit | hit before) and
  /// P(hit | miss before) are chosen so that the marginal is revisit_detection_probability and a
  /// run of misses lasts revisit_miss_run_frames on average. Off: independent per frame.
  bool correlated_misses = true;
  double revisit_miss_run_frames = 1.0;
  /// True-pair verification fades with the heading difference of the two frames (view_overlap);
  /// retrieval detects a pass with probability x (floor + (1 - floor) x overlap).
  bool view_direction = true;
  double view_full_overlap_deg = 25.0;
  double view_no_overlap_deg = 75.0;
  double view_retrieval_floor = 0.47;
  /// Different-place inliers drawn from the percentile table measured on the shared real pairs
  /// (kMeasuredFalseInlierPercentiles); off: exponential of mean false_inliers_mean.
  bool measured_false_inliers = true;
  /// Frames whose features the verifier holds (the pipeline's frame_store.capacity); 0 = all.
  std::size_t frame_store_capacity = 4000;
  std::uint64_t seed = 1;
};

class ConstraintSimulator final : public Verifier {
 public:
  /// Precomputes the model for `route` (kept by reference: it must outlive the simulator).
  Status init(const Route& route, const SimulatorOptions& options);

  [[nodiscard]] std::size_t frame_count() const noexcept { return route_->poses.size(); }
  /// Noisy odometry motion u_t from frame t-1 to t (identity for t = 0). Call in frame order.
  [[nodiscard]] SE2 odometry(std::uint32_t frame) noexcept;
  /// The N_t retrieval candidates of `frame`, best score first. Call in frame order.
  void candidates(std::uint32_t frame, std::vector<RetrievalCandidate>* out);

  /// The oracle. available is false for frames outside the route and frames beyond the
  /// frame-store horizon of the latest frame driven.
  VerificationResult verify(FrameIndex query, FrameIndex match) noexcept override;

  // Ground truth, for evaluation.
  [[nodiscard]] bool is_loop(std::uint32_t a, std::uint32_t b) const noexcept;
  [[nodiscard]] bool is_lookalike(std::uint32_t a, std::uint32_t b) const noexcept;
  /// Frame has an earlier ground-truth loop partner at least minimum_travel_m of travel back.
  [[nodiscard]] bool has_loop_partner(std::uint32_t frame) const noexcept {
    return has_partner_[frame];
  }
  [[nodiscard]] double true_distance(std::uint32_t a, std::uint32_t b) const noexcept;
  /// Fraction of the views of frames a and b that overlap, from their heading difference: 1 up to
  /// view_full_overlap_deg, 0 from view_no_overlap_deg, linear between (1 when view_direction is
  /// off).
  [[nodiscard]] double view_overlap(std::uint32_t a, std::uint32_t b) const noexcept;
  [[nodiscard]] const Route& route() const noexcept { return *route_; }
  [[nodiscard]] double travelled(std::uint32_t frame) const noexcept { return distance_[frame]; }
  [[nodiscard]] const SimulatorOptions& options() const noexcept { return options_; }

 private:
  /// A pass (run of consecutive earlier frames) of the latest frame's revisits, for the
  /// correlated-misses chain: the next frame's pass that overlaps it inherits its state.
  struct Pass {
    std::uint32_t first = 0;
    std::uint32_t last = 0;
    bool retrievable = false;
  };

  [[nodiscard]] std::int64_t cell_key(double x, double y, double size) const noexcept;
  [[nodiscard]] bool pass_retrievable(std::uint32_t first, std::uint32_t last) noexcept;
  [[nodiscard]] double false_inliers(Pcg32* random) const noexcept;
  [[nodiscard]] std::int64_t twin_of(std::int64_t lookalike_cell) const noexcept;
  void revisit_frames(std::uint32_t frame, std::vector<std::uint32_t>* out) const;

  const Route* route_ = nullptr;
  SimulatorOptions options_;
  std::vector<double> distance_;
  std::vector<bool> has_partner_;
  std::vector<std::int64_t> lookalike_cell_;  // per frame: its look-alike cell, or -1
  // Frames by 10 m cell: cell_start_ / cell_frames_ (a compressed index).
  std::vector<std::int64_t> cell_keys_;                       // sorted distinct cells
  std::vector<std::size_t> cell_start_;                       // cell_keys_.size() + 1 offsets
  std::vector<std::uint32_t> cell_frames_;                    // frames grouped by cell, ascending
  std::vector<std::pair<std::int64_t, std::int64_t>> twins_;  // (cell, twin), sorted
  std::vector<std::int64_t> lookalike_keys_;                  // sorted distinct look-alike cells
  std::vector<std::size_t> lookalike_start_;
  std::vector<std::uint32_t> lookalike_frames_;
  Pcg32 odometry_random_;
  Pcg32 retrieval_random_;
  std::uint32_t first_eligible_frame_ = 0;  // first frame with minimum_travel_m behind it
  std::uint32_t latest_frame_ = 0;          // latest frame driven (odometry() or candidates())
  std::vector<std::uint32_t> scratch_frames_;
  std::vector<Pass> passes_;           // the passes of the frame candidates() was last called for
  std::vector<Pass> previous_passes_;  // those of the frame before
  std::uint32_t passes_frame_ = 0;     // the frame passes_ belong to
  double hit_after_hit_ = 0.0;         // the correlated-misses chain's transition probabilities
  double hit_after_miss_ = 0.0;
};

/// Different-place inliers measured on the shared real pairs, percentiles 0, 1, ..., 100: every
/// non-loop pair of rtabmap_samples (2280 pairs) with the pipeline's default verifier
/// (verification.preset "precision"), `lcv_test_verification --gtest_also_run_disabled_tests
/// --gtest_filter='*DifferentPlaceInlierQuantiles'`: mean 3.57, 17.9 % reach TH = 8. A draw
/// takes one of the 101 values with equal probability.
inline constexpr std::uint8_t kMeasuredFalseInlierPercentiles[101] = {
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  0,  0,  0,  0,  0,  0,  0,  0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1,  1,  1,  2,  2,  2,  2,  2,  2, 3, 3, 3,
    3, 3, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5,  5,  5,  5,  6,  6,  6,  6,  6, 6, 6, 7,
    7, 7, 7, 7, 7, 8, 8, 8, 8, 8, 9, 9, 9, 9, 10, 10, 10, 10, 11, 11, 12, 13, 22};

}  // namespace lcv

#include "lcv/core/config.hpp"

namespace lcv {

/// Declares every SimulatorOptions field under the key `simulator.`.
void declare_simulator_config(ConfigSchema* schema, SimulatorOptions* options);

}  // namespace lcv

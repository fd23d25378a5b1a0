// WorkCounters: the deterministic work of each capped pipeline stage, per frame, beside the bound
// the configuration puts on it — the counters the worst-case timing tests assert (MISSION.md,
// real-time contract: "Work counters are asserted in tests; times are printed by benchmarks").
// For every counter the table keeps the value of the last record, the largest value of the run
// and the bound; a counter above its bound is a broken contract, a counter that reaches its bound
// on an adversarial input (tests/pipeline/wcet_inputs.hpp) proves the input drives the worst case.
//
// Counters, by stage (the bound, and where it comes from):
//   odometry           orb_candidates      per image: ORB keypoints returned (<= 2 x
//                                          features.candidate_features, the extractor's cap; ORB
//                                          is asked for candidate_features and may return a few
//                                          more on response ties). Until lcv has its own ORB this
//                                          is the bound of the odometry stage: OpenCV's cost
//                                          follows the image size and the candidates.
//                      features            per image: features kept (<= features.max_features)
//                      full_grid_cells     per image, the smaller of the two: bucketing cells
//                                          at their quota q = ceil(max_features / cells) (<=
//                                          min(cells, max_features / q): the first pass stops
//                                          at max_features)
//                      stereo_matches      (<= max_features)
//                      temporal_matches    (<= max_features)
//   place_recognition  postings_read       inverted-file postings read by one query (<= the
//                                          database's posting capacity)
//                      frames_scored       stored frames scored by one query (<= database
//                                          max_frames)
//                      candidates          returned (<= N_t)
//                      database_frames     held (<= max_frames: the database is full)
//   sampling           constraints_added   (<= N_t)
//                      constraints_held    (<= constraint_capacity: the ring is full)
//                      blocks_probed       TS blocks + NS probes (<= 2 K probe_limit)
//                      constraints_scanned (<= (2 K probe_limit + 2 K) (2 N_t + 1): a TS
//                                          draw reads one block ahead of those it probes)
//                      consistency_checks  (<= 2 K probe_limit (2 N_t + 1))
//                      weight_checks       (<= weight_checks_per_frame)
//   verification       verifications       per frame (<= K; N_t for the exhaustive baseline)
//                      verifications_available  both frames still in the frame store (same bound)
//                      putative_matches    per verification (<= verifier max_features); the
//                                          matcher always computes max_features^2 distances and
//                                          RANSAC always runs its configured iterations (fixed
//                                          cost by construction, pair_verifier.hpp): no counter
//                                          can vary there
//                      ransac_points       per verification (<= max_ransac_points)
//   hypotheses         hypotheses_held     pool slots in use (<= M: the pool is full)
//                      cycle_iterations    Gauss-Newton steps of the frame's cycle solve (<= the
//                                          cycle solver's max_iterations)
//   map                loops_appended      loop edges appended this frame (<= loop_poses_per_frame
//                                          with metric loops, else K)
//                      map_loops           loops held (<= map.max_loops: the map is full)
// decode and rectify have no counter of their own: their cost is fixed by the image size.
//
// Contract: fixed-size table (3 x kWorkCounterCount integers), no allocation, O(1) record().
// Not thread-safe (the per-frame loop owns it). Deterministic: counters depend on the input and
// configuration only, never on time.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lcv/core/verifier.hpp"

namespace lcv {

enum class PipelineStage : std::uint8_t;  // lcv/pipeline/pipeline.hpp
struct PipelineConfig;                    // lcv/pipeline/pipeline_config.hpp
struct OdometryResult;                    // lcv/odometry/stereo_odometry.hpp
struct StepReport;                        // lcv/guided_sampling/guided_sampler.hpp
class PairVerifier;                       // lcv/verification/pair_verifier.hpp

enum class WorkCounter : std::uint8_t {
  kOrbCandidates,
  kFeatures,
  kFullGridCells,
  kStereoMatches,
  kTemporalMatches,
  kPostingsRead,
  kFramesScored,
  kCandidates,
  kDatabaseFrames,
  kConstraintsAdded,
  kConstraintsHeld,
  kBlocksProbed,
  kConstraintsScanned,
  kConsistencyChecks,
  kWeightChecks,
  kVerifications,
  kVerificationsAvailable,
  kPutativeMatches,
  kRansacPoints,
  kHypothesesHeld,
  kCycleIterations,
  kLoopsAppended,
  kMapLoops,
};
inline constexpr std::size_t kWorkCounterCount = 23;

/// Lower-case name of a counter, e.g. "orb_candidates".
const char* work_counter_name(WorkCounter counter) noexcept;
/// The stage whose work it counts.
PipelineStage work_counter_stage(WorkCounter counter) noexcept;
/// The counter that stands for `stage` in one-line reports (Pipeline::stage_work): false for the
/// stages without a counter (decode, rectify, frame).
bool stage_work_counter(PipelineStage stage, WorkCounter* counter) noexcept;

/// A counter's largest value over the run and its bound.
struct StageWork {
  std::uint64_t work = 0;
  std::uint64_t bound = 0;
};

class WorkCounters {
 public:
  /// Sets the bounds from the (finalised, as the pipeline uses it) configuration, the cycle
  /// solver's iteration cap and the database's posting capacity; clears the counts.
  void init(const PipelineConfig& config, int cycle_iterations,
            std::uint64_t posting_capacity) noexcept;

  /// Records one value of `counter` (keeps it as the last one and the maximum).
  void record(WorkCounter counter, std::uint64_t work) noexcept;
  /// The stages' records, from what each stage reports (see the table above).
  void record_odometry(const OdometryResult& odometry) noexcept;
  void record_sampling(const StepReport& report, std::size_t constraints_held,
                       std::size_t hypotheses_held) noexcept;

  [[nodiscard]] std::uint64_t last(WorkCounter counter) const noexcept {
    return last_[index(counter)];
  }
  [[nodiscard]] std::uint64_t max(WorkCounter counter) const noexcept {
    return max_[index(counter)];
  }
  [[nodiscard]] std::uint64_t bound(WorkCounter counter) const noexcept {
    return bound_[index(counter)];
  }
  [[nodiscard]] StageWork work(WorkCounter counter) const noexcept {
    return StageWork{max(counter), bound(counter)};
  }
  /// The stage's representative counter (stage_work_counter); {0, 0} for stages without one.
  [[nodiscard]] StageWork stage(PipelineStage stage) const noexcept;
  /// Every maximum is within its bound.
  [[nodiscard]] bool within_bounds() const noexcept;

 private:
  static constexpr std::size_t index(WorkCounter counter) noexcept {
    return static_cast<std::size_t>(counter);
  }
  std::uint64_t last_[kWorkCounterCount] = {};
  std::uint64_t max_[kWorkCounterCount] = {};
  std::uint64_t bound_[kWorkCounterCount] = {};
};

/// The pipeline's verifier as the sampler sees it: forwards to the PairVerifier and records the
/// work of each verification (putative_matches, ransac_points) in a WorkCounters table.
class WorkCountingVerifier final : public Verifier {
 public:
  void init(PairVerifier* verifier, WorkCounters* counters) noexcept {
    verifier_ = verifier;
    counters_ = counters;
  }
  VerificationResult verify(FrameIndex query, FrameIndex match) noexcept override;

 private:
  PairVerifier* verifier_ = nullptr;
  WorkCounters* counters_ = nullptr;
};

}  // namespace lcv

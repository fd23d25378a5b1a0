#include "lcv/pipeline/work_counters.hpp"

#include <algorithm>

#include "lcv/guided_sampling/guided_sampler.hpp"
#include "lcv/odometry/stereo_odometry.hpp"
#include "lcv/pipeline/pipeline.hpp"
#include "lcv/pipeline/pipeline_config.hpp"
#include "lcv/verification/pair_verifier.hpp"

namespace lcv {

namespace {

struct CounterInfo {
  const char* name;
  PipelineStage stage;
};

constexpr CounterInfo kCounters[kWorkCounterCount] = {
    {"orb_candidates", PipelineStage::kOdometry},
    {"features", PipelineStage::kOdometry},
    {"full_grid_cells", PipelineStage::kOdometry},
    {"stereo_matches", PipelineStage::kOdometry},
    {"temporal_matches", PipelineStage::kOdometry},
    {"postings_read", PipelineStage::kPlaceRecognition},
    {"frames_scored", PipelineStage::kPlaceRecognition},
    {"candidates", PipelineStage::kPlaceRecognition},
    {"database_frames", PipelineStage::kPlaceRecognition},
    {"constraints_added", PipelineStage::kSampling},
    {"constraints_held", PipelineStage::kSampling},
    {"blocks_probed", PipelineStage::kSampling},
    {"constraints_scanned", PipelineStage::kSampling},
    {"consistency_checks", PipelineStage::kSampling},
    {"weight_checks", PipelineStage::kSampling},
    {"verifications", PipelineStage::kVerification},
    {"verifications_available", PipelineStage::kVerification},
    {"putative_matches", PipelineStage::kVerification},
    {"ransac_points", PipelineStage::kVerification},
    {"hypotheses_held", PipelineStage::kHypotheses},
    {"cycle_iterations", PipelineStage::kHypotheses},
    {"loops_appended", PipelineStage::kMap},
    {"map_loops", PipelineStage::kMap},
};

constexpr std::size_t at(WorkCounter counter) noexcept {
  return static_cast<std::size_t>(counter);
}

}  // namespace

const char* work_counter_name(WorkCounter counter) noexcept {
  return at(counter) < kWorkCounterCount ? kCounters[at(counter)].name : "unknown";
}

PipelineStage work_counter_stage(WorkCounter counter) noexcept {
  return at(counter) < kWorkCounterCount ? kCounters[at(counter)].stage : PipelineStage::kFrame;
}

bool stage_work_counter(PipelineStage stage, WorkCounter* counter) noexcept {
  switch (stage) {
    case PipelineStage::kOdometry:
      *counter = WorkCounter::kOrbCandidates;  // ORB's candidates drive OpenCV's cost
      return true;
    case PipelineStage::kPlaceRecognition:
      *counter = WorkCounter::kFramesScored;
      return true;
    case PipelineStage::kSampling:
      *counter = WorkCounter::kConstraintsAdded;
      return true;
    case PipelineStage::kVerification:
      *counter = WorkCounter::kVerificationsAvailable;
      return true;
    case PipelineStage::kHypotheses:
      *counter = WorkCounter::kHypothesesHeld;
      return true;
    case PipelineStage::kMap:
      *counter = WorkCounter::kLoopsAppended;
      return true;
    default:
      return false;
  }
}

void WorkCounters::init(const PipelineConfig& config, int cycle_iterations,
                        std::uint64_t posting_capacity) noexcept {
  std::fill(last_, last_ + kWorkCounterCount, 0U);
  std::fill(max_, max_ + kWorkCounterCount, 0U);
  const OrbOptions& orb = config.odometry.features;
  const GuidedSamplerOptions& sampler = config.sampler_options;
  const std::uint64_t features = orb.max_features;
  const std::uint64_t k = sampler.setting.scheme == SamplingScheme::kExhaustive
                              ? sampler.candidates_per_frame
                              : sampler.pairs_per_frame;
  const std::uint64_t n_t = sampler.candidates_per_frame;
  const std::uint64_t probes = 2U * k * sampler.probe_limit;
  bound_[at(WorkCounter::kOrbCandidates)] = 2U * std::uint64_t{orb.candidate_features};
  bound_[at(WorkCounter::kFeatures)] = features;
  // The first bucketing pass stops at max_features: with cells x quota above it, only
  // max_features / quota cells can be at their quota (e.g. 45 of 48 for 500 features in 8 x 6).
  const std::uint64_t cells = std::uint64_t{orb.grid_columns} * orb.grid_rows;
  const std::uint64_t quota = cells > 0 ? (features + cells - 1U) / cells : 0U;
  bound_[at(WorkCounter::kFullGridCells)] = quota > 0 ? std::min(cells, features / quota) : 0U;
  bound_[at(WorkCounter::kStereoMatches)] = features;
  bound_[at(WorkCounter::kTemporalMatches)] = features;
  bound_[at(WorkCounter::kPostingsRead)] = posting_capacity;
  bound_[at(WorkCounter::kFramesScored)] = config.database.max_frames;
  bound_[at(WorkCounter::kCandidates)] = n_t;
  bound_[at(WorkCounter::kDatabaseFrames)] = config.database.max_frames;
  bound_[at(WorkCounter::kConstraintsAdded)] = n_t;
  bound_[at(WorkCounter::kConstraintsHeld)] = sampler.constraint_capacity;
  bound_[at(WorkCounter::kBlocksProbed)] = probes;
  // A TS draw collects the block after the one it examines (guided_sampler.cpp, the pipelined
  // draw_trajectory): a draw that finds its constraint has read one block more than it probed,
  // and a frame makes at most 2K draws. (lcv_bench_wcet found 65 044 > 640 x 101.)
  bound_[at(WorkCounter::kConstraintsScanned)] = (probes + 2U * k) * (2U * n_t + 1U);
  bound_[at(WorkCounter::kConsistencyChecks)] = probes * (2U * n_t + 1U);
  bound_[at(WorkCounter::kWeightChecks)] = sampler.weight_checks_per_frame;
  bound_[at(WorkCounter::kVerifications)] = k;
  bound_[at(WorkCounter::kVerificationsAvailable)] = k;
  bound_[at(WorkCounter::kPutativeMatches)] = config.verifier.max_features;
  bound_[at(WorkCounter::kRansacPoints)] = config.verifier.max_ransac_points;
  bound_[at(WorkCounter::kHypothesesHeld)] = sampler.hypotheses.capacity;
  bound_[at(WorkCounter::kCycleIterations)] =
      static_cast<std::uint64_t>(std::max(cycle_iterations, 0));
  bound_[at(WorkCounter::kLoopsAppended)] =
      config.metric_loops ? std::min<std::uint64_t>(config.loop_poses_per_frame, k) : k;
  bound_[at(WorkCounter::kMapLoops)] = config.map.max_loops;
}

void WorkCounters::record(WorkCounter counter, std::uint64_t work) noexcept {
  const std::size_t i = at(counter);
  last_[i] = work;
  max_[i] = std::max(max_[i], work);
}

void WorkCounters::record_odometry(const OdometryResult& odometry) noexcept {
  record(WorkCounter::kOrbCandidates,
         std::max(odometry.left_candidates, odometry.right_candidates));
  record(WorkCounter::kFeatures, std::max(odometry.left_features, odometry.right_features));
  record(WorkCounter::kFullGridCells,
         std::min(odometry.left_full_cells, odometry.right_full_cells));
  record(WorkCounter::kStereoMatches, odometry.stereo_matches);
  record(WorkCounter::kTemporalMatches, odometry.temporal_matches);
}

void WorkCounters::record_sampling(const StepReport& report, std::size_t constraints_held,
                                   std::size_t hypotheses_held) noexcept {
  std::uint64_t available = 0;
  for (std::size_t n = 0; n < report.verification_count; ++n) {
    available += report.verifications[n].available ? 1U : 0U;
  }
  record(WorkCounter::kConstraintsAdded, report.constraints_added);
  record(WorkCounter::kConstraintsHeld, constraints_held);
  record(WorkCounter::kBlocksProbed, report.blocks_probed);
  record(WorkCounter::kConstraintsScanned, report.constraints_scanned);
  record(WorkCounter::kConsistencyChecks, report.consistency_checks);
  record(WorkCounter::kWeightChecks, report.weight_checks);
  record(WorkCounter::kVerifications, report.verification_count);
  record(WorkCounter::kVerificationsAvailable, available);
  record(WorkCounter::kHypothesesHeld, hypotheses_held);
}

StageWork WorkCounters::stage(PipelineStage stage) const noexcept {
  WorkCounter counter{};
  return stage_work_counter(stage, &counter) ? work(counter) : StageWork{};
}

bool WorkCounters::within_bounds() const noexcept {
  for (std::size_t i = 0; i < kWorkCounterCount; ++i) {
    if (max_[i] > bound_[i]) {
      return false;
    }
  }
  return true;
}

VerificationResult WorkCountingVerifier::verify(FrameIndex query, FrameIndex match) noexcept {
  const VerificationResult result = verifier_->verify(query, match);
  if (result.available) {
    const PairVerification& work = verifier_->last_verification();
    counters_->record(WorkCounter::kPutativeMatches, work.matches);
    counters_->record(WorkCounter::kRansacPoints, work.ransac_points);
  }
  return result;
}

}  // namespace lcv

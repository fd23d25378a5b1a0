// Pipeline: the per-frame loop of MISSION.md ("The pipeline (per frame t)") in one object — decode
// -> rectify -> stereo visual odometry (features) -> place recognition (N_t candidates) -> guided
// sampling with K verifications -> hypotheses -> main map — initialised once from one YAML
// configuration (pipeline_config.hpp), then fed frame after frame with process().
//
// Per frame, process(raw):
//   1. decode: StereoDecoder (deinterleave, Bayer or grey) into the two grey images; a frame that
//      does not decode (wrong size, truncated) is counted as corrupt and skipped: no frame index
//      is used, nothing else changes.
//   2. rectify: StereoRectifier's lookup tables when calibration files are configured (EuRoC,
//      Bumblebee with a calibration); skipped for already rectified sources (KITTI, simulation).
//   3. odometry: StereoOdometry on the rectified pair (its left ORB features are reused below);
//      the SE(3) motion T_previous_current becomes the planar u_t = (forward, left, yaw) of the
//      camera (x right, y down, z forward): u = (t_z, -t_x, atan2(-r13, r33)). An invalid
//      estimate uses the odometry's documented fallback (constant velocity) and is counted.
//   4. place_recognition: the left features -> BowVector (vocabulary tree), the database is queried
//      for the N_t best earlier frames (excluding those within minimum_travel_m of travel, which
//      the sampler would drop as trivial), then the frame is added to the database, and its
//      features to the frame store the verifier reads.
//   5. sampling: GuidedSampler::step with u_t, the candidates and the PairVerifier: exactly K
//      verifications (stage "verification"), the engine's own work ("sampling") and the hypothesis
//      built every W frames ("hypotheses") are timed separately.
//   6. map: the odometry pose goes into the online map's queue (lcv/map/online_map.hpp), and the
//      verified-matched loops with at least map.min_inliers inliers: with metric loops (default),
//      the strongest loop_poses_per_frame of them get a relative pose from both frames' stereo
//      points (LoopPoseEstimator) and enter as relative-pose edges; otherwise as position-only
//      edges. The map is re-optimised beside the per-frame path (a map thread, or inline at
//      defined frames); after every frame pose_output() holds the loop-corrected pose of the
//      frame (the newest optimised node's pose composed with odometry since), the map version it
//      came from and a covariance estimate, also given to PipelineOptions::pose_callback.
//      finish_map() ends the run with a last solve; map() is then the final map.
// A camera gap (frames lost before this one, process()'s `frames_lost_before`) stretches the
// odometry fallback over the gap (constant velocity x (gap + 1)) and marks the frame's map edge
// as a fallback (inflated sigma), so the chain spans it.
// Live mode (PipelineOptions::live): the overload ladder (degrade_ladder.hpp) lowers K and then
// skips database inserts when frames overrun budget.frame_ms; counted per level.
//
// Contract
// - init() first checks the memory budget (check_memory_budget: the configured capacities against
//   memory.limit_mb, before anything is allocated), then allocates everything (images, feature
//   store, vocabulary, database, sampler, map, loop log). process() allocates nothing of its own;
//   the one exception is OpenCV's ORB inside the odometry stage (lcv/features/orb_extractor.hpp),
//   which the stage table counts when an allocation counter is given
//   (PipelineOptions::allocations).
// - Capacities: frame_store.capacity frames of features (older frames cannot be verified any
//   more), the database, the sampler's rings and the map, all from the configuration; what
//   overflows is counted (statistics()).
// - Time: lib/ reads no clock. With PipelineOptions::clock set, every stage is timed into the
//   stage table (count, p50, p99, max, budget overruns, allocations); without it the table stays
//   empty and the results are the same.
// - Deterministic: the same frames, configuration and seed give the same decisions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <opencv2/core.hpp>

#include "lcv/capture/rectification.hpp"
#include "lcv/capture/stereo_decoder.hpp"
#include "lcv/core/clock.hpp"
#include "lcv/core/raw_frame.hpp"
#include "lcv/core/status.hpp"
#include "lcv/features/frame_store.hpp"
#include "lcv/guided_sampling/guided_sampler.hpp"
#include "lcv/guided_sampling/pose_graph_cycle_solver.hpp"
#include "lcv/map/loop_budget.hpp"
#include "lcv/map/online_map.hpp"
#include "lcv/odometry/stereo_odometry.hpp"
#include "lcv/pipeline/degrade_ladder.hpp"
#include "lcv/pipeline/pipeline_config.hpp"
#include "lcv/pipeline/stage_timing.hpp"
#include "lcv/pipeline/work_counters.hpp"
#include "lcv/place_recognition/database.hpp"
#include "lcv/place_recognition/vocabulary.hpp"
#include "lcv/verification/pair_verifier.hpp"

namespace lcv {

/// Stages of the stage table, in pipeline order.
enum class PipelineStage : std::uint8_t {
  kDecode,
  kRectify,
  kOdometry,
  kPlaceRecognition,
  kSampling,
  kVerification,
  kHypotheses,
  kMap,
  kFrame,  ///< the whole process() call
};
inline constexpr std::size_t kPipelineStageCount = 9;
/// Lower-case name of a stage, e.g. "place_recognition".
const char* pipeline_stage_name(PipelineStage stage) noexcept;

/// Heap allocations counted by the application (e.g. a counting allocator); optional.
struct AllocationCounter {
  std::uint64_t (*count)(void* context) = nullptr;
  void* context = nullptr;
};

/// The pose output of one frame, for the navigation stack (pose_output(), pose_callback).
struct PoseOutput {
  std::uint32_t frame = 0;
  std::uint64_t timestamp_us = 0;  ///< the frame's capture time
  SE2 odometry;                    ///< dead reckoning (odometry frame)
  SE2 correction;                  ///< map <- odometry
  SE2 corrected;                   ///< correction * odometry: the loop-corrected pose
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of `corrected` (x, y, yaw), estimate
  std::uint64_t map_version = 0;  ///< map solve it came from (0: odometry only)
  bool limited = false;           ///< the step limit held the correction back
};

struct PipelineOptions {
  PipelineConfig config;
  ClockView clock;                ///< optional: stage timing, map latency, the ladder
  AllocationCounter allocations;  ///< optional: allocations per stage (the calling thread's)
  /// How the map is solved (online_map.hpp): kInline (no thread), kDeterministic or kLive (the
  /// application runs a map thread calling online_map().work()).
  OnlineMapMode map_mode = OnlineMapMode::kInline;
  /// Live mode: the overload ladder acts (degrade_ladder.hpp). Off: every frame full work.
  bool live = false;
  /// Heap allocations of the calling thread (for the map thread's re-analyses); optional.
  AllocationCounter thread_allocations;
  /// Called after every processed frame with its pose output (on the processing thread; must
  /// not block). Optional.
  void (*pose_callback)(const PoseOutput& output, void* context) = nullptr;
  void* pose_callback_context = nullptr;
  /// Bytes the caller holds beside the pipeline that count against memory.limit_mb (e.g. the
  /// simulator's route and world); init()'s budget check adds them.
  std::size_t external_bytes = 0;
};

/// The memory init() will allocate, per part, estimated from the configured capacities before
/// anything is allocated (lower bounds: OpenCV's and CHOLMOD's work space come on top).
struct MemoryEstimate {
  std::size_t frame_store = 0;  ///< features, descriptors and stereo points
  std::size_t database = 0;     ///< the inverted index (without the vocabulary's words)
  std::size_t sampler = 0;      ///< the constraint store (ConstraintStore's per-constraint bytes)
  std::size_t map = 0;          ///< the main map's graph and arrays
  std::size_t rings = 0;        ///< the pipeline's trajectory and loop rings
  std::size_t external = 0;     ///< PipelineOptions::external_bytes
  [[nodiscard]] std::size_t total() const noexcept;
};

/// Estimates what init() allocates for `config` (saturating; never allocates).
[[nodiscard]] MemoryEstimate estimate_pipeline_memory(const PipelineConfig& config,
                                                      std::size_t external_bytes) noexcept;

/// kCapacityExceeded when the estimate exceeds config.memory_limit_mb, naming the key, the
/// total, the largest part and the key that sizes it (e.g. map.max_loops).
[[nodiscard]] Status check_memory_budget(const PipelineConfig& config,
                                         std::size_t external_bytes) noexcept;

/// One verified-matched loop (inliers >= TH).
struct LoopRecord {
  static constexpr std::uint32_t kNotInMap = ~std::uint32_t{0};
  std::uint32_t query = 0;
  std::uint32_t match = 0;
  std::uint32_t inliers = 0;
  std::uint32_t frame = 0;              ///< frame at which it was verified
  std::uint32_t map_index = kNotInMap;  ///< its loop in the main map (below map.min_inliers: none)
  std::uint32_t pose_inliers = 0;       ///< 3D inliers of its metric pose (0: none estimated)
  bool has_pose = false;                ///< a valid metric pose was estimated
  SE2 match_in_query;                   ///< that pose: frame `match` seen from frame `query`
};

/// What process() did with one frame.
struct FrameResult {
  std::uint32_t frame = 0;  ///< index given to this frame (valid when processed)
  bool processed = false;   ///< false: the frame was corrupt and skipped
  OdometryStatus odometry = OdometryStatus::kFirstFrame;
  bool odometry_fallback = false;
  std::uint32_t features = 0;
  std::uint32_t odometry_inliers = 0;
  std::uint32_t candidates = 0;
  std::uint32_t verifications = 0;
  std::uint32_t matched = 0;
  bool hypothesis_built = false;
  SE2 motion;                       ///< u_t
  SE2 odometry_pose;                ///< dead reckoning X_t
  std::uint32_t degrade_level = 0;  ///< the ladder's level this frame (0: full work)
  bool database_insert_skipped = false;
  std::uint64_t frames_lost_before = 0;  ///< the camera gap given to process()
};

struct PipelineStatistics {
  std::uint64_t frames = 0;             ///< processed
  std::uint64_t corrupt_frames = 0;     ///< skipped by the decoder
  std::uint64_t odometry_failures = 0;  ///< frames whose odometry fell back
  std::uint64_t frames_without_features = 0;
  std::uint64_t loops_verified = 0;  ///< verified-matched pairs (inliers >= TH)
  std::uint64_t loops = 0;           ///< of them given to the map (inliers >= map.min_inliers)
  std::uint64_t loop_poses_estimated = 0;
  std::uint64_t loop_poses_failed = 0;  ///< too few 3D inliers: kept out of the map
  std::uint64_t loops_dropped = 0;      ///< beyond the map's capacity
  /// Kept out of the map by the loop policy: map.max_loops_per_window, or the loop budget empty
  /// (map.loop_burst; lcv/map/loop_budget.hpp).
  std::uint64_t loops_kept_out = 0;
  std::uint64_t loops_not_logged = 0;  ///< beyond the loop log (still given to the map)
  std::uint64_t frame_store_overwritten = 0;
  std::uint64_t database_evicted = 0;
  std::uint64_t camera_gaps = 0;    ///< frames with frames lost before them
  std::uint64_t frames_lost = 0;    ///< frames lost in those gaps
  std::uint64_t gap_fallbacks = 0;  ///< gaps the odometry bridged by constant velocity
};

class Pipeline {
 public:
  Pipeline() noexcept;
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// Loads the vocabulary and calibration named by the configuration and allocates every stage.
  [[nodiscard]] Status init(const PipelineOptions& options);

  /// Processes one raw frame. A corrupt frame returns its decode Status (counted, skipped); the
  /// pipeline stays usable. `frames_lost_before`: frames the camera or the mailbox lost just
  /// before this one. See the header comment.
  [[nodiscard]] Status process(const RawFrame& raw, FrameResult* result,
                               std::uint64_t frames_lost_before = 0) noexcept;

  /// Ends the run's map: a last solve over everything, waited for (a map thread, if any, must
  /// still be running or already detached). Afterwards map(), corrected_pose() and loop_kept()
  /// describe the final map. `summary` may be null (its iterations are the last solve's).
  [[nodiscard]] Status finish_map(pose_graph::Summary* summary);
  /// The same as finish_map() (the name of the batch era, kept for tools and tests).
  [[nodiscard]] Status solve_map(pose_graph::Summary* summary) { return finish_map(summary); }

  /// One frame of a run being resumed (what a checkpoint keeps of it).
  struct RestoredFrame {
    SE2 odometry;            ///< dead-reckoning pose
    double travelled_m = 0;  ///< travelled distance
    bool fallback = false;   ///< its motion was a fallback (inflated map edge)
  };
  /// Resumes a run from a checkpoint, right after init() and before the first process(): the
  /// frames 0..count-1 (odometry poses, travel) and the loop log of the first part; the main map
  /// is rebuilt from them (frames, then every loop that was in it, in order) and solved; frame
  /// numbering, the trajectory and the loop log continue. Place recognition, the sampler and the
  /// frame store start empty (the first part's images are gone): new loops can close only
  /// against frames seen after the resume; the first part's loops stay in the map. The first
  /// frame after the resume joins the trajectory with an identity motion and an inflated edge
  /// (a camera gap). `statistics` restores the run's counters. Allocates nothing (init did).
  [[nodiscard]] Status restore(const RestoredFrame* frames, std::uint32_t count,
                               const LoopRecord* loops, std::size_t loop_count,
                               const PipelineStatistics& statistics);
  /// First frame number of this process (0, or the resumed frame count).
  [[nodiscard]] std::uint32_t frame_base() const noexcept { return frame_base_; }

  /// The pose output of the last processed frame (in flight: the correction the robot had).
  [[nodiscard]] const PoseOutput& pose_output() const noexcept { return pose_output_; }
  /// The online map: the application's map thread calls online_map().work() in a loop.
  [[nodiscard]] OnlineMap& online_map() noexcept { return online_map_; }
  [[nodiscard]] const OnlineMap& online_map() const noexcept { return online_map_; }
  /// Map update latency (verification -> first published solve that includes the loop) and
  /// the map thread's solve times: a one-stage table each ("map_update_latency").
  [[nodiscard]] const StageTimingTable& map_latency() const noexcept { return map_latency_; }
  [[nodiscard]] const DegradeLadder& ladder() const noexcept { return ladder_; }

  /// Frames processed so far.
  [[nodiscard]] std::uint32_t frame_count() const noexcept { return frames_; }
  /// Dead-reckoning pose of frame t < frame_count(): from the trajectory ring while it holds the
  /// frame (the last guided_sampling.frame_capacity frames), then, after finish_map(), from the
  /// map's copy (its first map.max_windows x W frames); identity for a frame neither holds.
  [[nodiscard]] SE2 odometry_pose(std::uint32_t frame) const noexcept;
  /// Whether odometry_pose(frame) is the frame's own pose (see there).
  [[nodiscard]] bool holds_odometry_pose(std::uint32_t frame) const noexcept;
  /// Corrected pose of frame t in the final map (after finish_map(); odometry before it).
  [[nodiscard]] SE2 corrected_pose(std::uint32_t frame) const noexcept;
  /// Travelled distance (m) at frame t.
  [[nodiscard]] double travelled(std::uint32_t frame) const noexcept;

  /// Verified-matched loops, in order: the first map.max_loops are logged (the map takes later
  /// ones all the same; statistics().loops_not_logged counts them).
  [[nodiscard]] std::size_t loop_count() const noexcept { return loop_count_; }
  [[nodiscard]] const LoopRecord& loop(std::size_t index) const noexcept { return loops_[index]; }
  /// Loop `index` is in the map and its robust weight after the last solve_map() is >= 0.5.
  [[nodiscard]] bool loop_kept(std::size_t index) const noexcept {
    return loops_[index].map_index != LoopRecord::kNotInMap &&
           online_map_.map().loop_kept(loops_[index].map_index);
  }
  /// Loop `index` went into the map (it has at least map.min_inliers inliers).
  [[nodiscard]] bool loop_in_map(std::size_t index) const noexcept {
    return loops_[index].map_index != LoopRecord::kNotInMap;
  }
  [[nodiscard]] std::size_t kept_loop_count() const noexcept {
    return online_map_.map().kept_loops();
  }

  /// The sampler's report of the last processed frame: every verification with its inliers
  /// (valid until the next process()). Its frame numbers are the sampler's: add frame_base().
  [[nodiscard]] const StepReport& last_step() const noexcept { return sampler_.last_report(); }

  [[nodiscard]] const StageTimingTable& timing() const noexcept { return timing_; }
  /// Work of each capped stage (largest per frame over the run) and its bound (work_counters.hpp).
  [[nodiscard]] const WorkCounters& work() const noexcept { return work_; }
  [[nodiscard]] StageWork stage_work(PipelineStage stage) const noexcept {
    return work_.stage(stage);
  }
  [[nodiscard]] const PipelineStatistics& statistics() const noexcept { return statistics_; }
  [[nodiscard]] const GuidedSampler& sampler() const noexcept { return sampler_; }
  /// The final map (after finish_map(); while a map thread runs it belongs to that thread).
  [[nodiscard]] const MainMap& map() const noexcept { return online_map_.map(); }
  [[nodiscard]] const PipelineConfig& config() const noexcept { return options_.config; }
  /// The rectified camera the odometry uses.
  [[nodiscard]] const StereoCameraModel& camera() const noexcept { return camera_; }
  /// Rectified images of the last processed frame.
  [[nodiscard]] const cv::Mat& left_image() const noexcept { return *left_; }
  [[nodiscard]] const cv::Mat& right_image() const noexcept { return *right_; }
  /// Bytes of the pipeline's own storage, per part (for the memory budget).
  struct MemoryUse {
    std::size_t images = 0;
    std::size_t rectification = 0;
    std::size_t frame_store = 0;  ///< features and stereo points
    std::size_t vocabulary = 0;
    std::size_t database = 0;
    std::size_t sampler = 0;
    std::size_t trajectory_and_loops = 0;
    [[nodiscard]] std::size_t total() const noexcept {
      return images + rectification + frame_store + vocabulary + database + sampler +
             trajectory_and_loops;
    }
  };
  [[nodiscard]] MemoryUse memory_use() const noexcept;

 private:
  [[nodiscard]] std::uint64_t now_us() const noexcept;
  [[nodiscard]] std::uint64_t allocations_now() const noexcept;
  std::uint64_t frame_us_ = 0;  // pipeline time of the current frame so far
  void place_recognition(std::uint32_t frame, bool insert, RetrievalCandidate* candidates,
                         std::uint32_t* count) noexcept;
  void add_loops_to_map(const StepReport& report, std::uint32_t frame, FrameResult* out) noexcept;

  PipelineOptions options_;
  StereoDecoder decoder_;
  StereoRectifier rectifier_;
  bool rectify_ = false;
  cv::Mat decoded_left_, decoded_right_, rectified_left_, rectified_right_;
  const cv::Mat* left_ = &decoded_left_;
  const cv::Mat* right_ = &decoded_right_;
  StereoCameraModel camera_;
  StereoOdometry odometry_;
  Vocabulary vocabulary_;
  BowVector bow_;
  Database database_;
  std::unique_ptr<QueryResult[]> query_results_;
  std::unique_ptr<RetrievalCandidate[]> candidates_;
  FrameStore frame_store_;
  std::unique_ptr<Eigen::Vector3f[]> points_;  // stereo points per stored frame (same ring rule)
  LoopPoseEstimator loop_pose_;
  std::unique_ptr<std::uint32_t[]> map_candidates_;  // this frame's loops for the map
  std::unique_ptr<LoopRecord[]> frame_loops_;        // this frame's verified-matched loops
  std::unique_ptr<std::uint8_t[]> window_loops_;     // loops in the map per query window
  std::size_t window_loop_capacity_ = 0;
  LoopBudget loop_budget_;
  std::uint32_t frame_loop_capacity_ = 0;
  PairVerifier verifier_;
  PoseGraphCycleSolver cycle_solver_;
  GuidedSampler sampler_;
  OnlineMap online_map_;
  std::unique_ptr<std::uint64_t[]> loop_arrival_us_;  // per map loop index: its verification
  StageTimingTable map_latency_;
  DegradeLadder ladder_;
  PoseOutput pose_output_;
  void end_frame_map(std::uint32_t frame, std::uint64_t timestamp_us) noexcept;
  std::unique_ptr<SE2[]> odometry_poses_;  // ring of trajectory_capacity
  std::unique_ptr<double[]> travelled_;
  std::size_t trajectory_capacity_ = 0;
  bool map_finished_ = false;  // finish_map() done: the map thread no longer writes the map
  // odometry_pose() and holds_odometry_pose(): the ring, then the finished map's copy.
  [[nodiscard]] bool find_odometry_pose(std::uint32_t frame, SE2* pose) const noexcept;
  // One more loop in the map for query window `window` (saturating; beyond the map: nothing).
  void count_window_loop(std::size_t window) noexcept {
    if (window < window_loop_capacity_ && window_loops_[window] < 255) {
      ++window_loops_[window];
    }
  }
  std::unique_ptr<LoopRecord[]> loops_;
  std::size_t loop_capacity_ = 0;
  std::size_t loop_count_ = 0;
  StageTimingTable timing_;
  WorkCounters work_;
  WorkCountingVerifier counting_verifier_;  // verifier_ as the sampler calls it, counted
  PipelineStatistics statistics_;
  SE2 pose_;
  double travelled_m_ = 0.0;
  std::uint32_t frames_ = 0;
  std::uint32_t frame_base_ = 0;  // frames before a resume (global = base + the sampler's)
  bool initialised_ = false;
};

}  // namespace lcv

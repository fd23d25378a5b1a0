#include "lcv/pipeline/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>

#include "lcv/capture/calibration.hpp"
#include "lcv/place_recognition/vocabulary_file.hpp"

namespace lcv {

namespace {

constexpr const char* kStageNames[kPipelineStageCount] = {
    "decode",     "rectify", "odometry", "place_recognition", "sampling", "verification",
    "hypotheses", "map",     "frame"};

constexpr std::size_t stage_index(PipelineStage stage) noexcept {
  return static_cast<std::size_t>(stage);
}

std::uint64_t to_us(double milliseconds) noexcept {
  return milliseconds > 0.0 ? static_cast<std::uint64_t>(std::llround(milliseconds * 1000.0)) : 0U;
}

}  // namespace

const char* pipeline_stage_name(PipelineStage stage) noexcept {
  const std::size_t index = stage_index(stage);
  return index < kPipelineStageCount ? kStageNames[index] : "unknown";
}

Pipeline::Pipeline() noexcept = default;
Pipeline::~Pipeline() = default;

std::uint64_t Pipeline::now_us() const noexcept {
  return options_.clock();
}

std::uint64_t Pipeline::allocations_now() const noexcept {
  const AllocationCounter& counter = options_.allocations;
  return counter.count != nullptr ? counter.count(counter.context) : 0U;
}

std::size_t MemoryEstimate::total() const noexcept {
  const std::size_t parts[] = {frame_store, database, sampler, map, rings, external};
  std::size_t sum = 0;
  for (const std::size_t part : parts) {
    sum = part > std::numeric_limits<std::size_t>::max() - sum
              ? std::numeric_limits<std::size_t>::max()
              : sum + part;
  }
  return sum;
}

namespace {

// Per constraint of the sampler's store: 16 B ring + 8 B probe + 2 B count + about 21 B of pair
// index (lcv/guided_sampling/constraint_store.hpp's contract).
constexpr double kSamplerBytesPerConstraint = 47.0;

std::size_t saturate(double bytes) noexcept {
  constexpr double kMax = 9e18;
  return bytes >= kMax ? static_cast<std::size_t>(kMax) : static_cast<std::size_t>(bytes);
}

}  // namespace

MemoryEstimate estimate_pipeline_memory(const PipelineConfig& config,
                                        std::size_t external_bytes) noexcept {
  MemoryEstimate estimate;
  const std::size_t features = config.odometry.features.max_features;
  estimate.frame_store = saturate(
      static_cast<double>(FrameStore::storage_bytes_for(config.frame_store_capacity, features)) +
      static_cast<double>(config.frame_store_capacity) * static_cast<double>(features) *
          sizeof(Eigen::Vector3f));
  DatabaseOptions database = config.database;
  database.max_entries_per_frame = static_cast<std::uint32_t>(features);
  estimate.database = Database::memory_bytes_for(database, 0);
  estimate.sampler = saturate(static_cast<double>(config.sampler_options.constraint_capacity) *
                              kSamplerBytesPerConstraint);
  estimate.map = MainMap::storage_bytes_for(config.map);
  const double trajectory =
      static_cast<double>(std::max<std::size_t>(config.sampler_options.frame_capacity, 2));
  estimate.rings = saturate(trajectory * (sizeof(SE2) + sizeof(double)) +
                            static_cast<double>(config.map.max_loops) *
                                (sizeof(LoopRecord) + sizeof(std::uint64_t)) +
                            static_cast<double>(config.map.max_windows));  // loops per window
  estimate.external = external_bytes;
  return estimate;
}

Status check_memory_budget(const PipelineConfig& config, std::size_t external_bytes) noexcept {
  const MemoryEstimate estimate = estimate_pipeline_memory(config, external_bytes);
  const std::size_t total = estimate.total();
  const std::size_t limit =
      config.memory_limit_mb > (std::numeric_limits<std::size_t>::max() >> 20U)
          ? std::numeric_limits<std::size_t>::max()
          : config.memory_limit_mb << 20U;
  if (total <= limit) {
    return Status();
  }
  struct Part {
    const char* name;
    const char* keys;
    std::size_t bytes;
  };
  const Part parts[] = {
      {"frame store", "frame_store.capacity, features.max_features", estimate.frame_store},
      {"database", "place_recognition.max_frames", estimate.database},
      {"sampler", "guided_sampling.constraint_capacity", estimate.sampler},
      {"map", "map.max_loops, map.max_windows", estimate.map + estimate.rings},
      {"caller's data (simulator route and world)", "sim.*", estimate.external},
  };
  const Part* largest = &parts[0];
  for (const Part& part : parts) {
    largest = part.bytes > largest->bytes ? &part : largest;
  }
  return Status::error(StatusCode::kCapacityExceeded,
                       "key 'memory.limit_mb': the configured capacities need %zu MB, more than "
                       "the limit of %zu MB; the largest part is the %s (%zu MB, sized by %s)",
                       total >> 20U, config.memory_limit_mb, largest->name, largest->bytes >> 20U,
                       largest->keys);
}

Status Pipeline::init(const PipelineOptions& options) {
  initialised_ = false;
  LCV_RETURN_IF_ERROR(check_memory_budget(options.config, options.external_bytes));
  options_ = options;
  PipelineConfig& config = options_.config;

  // Decoder, rectification and the camera model.
  LCV_RETURN_IF_ERROR(decoder_.init(config.decoder));
  LCV_RETURN_IF_ERROR(decoder_.allocate_output(&decoded_left_));
  LCV_RETURN_IF_ERROR(decoder_.allocate_output(&decoded_right_));
  rectify_ = !config.calibration_stereo.empty() || !config.calibration_euroc_left.empty();
  camera_ = config.camera;
  left_ = &decoded_left_;
  right_ = &decoded_right_;
  if (rectify_) {
    StereoCalibration calibration;
    if (!config.calibration_stereo.empty()) {
      LCV_RETURN_IF_ERROR(load_stereo_calibration(config.calibration_stereo, &calibration));
    } else {
      LCV_RETURN_IF_ERROR(load_euroc_stereo(config.calibration_euroc_left,
                                            config.calibration_euroc_right, &calibration));
    }
    if (calibration.left.width != config.camera.width ||
        calibration.left.height != config.camera.height) {
      return Status::error(StatusCode::kInvalidArgument,
                           "calibration is for %ux%u images but camera.width/height say %ux%u",
                           calibration.left.width, calibration.left.height, config.camera.width,
                           config.camera.height);
    }
    LCV_RETURN_IF_ERROR(rectifier_.init(calibration));
    LCV_RETURN_IF_ERROR(rectifier_.allocate_output(&rectified_left_));
    LCV_RETURN_IF_ERROR(rectifier_.allocate_output(&rectified_right_));
    const RectifiedStereoCamera& rectified = rectifier_.camera();
    camera_ = StereoCameraModel{rectified.width,    rectified.height,   rectified.focal,
                                rectified.center_x, rectified.center_y, rectified.baseline};
    left_ = &rectified_left_;
    right_ = &rectified_right_;
  }

  // Odometry (features inside).
  LCV_RETURN_IF_ERROR(odometry_.init(camera_, config.odometry));

  // Place recognition.
  LCV_RETURN_IF_ERROR(load_vocabulary(config.vocabulary.c_str(), &vocabulary_));
  LCV_RETURN_IF_ERROR(bow_.init(config.odometry.features.max_features));
  config.database.max_entries_per_frame = config.odometry.features.max_features;
  LCV_RETURN_IF_ERROR(database_.init(config.database, vocabulary_.word_count()));
  const std::size_t candidates = config.sampler_options.candidates_per_frame;
  query_results_.reset(new (std::nothrow) QueryResult[candidates]);
  candidates_.reset(new (std::nothrow) RetrievalCandidate[candidates]);

  // Verification over the frame store.
  LCV_RETURN_IF_ERROR(
      frame_store_.init(config.frame_store_capacity, config.odometry.features.max_features));
  config.verifier.max_features =
      std::min(config.verifier.max_features, config.odometry.features.max_features);
  LCV_RETURN_IF_ERROR(verifier_.init(&frame_store_, config.verifier));
  const std::size_t point_count =
      config.frame_store_capacity * std::size_t{config.odometry.features.max_features};
  points_.reset(new (std::nothrow) Eigen::Vector3f[point_count]);
  frame_loop_capacity_ = static_cast<std::uint32_t>(config.sampler_options.pairs_per_frame +
                                                    config.sampler_options.candidates_per_frame);
  map_candidates_.reset(new (std::nothrow) std::uint32_t[frame_loop_capacity_]);
  frame_loops_.reset(new (std::nothrow) LoopRecord[frame_loop_capacity_]);
  window_loop_capacity_ = config.map.max_windows;
  window_loops_.reset(new (std::nothrow) std::uint8_t[window_loop_capacity_]());
  LCV_RETURN_IF_ERROR(loop_budget_.init(
      config.map.max_loops, config.map.max_windows * config.map.window, config.map_loop_burst));
  if (!points_ || !map_candidates_ || !frame_loops_ || !window_loops_) {
    return Status::error(StatusCode::kCapacityExceeded, "pipeline: out of memory at init");
  }
  // Every page reserved here is touched now, not on the first frames that fill it (resident
  // memory is flat after init: the soak test, docs/reliability.md).
  std::fill_n(points_.get(), point_count, Eigen::Vector3f::Zero());
  LoopPoseOptions loop_pose = config.loop_pose;
  loop_pose.focal = camera_.focal;
  loop_pose.center_x = camera_.center_x;
  loop_pose.center_y = camera_.center_y;
  LCV_RETURN_IF_ERROR(loop_pose_.init(loop_pose));

  // Guided sampling (its clock is ours) and the main map.
  GuidedSamplerOptions sampler_options = config.sampler_options;
  sampler_options.clock = options_.clock;
  LCV_RETURN_IF_ERROR(cycle_solver_.init(sampler_options.hypotheses.cycle_nodes));
  LCV_RETURN_IF_ERROR(sampler_.init(sampler_options, &cycle_solver_));
  OnlineMapOptions online = config.online_map;
  online.map = config.map;
  online.mode = options_.map_mode;
  online.clock = options_.clock;
  // The worker's allocations: the map thread's own count, or (no thread) the per-frame counter.
  const AllocationCounter& worker_counter = options_.thread_allocations.count != nullptr
                                                ? options_.thread_allocations
                                                : options_.allocations;
  online.allocations = worker_counter.count;
  online.allocations_context = worker_counter.context;
  LCV_RETURN_IF_ERROR(online_map_.init(online));
  loop_arrival_us_.reset(new (std::nothrow) std::uint64_t[config.map.max_loops]());
  if (!loop_arrival_us_) {
    return Status::error(StatusCode::kCapacityExceeded, "pipeline: out of memory at init");
  }
  map_latency_.define(0, "map_update_latency", 1000000);  // target: 1 s (docs/timing_budget.md)
  ladder_.init(config.degrade, sampler_options.pairs_per_frame,
               to_us(config.budget_ms[stage_index(PipelineStage::kFrame)]), options_.live);
  pose_output_ = PoseOutput{};
  work_.init(config, cycle_solver_.max_iterations(), database_.posting_capacity());
  counting_verifier_.init(&verifier_, &work_);

  // Trajectory ring and loop log.
  trajectory_capacity_ = std::max<std::size_t>(sampler_options.frame_capacity, 2);
  odometry_poses_.reset(new (std::nothrow) SE2[trajectory_capacity_]);
  travelled_.reset(new (std::nothrow) double[trajectory_capacity_]());  // pages touched at init
  loop_capacity_ = config.map.max_loops;
  loops_.reset(new (std::nothrow) LoopRecord[loop_capacity_]);
  if (!query_results_ || !candidates_ || !odometry_poses_ || !travelled_ || !loops_) {
    return Status::error(StatusCode::kCapacityExceeded, "pipeline: out of memory at init");
  }

  for (std::size_t s = 0; s < kPipelineStageCount; ++s) {
    timing_.define(s, kStageNames[s], to_us(config.budget_ms[s]));
  }
  statistics_ = PipelineStatistics{};
  loop_count_ = 0;
  frames_ = 0;
  map_finished_ = false;
  frame_base_ = 0;
  pose_ = SE2();
  travelled_m_ = 0.0;
  initialised_ = true;
  return Status();
}

void Pipeline::place_recognition(std::uint32_t frame, bool insert, RetrievalCandidate* candidates,
                                 std::uint32_t* count) noexcept {
  *count = 0;
  const FrameFeatures features = odometry_.left_features();
  if (features.count == 0) {
    ++statistics_.frames_without_features;
    return;
  }
  if (!vocabulary_.transform(features.descriptors, features.count, &bow_).ok()) {
    return;
  }
  const PipelineConfig& config = options_.config;
  QueryOptions query;
  query.max_results = static_cast<std::uint32_t>(config.sampler_options.candidates_per_frame);
  query.exclude_within_distance = config.sampler_options.minimum_travel_m;
  query.travelled_distance = travelled_m_;
  query.stop_word_fraction = config.stop_word_fraction;
  query.stop_word_min_frames = config.stop_word_min_frames;
  std::uint32_t found = 0;
  if (database_.frame_count() > 0 &&
      database_.query(bow_, query, query_results_.get(), query.max_results, &found).ok()) {
    for (std::uint32_t n = 0; n < found; ++n) {
      candidates[n].frame = static_cast<std::uint32_t>(query_results_[n].frame);
      candidates[n].score = query_results_[n].score;
    }
    *count = found;
  }
  if (insert) {
    const std::uint64_t evicted_before = database_.evicted_frames();
    database_.add(frame, bow_, travelled_m_).ignore();  // frames increase: cannot fail here
    statistics_.database_evicted += database_.evicted_frames() - evicted_before;
  }
  const std::uint64_t overwritten_before = frame_store_.overwritten_count();
  frame_store_.store(frame, features).ignore();  // same: increasing frames, bounded features
  const std::size_t max_features = options_.config.odometry.features.max_features;
  odometry_.left_points(points_.get() + (frame % frame_store_.capacity()) * max_features,
                        static_cast<std::uint32_t>(max_features));
  statistics_.frame_store_overwritten += frame_store_.overwritten_count() - overwritten_before;
}

Status Pipeline::process(const RawFrame& raw, FrameResult* result,
                         std::uint64_t frames_lost_before) noexcept {
  FrameResult local;
  FrameResult& out = result != nullptr ? *result : local;
  out = FrameResult{};
  if (!initialised_) {
    return Status::error(StatusCode::kFailedPrecondition, "pipeline: process() before init()");
  }
  const std::uint64_t frame_start = now_us();
  const std::uint64_t frame_allocations = allocations_now();
  std::uint64_t t0 = frame_start;
  std::uint64_t a0 = frame_allocations;
  // Records stage `stage` from (t0, a0) to now and restarts the marks.
  auto lap = [&](PipelineStage stage) noexcept {
    const std::uint64_t t1 = now_us();
    const std::uint64_t a1 = allocations_now();
    timing_.record(stage_index(stage), t1 - t0, a1 - a0);
    t0 = t1;
    a0 = a1;
  };

  // 1. Decode.
  const Status decoded = decoder_.decode(raw, decoded_left_, decoded_right_);
  if (!decoded.ok()) {
    ++statistics_.corrupt_frames;
    return decoded;
  }
  lap(PipelineStage::kDecode);
  // 2. Rectify.
  if (rectify_) {
    const Status rectified =
        rectifier_.rectify(decoded_left_, decoded_right_, rectified_left_, rectified_right_);
    if (!rectified.ok()) {
      ++statistics_.corrupt_frames;
      return rectified;
    }
    lap(PipelineStage::kRectify);
  }
  const std::uint32_t frame = frames_;  // global numbering (continues after a resume)
  const std::uint32_t sampler_frame =
      frame - frame_base_;  // the sampler's, database's, frame store's
  out.frame = frame;
  out.processed = true;

  // 3. Odometry.
  const OdometryResult odometry = odometry_.process(*left_, *right_);
  lap(PipelineStage::kOdometry);
  work_.record_odometry(odometry);
  out.odometry = odometry.status;
  out.odometry_fallback = odometry.fallback_used;
  out.features = odometry.left_features;
  out.odometry_inliers = odometry.inliers;
  statistics_.odometry_failures += odometry.fallback_used ? 1U : 0U;
  SE2 motion = sampler_frame == 0 ? SE2() : planar_motion(odometry.motion);
  out.frames_lost_before = frames_lost_before;
  if (frames_lost_before > 0 && sampler_frame > 0) {
    ++statistics_.camera_gaps;
    statistics_.frames_lost += frames_lost_before;
    if (odometry.fallback_used) {
      // Constant velocity over the gap: the fallback motion once per frame interval spanned.
      const double span = static_cast<double>(frames_lost_before + 1);
      motion = SE2(motion.translation().x() * span, motion.translation().y() * span,
                   motion.angle() * span);
      ++statistics_.gap_fallbacks;
    }
  }
  out.motion = motion;
  if (frame > 0) {
    pose_ = pose_.compose(motion);
    travelled_m_ += motion.translation().norm();
  }
  odometry_poses_[frame % trajectory_capacity_] = pose_;
  travelled_[frame % trajectory_capacity_] = travelled_m_;
  out.odometry_pose = pose_;

  // 4. Place recognition (the ladder's last level skips the database insert).
  const DegradeStep degrade = ladder_.current();
  out.degrade_level = degrade.level;
  out.database_insert_skipped = degrade.skip_database_insert;
  std::uint32_t candidate_count = 0;
  place_recognition(sampler_frame, !degrade.skip_database_insert, candidates_.get(),
                    &candidate_count);
  out.candidates = candidate_count;
  lap(PipelineStage::kPlaceRecognition);
  work_.record(WorkCounter::kPostingsRead, database_.last_query_postings());
  work_.record(WorkCounter::kFramesScored, database_.last_query_frames_scored());
  work_.record(WorkCounter::kCandidates, candidate_count);
  work_.record(WorkCounter::kDatabaseFrames, database_.frame_count());

  // 5. Guided sampling: K verifications (fewer on the ladder) and the window's hypothesis.
  sampler_.set_pair_limit(degrade.pairs);
  const StepReport& report =
      sampler_.step(motion, candidates_.get(), candidate_count, counting_verifier_);
  {
    const std::uint64_t t1 = now_us();
    const std::uint64_t a1 = allocations_now();
    const std::uint64_t total = t1 - t0;
    const std::uint64_t inner = std::min(total, report.verifier_us + report.solve_us);
    timing_.record(stage_index(PipelineStage::kSampling), total - inner, a1 - a0);
    timing_.record(stage_index(PipelineStage::kVerification), report.verifier_us, 0);
    if (report.hypothesis_built) {
      timing_.record(stage_index(PipelineStage::kHypotheses), report.solve_us, 0);
    }
    t0 = t1;
    a0 = a1;
  }
  out.verifications = static_cast<std::uint32_t>(report.verification_count);
  out.hypothesis_built = report.hypothesis_built;
  work_.record_sampling(report, sampler_.constraints().size(), sampler_.hypothesis_count());
  if (report.hypothesis_built) {
    work_.record(WorkCounter::kCycleIterations,
                 static_cast<std::uint64_t>(cycle_solver_.last_summary().iterations));
  }

  // 6. Map: the odometry pose and the matched loops into the online map; its correction out.
  // A fallback motion, or the first frame after a resume (its motion from the checkpoint's
  // last frame is unknown: identity with the inflated sigma), keeps the chain anchored.
  online_map_.add_frame(
      pose_, travelled_m_,
      (odometry.fallback_used && sampler_frame > 0) || (sampler_frame == 0 && frame_base_ > 0));
  const std::size_t map_loops_before = online_map_.loops_added();
  loop_budget_.add_frame();
  add_loops_to_map(report, frame, &out);
  work_.record(WorkCounter::kLoopsAppended, online_map_.loops_added() - map_loops_before);
  work_.record(WorkCounter::kMapLoops, online_map_.loops_added());
  // Inline (a reference mode without a map thread), the map's solves run here: their
  // re-analyses are the map worker's allocations, counted apart, not the per-frame path's.
  const std::uint64_t worker_before = online_map_.statistics().producer_work_allocations;
  end_frame_map(frame, raw.timestamp_us);
  const std::uint64_t worker_allocations =
      online_map_.statistics().producer_work_allocations - worker_before;
  a0 += worker_allocations;
  lap(PipelineStage::kMap);

  ++frames_;
  ++statistics_.frames;
  const std::uint64_t frame_us = now_us() - frame_start;
  timing_.record(stage_index(PipelineStage::kFrame), frame_us,
                 allocations_now() - frame_allocations - worker_allocations);
  ladder_.record_frame(frame_us);
  if (options_.pose_callback != nullptr) {
    options_.pose_callback(pose_output_, options_.pose_callback_context);
  }
  return Status();
}

void Pipeline::end_frame_map(std::uint32_t frame, std::uint64_t timestamp_us) noexcept {
  std::size_t first = 0;
  std::size_t last = 0;
  std::uint64_t published_us = 0;
  online_map_.end_frame(frame, travelled_m_, pose_, &first, &last, &published_us);
  // Update latency of the loops this adoption brought in: verification -> publication.
  for (std::size_t loop = first; loop < last && loop < options_.config.map.max_loops; ++loop) {
    const std::uint64_t arrival = loop_arrival_us_[loop];
    map_latency_.record(0, published_us > arrival ? published_us - arrival : 0U);
  }
  const PoseCorrection& correction = online_map_.correction();
  pose_output_.frame = frame;
  pose_output_.timestamp_us = timestamp_us;
  pose_output_.odometry = pose_;
  pose_output_.correction = correction.correction;
  pose_output_.corrected = correction.corrected;
  pose_output_.covariance = correction.covariance;
  pose_output_.map_version = correction.map_version;
  pose_output_.limited = correction.limited;
}

void Pipeline::add_loops_to_map(const StepReport& report, std::uint32_t frame,
                                FrameResult* out) noexcept {
  const PipelineConfig& config = options_.config;
  // This frame's verified-matched loops, in a scratch array: the map takes them whether or not
  // the loop log still has room.
  std::uint32_t count = 0;
  std::uint32_t candidates = 0;
  for (std::size_t n = 0; n < report.verification_count && count < frame_loop_capacity_; ++n) {
    const VerificationRecord& record = report.verifications[n];
    if (!record.matched) {
      continue;
    }
    ++out->matched;
    ++statistics_.loops_verified;
    frame_loops_[count] = LoopRecord{
        record.query, record.match, record.inliers, frame, LoopRecord::kNotInMap, 0, false, SE2()};
    if (record.inliers >= config.map_min_inliers) {
      map_candidates_[candidates++] = count;
    }
    ++count;
  }
  // The strongest first (insertion sort of at most K entries; ties: verification order).
  for (std::uint32_t a = 1; a < candidates; ++a) {
    const std::uint32_t moving = map_candidates_[a];
    std::uint32_t b = a;
    while (b > 0 && frame_loops_[map_candidates_[b - 1]].inliers < frame_loops_[moving].inliers) {
      map_candidates_[b] = map_candidates_[b - 1];
      --b;
    }
    map_candidates_[b] = moving;
  }
  const std::size_t max_features = config.odometry.features.max_features;
  std::uint32_t capped = 0;  // this frame's loops kept out by the loop policy
  for (std::uint32_t c = 0; c < candidates; ++c) {
    LoopRecord& loop = frame_loops_[map_candidates_[c]];
    std::uint32_t map_index = OnlineMap::kRejected;
    const std::size_t window = (std::size_t{loop.query} + frame_base_) / config.map.window;
    if ((config.max_loops_per_window > 0 && window < window_loop_capacity_ &&
         window_loops_[window] >= config.max_loops_per_window) ||
        loop_budget_.available() == 0) {
      ++statistics_.loops_kept_out;
      ++capped;  // takes no loop-pose slot
      continue;
    }
    if (!config.metric_loops) {
      map_index = online_map_.add_loop(loop.query + frame_base_, loop.match + frame_base_);
    } else if (c - capped < config.loop_poses_per_frame && frame_store_.contains(loop.query) &&
               frame_store_.contains(loop.match)) {
      const Eigen::Vector3f* query_points =
          points_.get() + (loop.query % frame_store_.capacity()) * max_features;
      const Eigen::Vector3f* match_points =
          points_.get() + (loop.match % frame_store_.capacity()) * max_features;
      const LoopPose pose = loop_pose_.estimate(
          frame_store_.find(loop.query), query_points, frame_store_.find(loop.match), match_points,
          std::uint64_t{loop.query} * 0x9E3779B97F4A7C15ULL + loop.match);
      ++statistics_.loop_poses_estimated;
      loop.pose_inliers = pose.inliers;
      if (pose.valid) {
        RigidMotion motion;
        motion.rotation = pose.rotation;
        motion.translation = pose.translation;
        loop.has_pose = true;
        loop.match_in_query = planar_motion(motion);
        map_index = online_map_.add_loop_pose(
            loop.query + frame_base_, loop.match + frame_base_, loop.match_in_query,
            metric_loop_sigma_m(config, loop.match_in_query), config.metric_loop_sigma_rad);
      } else {
        ++statistics_.loop_poses_failed;
      }
    }
    if (map_index != OnlineMap::kRejected) {
      count_window_loop(window);
      static_cast<void>(loop_budget_.take());  // available() >= 1 above
      loop.map_index = map_index;
      loop_arrival_us_[map_index] = now_us();
      ++statistics_.loops;
    } else if (!config.metric_loops || loop.has_pose) {
      ++statistics_.loops_dropped;  // the map is full
    }
  }
  // The log keeps the first map.max_loops of them (for the outputs), in global frame numbers;
  // the rest are counted.
  for (std::uint32_t n = 0; n < count; ++n) {
    frame_loops_[n].query += frame_base_;
    frame_loops_[n].match += frame_base_;
    if (loop_count_ < loop_capacity_) {
      loops_[loop_count_++] = frame_loops_[n];
    } else {
      ++statistics_.loops_not_logged;
    }
  }
}

Status Pipeline::finish_map(pose_graph::Summary* summary) {
  if (!initialised_) {
    return Status::error(StatusCode::kFailedPrecondition, "pipeline: finish_map() before init()");
  }
  const std::uint32_t last = frames_ > 0 ? frames_ - 1 : 0;
  const std::uint64_t iterations_before = online_map_.statistics().iterations;
  const Status finished = online_map_.finish(last, travelled_m_, pose_);
  map_finished_ = finished.ok();
  if (summary != nullptr) {
    *summary = pose_graph::Summary{};
    summary->iterations = static_cast<int>(online_map_.statistics().iterations - iterations_before);
  }
  return finished;
}

Status Pipeline::restore(const RestoredFrame* frames, std::uint32_t count, const LoopRecord* loops,
                         std::size_t loop_count, const PipelineStatistics& statistics) {
  if (!initialised_ || frames_ != 0) {
    return Status::error(StatusCode::kFailedPrecondition,
                         "pipeline: restore() only right after init()");
  }
  if (count == 0) {
    return Status();
  }
  if (loop_count > loop_capacity_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "pipeline: the checkpoint has %zu loops, the loop log holds %zu (map."
                         "max_loops)",
                         loop_count, loop_capacity_);
  }
  MainMap& map = online_map_.map_for_restore();
  for (std::uint32_t f = 0; f < count; ++f) {
    odometry_poses_[f % trajectory_capacity_] = frames[f].odometry;
    travelled_[f % trajectory_capacity_] = frames[f].travelled_m;
    map.add_frame(frames[f].odometry, frames[f].travelled_m, frames[f].fallback);
  }
  const PipelineConfig& config = options_.config;
  loop_count_ = 0;
  for (std::size_t l = 0; l < loop_count; ++l) {
    LoopRecord loop = loops[l];
    if (loop.query >= count || loop.match >= count) {
      return Status::error(StatusCode::kParseError,
                           "pipeline: checkpoint loop %zu (%u, %u) names a frame beyond its %u", l,
                           loop.query, loop.match, count);
    }
    if (loop.map_index != LoopRecord::kNotInMap) {
      const std::size_t index = map.loop_count();
      const bool added = loop.has_pose
                             ? map.add_loop_pose(loop.query, loop.match, loop.match_in_query,
                                                 metric_loop_sigma_m(config, loop.match_in_query),
                                                 config.metric_loop_sigma_rad)
                             : map.add_loop(loop.query, loop.match);
      loop.map_index = added ? static_cast<std::uint32_t>(index) : LoopRecord::kNotInMap;
      if (added) {
        count_window_loop(loop.query / config.map.window);  // max_loops_per_window goes on
      }
    }
    loops_[loop_count_++] = loop;
  }
  // The loop budget as the first part left it: its frames and the loops its map took, in the
  // order they came (the log is in verification order; n only grows, so a cursor finds the n-th
  // in-map loop).
  std::size_t in_map = 0;
  for (std::size_t l = 0; l < loop_count_; ++l) {
    in_map += loops_[l].map_index != LoopRecord::kNotInMap ? 1U : 0U;
  }
  std::size_t cursor = 0;  // log index of in-map loop number `seen`
  std::size_t seen = 0;
  const auto in_map_frame = [&](std::size_t n) {
    while (loops_[cursor].map_index == LoopRecord::kNotInMap || seen < n) {
      seen += loops_[cursor].map_index != LoopRecord::kNotInMap ? 1U : 0U;
      ++cursor;
    }
    return loops_[cursor].frame;
  };
  loop_budget_.replay(count, in_map, in_map_frame);
  LCV_RETURN_IF_ERROR(map.solve_slice(config.online_map.final_iterations, nullptr));
  online_map_.resync_after_restore();
  statistics_ = statistics;
  frames_ = count;
  frame_base_ = count;
  pose_ = frames[count - 1].odometry;
  travelled_m_ = frames[count - 1].travelled_m;
  return Status();
}

bool Pipeline::find_odometry_pose(std::uint32_t frame, SE2* pose) const noexcept {
  if (frame >= frames_) {
    return false;
  }
  if (frames_ - frame <= trajectory_capacity_) {
    *pose = odometry_poses_[frame % trajectory_capacity_];
    return true;
  }
  // The ring has overwritten it (a drive longer than its capacity); until 2026-12-18 this
  // returned the newer frame in its slot, and a long run's outputs and ATE mixed frames.
  return map_finished_ && online_map_.map().frame_odometry(frame, pose);
}

SE2 Pipeline::odometry_pose(std::uint32_t frame) const noexcept {
  SE2 pose;
  return find_odometry_pose(frame, &pose) ? pose : SE2();
}

bool Pipeline::holds_odometry_pose(std::uint32_t frame) const noexcept {
  SE2 pose;
  return find_odometry_pose(frame, &pose);
}

double Pipeline::travelled(std::uint32_t frame) const noexcept {
  return frame < frames_ ? travelled_[frame % trajectory_capacity_] : 0.0;
}

SE2 Pipeline::corrected_pose(std::uint32_t frame) const noexcept {
  return online_map_.map().corrected_pose(frame, odometry_pose(frame));
}

Pipeline::MemoryUse Pipeline::memory_use() const noexcept {
  MemoryUse use;
  const auto image_bytes = [](const cv::Mat& m) {
    return m.empty() ? std::size_t{0} : m.total() * m.elemSize();
  };
  use.images = image_bytes(decoded_left_) + image_bytes(decoded_right_) +
               image_bytes(rectified_left_) + image_bytes(rectified_right_);
  use.rectification =
      rectify_ ? rectifier_.left_table().storage_bytes() + rectifier_.right_table().storage_bytes()
               : 0U;
  use.frame_store = frame_store_.storage_bytes() +
                    frame_store_.capacity() * options_.config.odometry.features.max_features *
                        sizeof(Eigen::Vector3f);
  use.vocabulary = vocabulary_.memory_bytes();
  use.database = database_.memory_bytes();
  use.sampler = sampler_.storage_bytes() + online_map_.storage_bytes();
  use.trajectory_and_loops = trajectory_capacity_ * (sizeof(SE2) + sizeof(double)) +
                             loop_capacity_ * sizeof(LoopRecord) + window_loop_capacity_;
  return use;
}

}  // namespace lcv

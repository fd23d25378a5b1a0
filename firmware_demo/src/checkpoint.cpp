#include "checkpoint.hpp"

#include <cstring>

#include "lcv/port/durable_file.hpp"

namespace lcv::demo {

namespace {

constexpr std::uint32_t kFrameRecord = 1;
constexpr std::uint32_t kLoopRecord = 2;
constexpr std::uint32_t kCountersRecord = 3;
constexpr std::size_t kHeaderBytes = 48;
constexpr std::size_t kRecordOverhead = 12;
constexpr std::size_t kFrameFixedBytes =
    4 + 8 + 24 + 8 + 1 + 1 + 24 + 24 + 8 + 8 + 4 + 4 + 4 + 4 + 1 + 1 + 4 + 8;
constexpr std::size_t kVerificationBytes = 12;
constexpr std::size_t kLoopBytes = 6 * 4 + 1 + 24;
constexpr std::size_t kStatisticsFields = 13;
constexpr std::size_t kCountersBytes = 4 + kStatisticsFields * 8 + 10 * 8;

void put_pose(RecordWriter& w, const SE2& pose) noexcept {
  w.put_f64(pose.translation().x());
  w.put_f64(pose.translation().y());
  w.put_f64(pose.angle());
}

bool get_pose(PayloadReader& r, SE2* pose) noexcept {
  double x = 0;
  double y = 0;
  double yaw = 0;
  if (!r.get_f64(&x) || !r.get_f64(&y) || !r.get_f64(&yaw)) {
    return false;
  }
  *pose = SE2(x, y, yaw);
  return true;
}

// The pipeline's statistics in a fixed order (record 3).
void statistics_fields(PipelineStatistics& s, std::uint64_t* fields[kStatisticsFields]) noexcept {
  std::uint64_t* list[kStatisticsFields] = {&s.frames,
                                            &s.corrupt_frames,
                                            &s.odometry_failures,
                                            &s.frames_without_features,
                                            &s.loops_verified,
                                            &s.loops,
                                            &s.loop_poses_estimated,
                                            &s.loop_poses_failed,
                                            &s.loops_dropped,
                                            &s.loops_not_logged,
                                            &s.frame_store_overwritten,
                                            &s.database_evicted,
                                            &s.frames_lost};
  for (std::size_t i = 0; i < kStatisticsFields; ++i) {
    fields[i] = list[i];
  }
}

}  // namespace

Status CheckpointJournal::init(std::uint32_t max_frames, std::uint32_t max_verifications,
                               std::size_t max_loops, std::uint64_t configuration_hash,
                               std::uint64_t vocabulary_hash) {
  const std::size_t frame_bytes =
      kRecordOverhead + kFrameFixedBytes + std::size_t{max_verifications} * kVerificationBytes;
  counters_reserve_ = kRecordOverhead + kCountersBytes;
  // Frames and loops, plus one counters record per checkpoint of a day at 1 s periods at most
  // would be too much: the journal keeps room for 4096 counters records (older checkpoints'
  // counters stay in it; the last one wins).
  const std::size_t capacity = kHeaderBytes + std::size_t{max_frames} * frame_bytes +
                               max_loops * (kRecordOverhead + kLoopBytes) +
                               4096 * counters_reserve_;
  LCV_RETURN_IF_ERROR(writer_.init(capacity));
  LCV_RETURN_IF_ERROR(writer_.begin_file(configuration_hash, vocabulary_hash));
  loops_journaled_ = 0;
  frames_dropped_ = 0;
  return Status();
}

void CheckpointJournal::add_frame(const FrameLog& log, const Pipeline::RestoredFrame& restored,
                                  const VerificationLog* verifications,
                                  std::uint32_t verification_count) noexcept {
  const std::size_t bytes =
      kRecordOverhead + kFrameFixedBytes + std::size_t{verification_count} * kVerificationBytes;
  // Keep room for the counters records of later checkpoints.
  if (writer_.size() + bytes + 64 * counters_reserve_ > writer_.capacity()) {
    ++frames_dropped_;
    return;
  }
  RecordWriter& w = writer_;
  const FrameResult& r = log.result;
  w.begin_record(kFrameRecord);
  w.put_u32(r.frame);
  w.put_u64(log.timestamp_us);
  put_pose(w, restored.odometry);
  w.put_f64(restored.travelled_m);
  w.put_u8(restored.fallback ? 1U : 0U);
  w.put_u8(log.truth.valid ? 1U : 0U);
  w.put_f64(log.truth.x);
  w.put_f64(log.truth.y);
  w.put_f64(log.truth.yaw);
  put_pose(w, log.online_pose);
  w.put_u64(log.map_version);
  w.put_f64(log.frame_ms);
  w.put_u32(r.features);
  w.put_u32(r.candidates);
  w.put_u32(verification_count);
  for (std::uint32_t n = 0; n < verification_count; ++n) {
    w.put_u32(verifications[n].query);
    w.put_u32(verifications[n].match);
    w.put_u32(verifications[n].inliers);
  }
  w.put_u32(r.matched);
  w.put_u8(static_cast<std::uint8_t>(r.odometry));
  w.put_u8(r.hypothesis_built ? 1U : 0U);
  w.put_u32(r.degrade_level);
  w.put_u64(r.frames_lost_before);
  if (!w.end_record().ok()) {
    ++frames_dropped_;
  }
}

void CheckpointJournal::add_new_loops(const Pipeline& pipeline) noexcept {
  for (; loops_journaled_ < pipeline.loop_count(); ++loops_journaled_) {
    if (writer_.size() + kRecordOverhead + kLoopBytes + 64 * counters_reserve_ >
        writer_.capacity()) {
      return;  // beyond the journal (sized for map.max_loops): the loop log's cap applies
    }
    const LoopRecord& loop = pipeline.loop(loops_journaled_);
    RecordWriter& w = writer_;
    w.begin_record(kLoopRecord);
    w.put_u32(loop.query);
    w.put_u32(loop.match);
    w.put_u32(loop.inliers);
    w.put_u32(loop.frame);
    w.put_u32(loop.map_index);
    w.put_u32(loop.pose_inliers);
    w.put_u8(loop.has_pose ? 1U : 0U);
    put_pose(w, loop.match_in_query);
    w.end_record().ignore();  // room checked above
  }
}

std::size_t CheckpointJournal::snapshot(const CheckpointCounters& counters,
                                        std::uint8_t* header) noexcept {
  CheckpointCounters c = counters;
  std::uint64_t* fields[kStatisticsFields];
  statistics_fields(c.statistics, fields);
  RecordWriter& w = writer_;
  if (w.size() + counters_reserve_ <= w.capacity()) {
    w.begin_record(kCountersRecord);
    w.put_u32(c.frames);
    for (std::uint64_t* field : fields) {
      w.put_u64(*field);
    }
    w.put_u64(c.sampler_verifications);
    w.put_u64(c.deadline_misses);
    w.put_u64(c.decode_corrupt);
    w.put_u64(c.camera_frames);
    w.put_u64(c.camera_dropped);
    w.put_u64(c.camera_corrupt);
    w.put_u64(c.camera_timeouts);
    w.put_u64(c.mailbox_dropped);
    w.put_u64(c.sequence);
    w.put_u64(c.statistics.loops_kept_out);  // "reserved" (0) before the loop policy
    w.end_record().ignore();                 // room checked above
  }
  std::memcpy(header, w.data(), kHeaderBytes);
  return w.size();
}

void CheckpointJournal::restore(const LoadedCheckpoint& checkpoint,
                                const Pipeline& pipeline) noexcept {
  std::size_t v = 0;
  for (std::size_t f = 0; f < checkpoint.frames.size(); ++f) {
    const FrameLog& log = checkpoint.frames[f];
    const std::uint32_t count = log.result.verifications;
    add_frame(log, checkpoint.restored[f], checkpoint.verifications.data() + v, count);
    v += count;
  }
  add_new_loops(pipeline);
}

CheckpointThread::~CheckpointThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) {
    thread_.join();
  }
}

Status CheckpointThread::start(const CheckpointJournal* journal, std::string path) {
  journal_ = journal;
  path_ = std::move(path);
  copy_.reset(new (std::nothrow) std::uint8_t[journal->capacity()]);
  if (!copy_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "checkpoint: out of memory for a %zu-byte copy", journal->capacity());
  }
  try {
    thread_ = std::thread([this] { run(); });
  } catch (...) {
    return Status::error(StatusCode::kInternal, "checkpoint: cannot start its thread");
  }
  return Status();
}

void CheckpointThread::request(std::size_t size, const std::uint8_t* header) noexcept {
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    merged_.fetch_add(1);  // the thread is taking a request: this one waits for the next period
    return;
  }
  if (pending_) {
    merged_.fetch_add(1);
  }
  requested_size_ = size;
  std::memcpy(requested_header_, header, kHeaderBytes);
  pending_ = true;
  lock.unlock();
  wake_.notify_one();
}

Status CheckpointThread::write(std::size_t size) {
  // Bytes after the header never change once written (the journal only appends).
  std::memcpy(copy_.get() + kHeaderBytes, journal_->data() + kHeaderBytes, size - kHeaderBytes);
  const Status written = port::write_file_atomically(path_.c_str(), copy_.get(), size);
  if (written.ok()) {
    written_.fetch_add(1);
  } else {
    failures_.fetch_add(1);
    std::lock_guard<std::mutex> lock(mutex_);
    last_error_ = written.message();
  }
  return written;
}

void CheckpointThread::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return pending_ || stop_; });
    if (stop_) {
      return;
    }
    const std::size_t size = requested_size_;
    std::memcpy(copy_.get(), requested_header_, kHeaderBytes);
    pending_ = false;
    lock.unlock();
    write(size).ignore();  // counted; the message is kept
    lock.lock();
  }
}

Status CheckpointThread::write_now_and_stop(std::size_t size, const std::uint8_t* header) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) {
    thread_.join();
  }
  std::memcpy(copy_.get(), header, kHeaderBytes);
  return write(size);
}

std::string CheckpointThread::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

Status load_checkpoint(const std::string& path, std::uint64_t configuration_hash,
                       std::uint64_t vocabulary_hash, std::size_t max_bytes,
                       LoadedCheckpoint* out) {
  std::vector<std::uint8_t> bytes;
  LCV_RETURN_IF_ERROR(port::read_whole_file(path.c_str(), &bytes, max_bytes));
  RecordReader reader;
  LCV_RETURN_IF_ERROR(reader.parse(bytes.data(), bytes.size(), path.c_str()));
  LCV_RETURN_IF_ERROR(reader.check_hashes(configuration_hash, vocabulary_hash));
  out->torn_tail = reader.summary().outcome == RecordFileOutcome::kTornTail;
  RecordView record;
  bool have_counters = false;
  const auto bad = [&](const char* what) {
    return Status::error(StatusCode::kParseError, "%s: record %u (%s) is malformed", path.c_str(),
                         record.index, what);
  };
  try {
    while (reader.next(&record)) {
      PayloadReader r(record);
      if (record.type == kFrameRecord) {
        FrameLog log;
        Pipeline::RestoredFrame restored;
        std::uint8_t fallback = 0;
        std::uint8_t truth_valid = 0;
        std::uint32_t verification_count = 0;
        bool ok = r.get_u32(&log.result.frame) && r.get_u64(&log.timestamp_us) &&
                  get_pose(r, &restored.odometry) && r.get_f64(&restored.travelled_m) &&
                  r.get_u8(&fallback) && r.get_u8(&truth_valid) && r.get_f64(&log.truth.x) &&
                  r.get_f64(&log.truth.y) && r.get_f64(&log.truth.yaw) &&
                  get_pose(r, &log.online_pose) && r.get_u64(&log.map_version) &&
                  r.get_f64(&log.frame_ms) && r.get_u32(&log.result.features) &&
                  r.get_u32(&log.result.candidates) && r.get_u32(&verification_count);
        if (!ok || verification_count > 100000) {
          return bad("frame");
        }
        for (std::uint32_t n = 0; ok && n < verification_count; ++n) {
          VerificationLog v;
          ok = r.get_u32(&v.query) && r.get_u32(&v.match) && r.get_u32(&v.inliers);
          out->verifications.push_back(v);
        }
        std::uint8_t status = 0;
        std::uint8_t hypothesis = 0;
        ok = ok && r.get_u32(&log.result.matched) && r.get_u8(&status) && r.get_u8(&hypothesis) &&
             r.get_u32(&log.result.degrade_level) && r.get_u64(&log.result.frames_lost_before) &&
             r.finish(path.c_str()).ok();
        if (!ok || log.result.frame != out->frames.size()) {
          return bad("frame");
        }
        restored.fallback = fallback != 0;
        log.truth.valid = truth_valid != 0;
        log.result.processed = true;
        log.result.verifications = verification_count;
        log.result.odometry = static_cast<OdometryStatus>(status);
        log.result.hypothesis_built = hypothesis != 0;
        log.result.odometry_pose = restored.odometry;
        log.result.odometry_fallback = restored.fallback;
        out->frames.push_back(log);
        out->restored.push_back(restored);
      } else if (record.type == kLoopRecord) {
        LoopRecord loop;
        std::uint8_t has_pose = 0;
        const bool ok =
            r.get_u32(&loop.query) && r.get_u32(&loop.match) && r.get_u32(&loop.inliers) &&
            r.get_u32(&loop.frame) && r.get_u32(&loop.map_index) && r.get_u32(&loop.pose_inliers) &&
            r.get_u8(&has_pose) && get_pose(r, &loop.match_in_query) && r.finish(path.c_str()).ok();
        if (!ok) {
          return bad("loop");
        }
        loop.has_pose = has_pose != 0;
        out->loops.push_back(loop);
      } else if (record.type == kCountersRecord) {
        CheckpointCounters c;
        std::uint64_t* fields[kStatisticsFields];
        statistics_fields(c.statistics, fields);
        bool ok = r.get_u32(&c.frames);
        for (std::uint64_t* field : fields) {
          ok = ok && r.get_u64(field);
        }
        ok = ok && r.get_u64(&c.sampler_verifications) && r.get_u64(&c.deadline_misses) &&
             r.get_u64(&c.decode_corrupt) && r.get_u64(&c.camera_frames) &&
             r.get_u64(&c.camera_dropped) && r.get_u64(&c.camera_corrupt) &&
             r.get_u64(&c.camera_timeouts) && r.get_u64(&c.mailbox_dropped) &&
             r.get_u64(&c.sequence) && r.get_u64(&c.statistics.loops_kept_out) &&
             r.finish(path.c_str()).ok();
        if (!ok) {
          return bad("counters");
        }
        out->counters = c;
        have_counters = true;
      } else {
        return bad("unknown type");
      }
    }
  } catch (const std::exception& e) {  // vector growth: out of memory
    return Status::error(StatusCode::kCapacityExceeded, "%s: %s", path.c_str(), e.what());
  }
  if (!have_counters) {
    return Status::error(StatusCode::kParseError, "%s: no counters record (not a checkpoint)",
                         path.c_str());
  }
  // A checkpoint's state is the frames up to its last counters record; a torn file may hold a
  // few frames beyond it: they are dropped so that frames, loops and counters agree.
  const std::uint32_t frames =
      std::min<std::uint32_t>(out->counters.frames, static_cast<std::uint32_t>(out->frames.size()));
  std::size_t verifications = 0;
  for (std::uint32_t f = 0; f < frames; ++f) {
    verifications += out->frames[f].result.verifications;
  }
  out->frames.resize(frames);
  out->restored.resize(frames);
  out->verifications.resize(verifications);
  std::vector<LoopRecord> loops;
  for (const LoopRecord& loop : out->loops) {
    if (loop.frame < frames) {
      loops.push_back(loop);
    }
  }
  out->loops.swap(loops);
  out->counters.frames = frames;
  return Status();
}

}  // namespace lcv::demo

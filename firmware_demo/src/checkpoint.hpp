// The demo's crash-safe state: a journal of the run kept in memory as a record file (lcv/core/
// record_file.hpp), appended to once per frame and per verified loop by the processing thread
// (O(1), no allocation, no syscall), and written to `<out>/checkpoint.lcv` every
// checkpoint.period_s by a checkpoint thread (copy of the journal's immutable bytes, then
// write_file_atomically: temporary file, fsync, rename, folder fsync). A power cut loses at most
// one period; a file cut short by one is recognised by its torn tail and its valid records are
// used; a corrupt one is refused.
//
// Records (type: payload, every field little-endian through RecordWriter):
//   1 frame:   frame u32, timestamp_us u64, odometry x y yaw f64, travelled f64, fallback u8,
//              truth valid u8 + x y yaw f64, online corrected x y yaw f64, map version u64,
//              frame_ms f64, features u32, candidates u32, verifications u32 (count V) then V x
//              (query u32, match u32, inliers u32) in global frame numbers, matched u32,
//              odometry status u8, hypothesis u8, degrade level u32, frames lost before u64
//   2 loop:    query u32, match u32, inliers u32, frame u32, map index u32, pose inliers u32,
//              has pose u8, match_in_query x y yaw f64
//   3 counters (the last one wins): frames u32, the pipeline's statistics (13 x u64), sampler
//              verifications u64, deadline misses u64, decode corrupt u64, camera frames,
//              dropped, corrupt, timeouts u64, mailbox drops u64, checkpoint sequence u64,
//              loops kept out by the loop policy u64 (0 in files written before it)
// The header carries the FNV-1a hashes of the configuration text and of the vocabulary file:
// a resume with other ones is refused.
//
// Capacity: frames and loops up to the main map's (map.max_windows x W frames, map.max_loops
// loops), allocated at init; beyond it frames are not journaled (counted, reported), so a resume
// continues from the last journaled frame.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "demo_outputs.hpp"
#include "lcv/core/record_file.hpp"
#include "lcv/pipeline/pipeline.hpp"

namespace lcv::demo {

/// Counters of a run that a checkpoint keeps (record 3).
struct CheckpointCounters {
  std::uint32_t frames = 0;
  PipelineStatistics statistics;
  std::uint64_t sampler_verifications = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t decode_corrupt = 0;
  std::uint64_t camera_frames = 0;
  std::uint64_t camera_dropped = 0;
  std::uint64_t camera_corrupt = 0;
  std::uint64_t camera_timeouts = 0;
  std::uint64_t mailbox_dropped = 0;
  std::uint64_t sequence = 0;  ///< checkpoints written before this one
};

/// What a checkpoint file holds, read back for --resume.
struct LoadedCheckpoint {
  std::vector<FrameLog> frames;
  std::vector<Pipeline::RestoredFrame> restored;
  std::vector<VerificationLog> verifications;
  std::vector<LoopRecord> loops;
  CheckpointCounters counters;
  bool torn_tail = false;  ///< the file was cut short: its valid records were used
};

class CheckpointJournal {
 public:
  /// Sizes the journal for `max_frames` frames with up to `max_verifications` each and
  /// `max_loops` loops (allocates once).
  [[nodiscard]] Status init(std::uint32_t max_frames, std::uint32_t max_verifications,
                            std::size_t max_loops, std::uint64_t configuration_hash,
                            std::uint64_t vocabulary_hash);
  /// Journals a frame (allocation-free). `verifications`: the frame's, in global numbers.
  void add_frame(const FrameLog& log, const Pipeline::RestoredFrame& restored,
                 const VerificationLog* verifications, std::uint32_t verification_count) noexcept;
  /// Journals the pipeline's loops logged since the last call (allocation-free).
  void add_new_loops(const Pipeline& pipeline) noexcept;
  /// Journals the counters and returns the image to write (valid bytes [0, size)); the header
  /// is copied into `header` (48 bytes) since later records rewrite it in place.
  [[nodiscard]] std::size_t snapshot(const CheckpointCounters& counters,
                                     std::uint8_t* header) noexcept;
  [[nodiscard]] const std::uint8_t* data() const noexcept { return writer_.data(); }
  [[nodiscard]] std::size_t capacity() const noexcept { return writer_.capacity(); }
  [[nodiscard]] std::uint64_t frames_not_journaled() const noexcept { return frames_dropped_; }
  /// Seeds the journal with a resumed run's records (before the first frame).
  void restore(const LoadedCheckpoint& checkpoint, const Pipeline& pipeline) noexcept;

 private:
  RecordWriter writer_;
  std::size_t counters_reserve_ = 0;
  std::size_t loops_journaled_ = 0;
  std::uint64_t frames_dropped_ = 0;
};

/// Writes snapshots on its own thread: request() hands over (size, header) and returns at once;
/// a request while one is being written is merged into the next (counted).
class CheckpointThread {
 public:
  ~CheckpointThread();
  [[nodiscard]] Status start(const CheckpointJournal* journal, std::string path);
  /// Processing thread: asks for the journal's bytes [0, size) to be written.
  void request(std::size_t size, const std::uint8_t* header) noexcept;
  /// Writes the last request now and waits for it (at the end of a run / on a signal).
  [[nodiscard]] Status write_now_and_stop(std::size_t size, const std::uint8_t* header);
  [[nodiscard]] std::uint64_t written() const noexcept { return written_.load(); }
  [[nodiscard]] std::uint64_t failures() const noexcept { return failures_.load(); }
  [[nodiscard]] std::uint64_t merged() const noexcept { return merged_.load(); }
  /// The last failure's message (empty when none).
  [[nodiscard]] std::string last_error() const;

 private:
  Status write(std::size_t size);
  void run();
  const CheckpointJournal* journal_ = nullptr;
  std::string path_;
  std::unique_ptr<std::uint8_t[]> copy_;
  std::thread thread_;
  mutable std::mutex mutex_;  // guards the request below (not taken on the per-frame path when
                              // the thread is writing: try_lock)
  std::condition_variable wake_;
  std::size_t requested_size_ = 0;
  std::uint8_t requested_header_[48] = {};
  bool pending_ = false;
  bool stop_ = false;
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> failures_{0};
  std::atomic<std::uint64_t> merged_{0};
  std::string last_error_;
};

/// Reads `path` (at most `max_bytes`), checks its hashes against the running ones and decodes it.
[[nodiscard]] Status load_checkpoint(const std::string& path, std::uint64_t configuration_hash,
                                     std::uint64_t vocabulary_hash, std::size_t max_bytes,
                                     LoadedCheckpoint* out);

}  // namespace lcv::demo

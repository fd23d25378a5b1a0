#include "lcv/place_recognition/database.hpp"

#include <algorithm>
#include <cmath>
#include <new>

namespace lcv {
namespace {

/// Most postings (ring indices are 32-bit, kNone reserved).
constexpr std::uint64_t kMaxPostings = 0xFFFFFFF0ULL;

/// The better of two results: higher score, then the lower frame index.
bool better(const QueryResult& a, const QueryResult& b) noexcept {
  return a.score > b.score || (a.score == b.score && a.frame < b.frame);
}

}  // namespace

Status Database::init(const DatabaseOptions& options, std::uint32_t word_count) {
  if (options.max_frames == 0 || options.max_entries_per_frame == 0 || word_count == 0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "Database::init: max_frames (%u), max_entries_per_frame (%u) and the "
                         "word count (%u) must be > 0",
                         options.max_frames, options.max_entries_per_frame, word_count);
  }
  const std::uint64_t postings =
      options.max_postings != 0
          ? options.max_postings
          : static_cast<std::uint64_t>(options.max_frames) * options.max_entries_per_frame;
  if (postings < options.max_entries_per_frame || postings > kMaxPostings) {
    return Status::error(StatusCode::kInvalidArgument,
                         "Database::init: max_postings %llu must lie in [max_entries_per_frame "
                         "%u, %llu]",
                         static_cast<unsigned long long>(postings), options.max_entries_per_frame,
                         static_cast<unsigned long long>(kMaxPostings));
  }
  const std::uint64_t blocks = (postings + kPostingsPerBlock - 1) / kPostingsPerBlock +
                               2 * static_cast<std::uint64_t>(word_count) + 1;
  if (blocks >= kNone) {
    return Status::error(StatusCode::kInvalidArgument,
                         "Database::init: %llu posting blocks exceed the 32-bit block index",
                         static_cast<unsigned long long>(blocks));
  }
  blocks_.reset(new (std::nothrow) Block[blocks]);
  lists_.reset(new (std::nothrow) WordList[word_count]);
  frame_words_.reset(new (std::nothrow) WordId[postings]());  // pages touched at init
  frames_.reset(new (std::nothrow) FrameRecord[options.max_frames]);
  scores_.reset(new (std::nothrow) float[options.max_frames]());
  touched_.reset(new (std::nothrow) std::uint32_t[options.max_frames]());
  if (!blocks_ || !lists_ || !frame_words_ || !frames_ || !scores_ || !touched_) {
    blocks_.reset();
    return Status::error(StatusCode::kCapacityExceeded,
                         "Database::init: out of memory for %u frames and %llu postings",
                         options.max_frames, static_cast<unsigned long long>(postings));
  }
  block_count_ = static_cast<std::uint32_t>(blocks);
  options_ = options;
  options_.max_postings = postings;
  word_count_ = word_count;
  posting_capacity_ = static_cast<std::uint32_t>(postings);
  evicted_frames_ = 0;
  clear();
  return Status();
}

void Database::clear() noexcept {
  std::fill(lists_.get(), lists_.get() + word_count_, WordList{});
  for (std::uint32_t b = 0; b < block_count_; ++b) {
    blocks_[b].next = b + 1 < block_count_ ? b + 1 : kNone;
  }
  free_block_ = 0;
  free_blocks_ = block_count_;
  word_start_ = 0;
  posting_used_ = 0;
  oldest_slot_ = 0;
  frame_count_ = 0;
  has_last_frame_ = false;
}

FrameIndex Database::newest_frame() const noexcept {
  return frames_[(oldest_slot_ + frame_count_ - 1) % options_.max_frames].frame;
}

bool Database::contains(FrameIndex frame) const noexcept {
  if (frame_count_ == 0 || frame < oldest_frame() || frame > newest_frame()) {
    return false;
  }
  // Frames are stored in increasing order: binary search over the ring.
  std::uint32_t low = 0;
  std::uint32_t high = frame_count_;
  while (low < high) {
    const std::uint32_t middle = low + (high - low) / 2;
    const FrameIndex value = frames_[(oldest_slot_ + middle) % options_.max_frames].frame;
    if (value == frame) {
      return true;
    }
    if (value < frame) {
      low = middle + 1;
    } else {
      high = middle;
    }
  }
  return false;
}

std::size_t Database::memory_bytes() const noexcept {
  return static_cast<std::size_t>(block_count_) * sizeof(Block) +
         static_cast<std::size_t>(word_count_) * sizeof(WordList) +
         static_cast<std::size_t>(posting_capacity_) * sizeof(WordId) +
         static_cast<std::size_t>(options_.max_frames) *
             (sizeof(FrameRecord) + sizeof(float) + sizeof(std::uint32_t));
}

std::size_t Database::memory_bytes_for(const DatabaseOptions& options,
                                       std::uint32_t word_count) noexcept {
  const double postings = options.max_postings != 0 ? static_cast<double>(options.max_postings)
                                                    : static_cast<double>(options.max_frames) *
                                                          options.max_entries_per_frame;
  const double blocks = postings / kPostingsPerBlock + 2.0 * word_count + 1.0;
  const double bytes = blocks * sizeof(Block) + static_cast<double>(word_count) * sizeof(WordList) +
                       postings * sizeof(WordId) +
                       static_cast<double>(options.max_frames) *
                           (sizeof(FrameRecord) + sizeof(float) + sizeof(std::uint32_t));
  return bytes >= 9e18 ? std::size_t{9} * 1000000000000000000U : static_cast<std::size_t>(bytes);
}

void Database::evict_oldest() noexcept {
  const FrameRecord& record = frames_[oldest_slot_];
  for (std::uint32_t i = 0; i < record.word_count; ++i) {
    const WordId word = frame_words_[(record.first_word + i) % posting_capacity_];
    // The oldest frame's posting is the first of its word's list.
    WordList& list = lists_[word];
    Block& head = blocks_[list.head];
    ++head.begin;
    --list.count;
    if (head.begin == head.end && (head.end == kPostingsPerBlock || list.head != list.tail)) {
      // Block used up: back to the free list. (A partly filled tail block that empties stays,
      // to be filled further.)
      const std::uint32_t freed = list.head;
      list.head = head.next;
      if (list.head == kNone) {
        list.tail = kNone;
      }
      head.next = free_block_;
      free_block_ = freed;
      ++free_blocks_;
    }
  }
  word_start_ = (word_start_ + record.word_count) % posting_capacity_;
  posting_used_ -= record.word_count;
  oldest_slot_ = (oldest_slot_ + 1) % options_.max_frames;
  --frame_count_;
  ++evicted_frames_;
}

std::uint32_t Database::blocks_needed(const BowVector& bow) const noexcept {
  std::uint32_t needed = 0;
  for (std::uint32_t e = 0; e < bow.size(); ++e) {
    const WordList& list = lists_[bow[e].word];
    if (list.tail == kNone || blocks_[list.tail].end == kPostingsPerBlock) {
      ++needed;
    }
  }
  return needed;
}

Status Database::add(FrameIndex frame, const BowVector& bow, double travelled_distance) noexcept {
  if (!blocks_) {
    return Status::error(StatusCode::kFailedPrecondition, "Database::add: call init() first");
  }
  if (has_last_frame_ && frame <= last_frame_) {
    return Status::error(StatusCode::kInvalidArgument,
                         "Database::add: frame %llu is not after the last added frame %llu",
                         static_cast<unsigned long long>(frame),
                         static_cast<unsigned long long>(last_frame_));
  }
  if (bow.size() > options_.max_entries_per_frame) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "Database::add: frame %llu has %u entries, max_entries_per_frame is %u",
                         static_cast<unsigned long long>(frame), bow.size(),
                         options_.max_entries_per_frame);
  }
  for (std::uint32_t e = 0; e < bow.size(); ++e) {
    if (bow[e].word >= word_count_) {
      return Status::error(StatusCode::kOutOfRange,
                           "Database::add: frame %llu has word %u, the vocabulary has %u",
                           static_cast<unsigned long long>(frame), bow[e].word, word_count_);
    }
  }
  while (frame_count_ > 0 &&
         (frame_count_ == options_.max_frames || posting_capacity_ - posting_used_ < bow.size())) {
    evict_oldest();
  }
  // The block pool is sized so that this never evicts more (see the header); kept as a guard.
  while (frame_count_ > 0 && free_blocks_ < blocks_needed(bow)) {
    evict_oldest();
  }
  const std::uint32_t slot = (oldest_slot_ + frame_count_) % options_.max_frames;
  const std::uint32_t first = (word_start_ + posting_used_) % posting_capacity_;
  for (std::uint32_t e = 0; e < bow.size(); ++e) {
    const WordId word = bow[e].word;
    WordList& list = lists_[word];
    if (list.tail == kNone || blocks_[list.tail].end == kPostingsPerBlock) {
      const std::uint32_t fresh = free_block_;
      free_block_ = blocks_[fresh].next;
      --free_blocks_;
      Block& block = blocks_[fresh];
      block.next = kNone;
      block.begin = 0;
      block.end = 0;
      if (list.tail == kNone) {
        list.head = fresh;
      } else {
        blocks_[list.tail].next = fresh;
      }
      list.tail = fresh;
    }
    Block& tail = blocks_[list.tail];
    tail.postings[tail.end] = Posting{slot, bow[e].weight};
    ++tail.end;
    ++list.count;
    frame_words_[(first + e) % posting_capacity_] = word;
  }
  frames_[slot] = FrameRecord{frame, travelled_distance, first, bow.size()};
  posting_used_ += bow.size();
  ++frame_count_;
  has_last_frame_ = true;
  last_frame_ = frame;
  return Status();
}

Status Database::query(const BowVector& bow, const QueryOptions& options, QueryResult* results,
                       std::uint32_t capacity, std::uint32_t* count) noexcept {
  *count = 0;
  last_postings_ = 0;
  last_scored_ = 0;
  if (!blocks_) {
    return Status::error(StatusCode::kFailedPrecondition, "Database::query: call init() first");
  }
  if (capacity < options.max_results) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "Database::query: room for %u results, max_results is %u", capacity,
                         options.max_results);
  }
  // Accumulate sum of min(q_w, f_w) over the posting lists of the query's words.
  std::uint32_t touched = 0;
  std::uint64_t postings = 0;
  const double list_limit = std::max(options.stop_word_fraction * static_cast<double>(frame_count_),
                                     static_cast<double>(options.stop_word_min_frames));
  const bool stop_words = options.stop_word_fraction < 1.0;
  for (std::uint32_t e = 0; e < bow.size(); ++e) {
    const WordId word = bow[e].word;
    if (word >= word_count_) {
      return Status::error(StatusCode::kOutOfRange,
                           "Database::query: word %u, the vocabulary has %u", word, word_count_);
    }
    if (stop_words && static_cast<double>(lists_[word].count) > list_limit) {
      continue;
    }
    const float query_weight = bow[e].weight;
    for (std::uint32_t b = lists_[word].head; b != kNone; b = blocks_[b].next) {
      const Block& block = blocks_[b];
      postings += block.end - block.begin;
      for (std::uint32_t i = block.begin; i < block.end; ++i) {
        const Posting& posting = block.postings[i];
        float& score = scores_[posting.slot];
        if (score == 0.0F) {
          touched_[touched] = posting.slot;
          ++touched;
        }
        score += std::min(query_weight, posting.weight);
      }
    }
  }
  last_postings_ = postings;
  last_scored_ = touched;
  // Keep the best max_results eligible frames in a heap whose front is the worst kept.
  const std::uint32_t newest_slot =
      (oldest_slot_ + frame_count_ + options_.max_frames - 1) % options_.max_frames;
  std::uint32_t kept = 0;
  for (std::uint32_t t = 0; t < touched; ++t) {
    const std::uint32_t slot = touched_[t];
    const float score = scores_[slot];
    scores_[slot] = 0.0F;
    const std::uint32_t age = (newest_slot + options_.max_frames - slot) % options_.max_frames;
    if (age < options.exclude_recent_frames) {
      continue;
    }
    const FrameRecord& record = frames_[slot];
    if (options.exclude_within_distance > 0.0 &&
        std::fabs(options.travelled_distance - record.travelled_distance) <
            options.exclude_within_distance) {
      continue;
    }
    const QueryResult candidate{record.frame, score};
    if (kept < options.max_results) {
      results[kept] = candidate;
      ++kept;
      std::push_heap(results, results + kept, better);
    } else if (options.max_results > 0 && better(candidate, results[0])) {
      std::pop_heap(results, results + kept, better);
      results[kept - 1] = candidate;
      std::push_heap(results, results + kept, better);
    }
  }
  std::sort_heap(results, results + kept, better);
  *count = kept;
  return Status();
}

}  // namespace lcv

#include "lcv/place_recognition/bow_vector.hpp"

#include <algorithm>
#include <new>

namespace lcv {

Status BowVector::init(std::uint32_t capacity) {
  if (capacity == 0) {
    return Status::error(StatusCode::kInvalidArgument, "BowVector::init: capacity must be > 0");
  }
  entries_.reset(new (std::nothrow) BowEntry[capacity]);
  scratch_.reset(new (std::nothrow) WordId[capacity]);
  if (!entries_ || !scratch_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "BowVector::init: out of memory for %u entries", capacity);
  }
  capacity_ = capacity;
  size_ = 0;
  return Status();
}

Status BowVector::assign_words(const WordId* words, std::uint32_t count, const float* idf,
                               std::uint32_t word_count) noexcept {
  size_ = 0;
  if (count > capacity_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "BowVector::assign_words: %u words exceed the capacity %u", count,
                         capacity_);
  }
  if (words != scratch_.get()) {
    std::copy(words, words + count, scratch_.get());
  }
  std::sort(scratch_.get(), scratch_.get() + count);
  double total = 0.0;
  std::uint32_t i = 0;
  while (i < count) {
    const WordId word = scratch_[i];
    std::uint32_t end = i + 1;
    while (end < count && scratch_[end] == word) {
      ++end;
    }
    if (word >= word_count) {
      size_ = 0;
      return Status::error(StatusCode::kOutOfRange,
                           "BowVector::assign_words: word %u is not below the word count %u", word,
                           word_count);
    }
    const float weight = static_cast<float>(end - i) * idf[word];
    if (weight > 0.0F) {
      entries_[size_] = BowEntry{word, weight};
      ++size_;
      total += static_cast<double>(weight);
    }
    i = end;
  }
  if (total > 0.0) {
    const auto inverse = static_cast<float>(1.0 / total);
    for (std::uint32_t e = 0; e < size_; ++e) {
      entries_[e].weight *= inverse;
    }
  }
  return Status();
}

Status BowVector::assign_entries(const BowEntry* entries, std::uint32_t count) noexcept {
  size_ = 0;
  if (count > capacity_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "BowVector::assign_entries: %u entries exceed the capacity %u", count,
                         capacity_);
  }
  double total = 0.0;
  for (std::uint32_t e = 0; e < count; ++e) {
    if (!(entries[e].weight > 0.0F) || (e > 0 && entries[e].word <= entries[e - 1].word)) {
      return Status::error(StatusCode::kInvalidArgument,
                           "BowVector::assign_entries: entry %u (word %u) is not strictly "
                           "increasing in word with a positive weight",
                           e, entries[e].word);
    }
    total += static_cast<double>(entries[e].weight);
  }
  const auto inverse = static_cast<float>(1.0 / total);
  for (std::uint32_t e = 0; e < count; ++e) {
    entries_[e] = BowEntry{entries[e].word, entries[e].weight * inverse};
  }
  size_ = count;
  return Status();
}

float l1_score(const BowVector& a, const BowVector& b) noexcept {
  float score = 0.0F;
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i].word < b[j].word) {
      ++i;
    } else if (b[j].word < a[i].word) {
      ++j;
    } else {
      score += std::min(a[i].weight, b[j].weight);
      ++i;
      ++j;
    }
  }
  return score;
}

}  // namespace lcv

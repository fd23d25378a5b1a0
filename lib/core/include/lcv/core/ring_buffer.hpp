// RingBuffer: fixed-capacity FIFO whose elements are addressed by a monotonically increasing
// sequence number, for the constraint store, the frame store and every per-frame history.
//
// Contract
// - Capacity is fixed: either in the type (InlineRingBuffer<T, N>, storage a member, no heap) or at
//   init (RingBuffer<T>::init(capacity), one allocation, the only one it ever makes).
// - push() never fails and never allocates: when the buffer is full it overwrites the oldest
// element
//   and reports that it did (PushResult::overwritten, overwritten_sequence) and counts it
//   (overwritten_count()). That is the documented overwrite rule: oldest first.
// - The n-th element ever pushed has sequence number n (starting at 0). The buffer holds the
//   sequence numbers [oldest_sequence(), next_sequence()); contains(seq) says whether seq is still
//   held. Sequence numbers are 64-bit: they do not wrap in the life of a robot.
// - All operations are O(1). T must be default-constructible and copy- or move-assignable: slots
// are
//   constructed once at init and assigned on push (no per-push construction).
// - RingBufferBase<T> is the capacity-free interface, so that APIs need not be templated on N.
//
// Model: ETL etl::circular_buffer / icircular_buffer.
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>

#include "lcv/core/status.hpp"

namespace lcv {

/// What push() did.
struct PushResult {
  std::uint64_t sequence = 0;              ///< sequence number given to the pushed element
  bool overwritten = false;                ///< true when the oldest element was overwritten
  std::uint64_t overwritten_sequence = 0;  ///< its sequence number (valid when overwritten)
};

template <typename T>
class RingBufferBase {
 public:
  RingBufferBase(const RingBufferBase&) = delete;
  RingBufferBase& operator=(const RingBufferBase&) = delete;

  /// Appends `value`; overwrites the oldest element when full. Never allocates.
  PushResult push(const T& value) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    PushResult result = make_room();
    slots_[slot_of(result.sequence)] = value;
    return result;
  }
  PushResult push(T&& value) noexcept(std::is_nothrow_move_assignable_v<T>) {
    PushResult result = make_room();
    slots_[slot_of(result.sequence)] = std::move(value);
    return result;
  }

  /// Removes the oldest element. Precondition: !empty().
  void pop_oldest() noexcept {
    assert(!empty());
    ++oldest_;
  }

  /// Forgets every element; sequence numbers keep increasing.
  void clear() noexcept { oldest_ = next_; }

  /// True when `sequence` is still held.
  [[nodiscard]] bool contains(std::uint64_t sequence) const noexcept {
    return sequence >= oldest_ && sequence < next_;
  }

  /// The element with `sequence`. Precondition: contains(sequence).
  [[nodiscard]] T& at(std::uint64_t sequence) noexcept {
    assert(contains(sequence));
    return slots_[slot_of(sequence)];
  }
  [[nodiscard]] const T& at(std::uint64_t sequence) const noexcept {
    assert(contains(sequence));
    return slots_[slot_of(sequence)];
  }
  /// The element with `sequence`, or nullptr when it is no longer (or not yet) held.
  [[nodiscard]] T* find(std::uint64_t sequence) noexcept {
    return contains(sequence) ? &slots_[slot_of(sequence)] : nullptr;
  }
  [[nodiscard]] const T* find(std::uint64_t sequence) const noexcept {
    return contains(sequence) ? &slots_[slot_of(sequence)] : nullptr;
  }

  /// Oldest and newest elements. Precondition: !empty().
  [[nodiscard]] T& oldest() noexcept { return at(oldest_); }
  [[nodiscard]] const T& oldest() const noexcept { return at(oldest_); }
  [[nodiscard]] T& newest() noexcept { return at(next_ - 1); }
  [[nodiscard]] const T& newest() const noexcept { return at(next_ - 1); }

  /// Sequence number of the oldest held element (== next_sequence() when empty).
  [[nodiscard]] std::uint64_t oldest_sequence() const noexcept { return oldest_; }
  /// Sequence number the next push will get (== number of elements ever pushed).
  [[nodiscard]] std::uint64_t next_sequence() const noexcept { return next_; }

  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(next_ - oldest_);
  }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] bool empty() const noexcept { return next_ == oldest_; }
  [[nodiscard]] bool full() const noexcept { return size() == capacity_; }
  /// How many elements push() has overwritten since construction.
  [[nodiscard]] std::uint64_t overwritten_count() const noexcept { return overwritten_; }

 protected:
  RingBufferBase() noexcept = default;
  ~RingBufferBase() = default;

  void attach(T* slots, std::size_t capacity) noexcept {
    slots_ = slots;
    capacity_ = capacity;
    oldest_ = 0;
    next_ = 0;
    overwritten_ = 0;
  }

 private:
  [[nodiscard]] std::size_t slot_of(std::uint64_t sequence) const noexcept {
    return static_cast<std::size_t>(sequence % capacity_);
  }

  PushResult make_room() noexcept {
    assert(capacity_ > 0 && "RingBuffer used before init");
    PushResult result;
    result.sequence = next_;
    if (full()) {
      result.overwritten = true;
      result.overwritten_sequence = oldest_;
      ++oldest_;
      ++overwritten_;
    }
    ++next_;
    return result;
  }

  T* slots_ = nullptr;
  std::size_t capacity_ = 0;
  std::uint64_t oldest_ = 0;
  std::uint64_t next_ = 0;
  std::uint64_t overwritten_ = 0;
};

/// Ring buffer whose capacity comes from the configuration: init() allocates the storage once.
template <typename T>
class RingBuffer : public RingBufferBase<T> {
 public:
  RingBuffer() noexcept = default;

  /// Allocates `capacity` slots (the only allocation). May be called again to re-initialise,
  /// which forgets every element and resets the sequence numbers.
  Status init(std::size_t capacity) {
    if (capacity == 0) {
      return Status::error(StatusCode::kInvalidArgument, "RingBuffer capacity must be at least 1");
    }
    storage_.reset(new (std::nothrow) T[capacity]());  // value-initialised: pages touched at init
    if (!storage_) {
      return Status::error(StatusCode::kCapacityExceeded,
                           "RingBuffer: cannot allocate %zu slots of %zu bytes", capacity,
                           sizeof(T));
    }
    this->attach(storage_.get(), capacity);
    return Status();
  }

  /// Bytes of storage held (capacity * sizeof(T)).
  [[nodiscard]] std::size_t storage_bytes() const noexcept { return this->capacity() * sizeof(T); }

 private:
  std::unique_ptr<T[]> storage_;
};

/// Ring buffer with its capacity in the type and its storage as a member: no heap at all.
template <typename T, std::size_t N>
class InlineRingBuffer : public RingBufferBase<T> {
  static_assert(N > 0, "InlineRingBuffer needs a capacity of at least 1");

 public:
  InlineRingBuffer() noexcept { this->attach(slots_, N); }

 private:
  T slots_[N] = {};
};

}  // namespace lcv

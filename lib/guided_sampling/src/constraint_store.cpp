#include "lcv/guided_sampling/constraint_store.hpp"

#include <limits>

namespace lcv {

Status ConstraintStore::init(std::size_t capacity, std::size_t verified_history) {
  if (capacity == 0 || verified_history == 0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "ConstraintStore: capacity (%zu) and verified history (%zu) must be >= 1",
                         capacity, verified_history);
  }
  if (capacity > std::numeric_limits<std::uint32_t>::max()) {
    return Status::error(StatusCode::kOutOfRange,
                         "ConstraintStore: capacity %zu exceeds 2^32 - 1 constraints", capacity);
  }
  LCV_RETURN_IF_ERROR(ring_.init(capacity));
  LCV_RETURN_IF_ERROR(held_pairs_.init(capacity));
  LCV_RETURN_IF_ERROR(unverified_.init(capacity));
  LCV_RETURN_IF_ERROR(matched_.init(capacity));
  LCV_RETURN_IF_ERROR(verified_keys_.init(verified_history));
  LCV_RETURN_IF_ERROR(verified_pairs_.init(verified_history));
  refused_verified_ = 0;
  return Status();
}

ConstraintStore::AddResult ConstraintStore::add(std::uint32_t query, std::uint32_t match,
                                                float score, ConstraintOrigin origin) {
  AddResult result;
  const std::uint64_t key = pair_key(query, match);
  if (const ConstraintId* held = held_pairs_.find(key)) {
    result.id = *held;
    return result;
  }
  if (verified_pairs_.contains(key)) {
    ++refused_verified_;
    return result;
  }
  // Make room first: the overwritten constraint leaves the pair index and the sets.
  if (ring_.full()) {
    const Constraint& oldest = ring_.oldest();
    const std::size_t slot = slot_of(ring_.oldest_sequence());
    held_pairs_.erase(pair_key(oldest.query, oldest.match));
    unverified_.reset(slot);
    matched_.reset(slot);
    result.overwrote = true;
  }
  Constraint constraint;
  constraint.query = query;
  constraint.match = match;
  constraint.score = score;
  constraint.origin = origin;
  const PushResult pushed = ring_.push(constraint);
  // The index has room: it holds at most `capacity` keys and one was just erased when full.
  const bool indexed = held_pairs_.insert(key, pushed.sequence);
  (void)indexed;
  unverified_.set(slot_of(pushed.sequence));
  result.id = pushed.sequence;
  result.added = true;
  return result;
}

ConstraintId ConstraintStore::find_pair(std::uint32_t query, std::uint32_t match) const noexcept {
  const ConstraintId* held = held_pairs_.find(pair_key(query, match));
  return held != nullptr ? *held : kNone;
}

bool ConstraintStore::was_verified(std::uint32_t query, std::uint32_t match) const noexcept {
  return verified_pairs_.contains(pair_key(query, match));
}

void ConstraintStore::record_verification(ConstraintId id, std::uint32_t inliers,
                                          bool matched) noexcept {
  Constraint& constraint = ring_.at(id);
  constraint.inliers =
      static_cast<std::uint16_t>(inliers > std::numeric_limits<std::uint16_t>::max()
                                     ? std::numeric_limits<std::uint16_t>::max()
                                     : inliers);
  constraint.state = matched ? ConstraintState::kMatched : ConstraintState::kRejected;
  const std::size_t slot = slot_of(id);
  unverified_.reset(slot);
  if (matched) {
    matched_.set(slot);
  }
  remember_verified(pair_key(constraint.query, constraint.match));
}

void ConstraintStore::count_consideration(ConstraintId id) noexcept {
  Constraint& constraint = ring_.at(id);
  if (constraint.times_considered < std::numeric_limits<std::uint16_t>::max()) {
    ++constraint.times_considered;
  }
}

void ConstraintStore::remember_verified(std::uint64_t key) noexcept {
  if (verified_keys_.full()) {
    verified_pairs_.erase(verified_keys_.oldest());
  }
  verified_keys_.push(key);
  const bool remembered = verified_pairs_.insert(key, 1);
  (void)remembered;  // room was made above
}

ConstraintId ConstraintStore::id_of_slot(std::size_t slot) const noexcept {
  // The held ids are [oldest, next); exactly one of them maps to `slot`.
  const ConstraintId oldest = ring_.oldest_sequence();
  const std::size_t oldest_slot = slot_of(oldest);
  const std::size_t offset =
      slot >= oldest_slot ? slot - oldest_slot : slot + ring_.capacity() - oldest_slot;
  return oldest + offset;
}

ConstraintId ConstraintStore::select_unverified(std::size_t k) const noexcept {
  const std::size_t slot = unverified_.select(k);
  return slot == BitSet::kNone ? kNone : id_of_slot(slot);
}

ConstraintId ConstraintStore::select_matched(std::size_t k) const noexcept {
  const std::size_t slot = matched_.select(k);
  return slot == BitSet::kNone ? kNone : id_of_slot(slot);
}

std::size_t ConstraintStore::storage_bytes() const noexcept {
  return ring_.storage_bytes() + held_pairs_.storage_bytes() + unverified_.storage_bytes() +
         matched_.storage_bytes() + verified_keys_.storage_bytes() +
         verified_pairs_.storage_bytes();
}

}  // namespace lcv

// RankedIndex: the hypotheses of the pool ordered by a counter (times sampled, importance weight),
// for the BF rule (the least-sampled hypothesis) and the DF rule (draw from the upper half by
// importance weight) without sorting per draw.
//
// Contract
// - Holds up to `capacity` slots (hypothesis slots of the pool), each with a 32-bit key, ordered by
//   key ascending. at(0) has the smallest key, at(size() - 1) the largest.
// - increment(slot) adds 1 to a key in O(log size): the slot swaps with the last slot of its
//   equal-key run, then its key grows, which keeps the order. Ties keep a deterministic order.
// - insert(slot, key) and remove(slot) move O(size) entries: they happen once per window.
// - init allocates; nothing else does.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/status.hpp"

namespace lcv {

class RankedIndex {
 public:
  static constexpr std::uint32_t kAbsent = ~std::uint32_t{0};

  Status init(std::size_t capacity);

  /// Adds `slot` (not held) with `key`. Precondition: slot < capacity.
  void insert(std::uint32_t slot, std::uint32_t key) noexcept;
  /// Removes a held `slot`.
  void remove(std::uint32_t slot) noexcept;
  /// key(slot) += 1.
  void increment(std::uint32_t slot) noexcept;

  [[nodiscard]] bool contains(std::uint32_t slot) const noexcept {
    return position_[slot] != kAbsent;
  }
  [[nodiscard]] std::uint32_t key(std::uint32_t slot) const noexcept { return key_[slot]; }
  /// The slot at rank `position` (0 = smallest key).
  [[nodiscard]] std::uint32_t at(std::size_t position) const noexcept { return order_[position]; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }

 private:
  std::unique_ptr<std::uint32_t[]> order_;     // slots by ascending key
  std::unique_ptr<std::uint32_t[]> position_;  // slot -> index in order_, or kAbsent
  std::unique_ptr<std::uint32_t[]> key_;       // slot -> key
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
};

}  // namespace lcv

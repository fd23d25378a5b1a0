#include "lcv/guided_sampling/ranked_index.hpp"

#include <new>

namespace lcv {

Status RankedIndex::init(std::size_t capacity) {
  order_.reset(new (std::nothrow) std::uint32_t[capacity]());  // pages touched at init
  position_.reset(new (std::nothrow) std::uint32_t[capacity]);
  key_.reset(new (std::nothrow) std::uint32_t[capacity]());
  if (!order_ || !position_ || !key_) {
    return Status::error(StatusCode::kCapacityExceeded, "RankedIndex: cannot allocate %zu slots",
                         capacity);
  }
  for (std::size_t i = 0; i < capacity; ++i) {
    position_[i] = kAbsent;
  }
  capacity_ = capacity;
  size_ = 0;
  return Status();
}

void RankedIndex::insert(std::uint32_t slot, std::uint32_t key) noexcept {
  // Insert after every key <= `key`: a new entry ranks last among its equals.
  std::size_t index = size_;
  while (index > 0 && key_[order_[index - 1]] > key) {
    order_[index] = order_[index - 1];
    position_[order_[index]] = static_cast<std::uint32_t>(index);
    --index;
  }
  order_[index] = slot;
  position_[slot] = static_cast<std::uint32_t>(index);
  key_[slot] = key;
  ++size_;
}

void RankedIndex::remove(std::uint32_t slot) noexcept {
  std::size_t index = position_[slot];
  for (; index + 1 < size_; ++index) {
    order_[index] = order_[index + 1];
    position_[order_[index]] = static_cast<std::uint32_t>(index);
  }
  position_[slot] = kAbsent;
  --size_;
}

void RankedIndex::increment(std::uint32_t slot) noexcept {
  const std::uint32_t key = key_[slot];
  // Last index of the run of entries equal to `key` (binary search over the ascending order).
  std::size_t low = position_[slot];
  std::size_t high = size_;  // first index with a larger key lies in (low, high]
  while (low + 1 < high) {
    const std::size_t middle = low + (high - low) / 2;
    if (key_[order_[middle]] == key) {
      low = middle;
    } else {
      high = middle;
    }
  }
  const std::size_t from = position_[slot];
  const std::uint32_t other = order_[low];
  order_[from] = other;
  position_[other] = static_cast<std::uint32_t>(from);
  order_[low] = slot;
  position_[slot] = static_cast<std::uint32_t>(low);
  key_[slot] = key + 1;
}

}  // namespace lcv

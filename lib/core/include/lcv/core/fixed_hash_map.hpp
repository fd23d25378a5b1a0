// FixedHashMap<Value>: a hash map from 64-bit keys to values with a capacity fixed at init, for
// lookups such as "is the pair (i, j) already in the constraint store?".
//
// Contract
// - init(max_entries) allocates a table of the next power of two >= 2 * max_entries slots (load
//   factor <= 0.5), the only allocation. insert() refuses (returns false) beyond max_entries.
// - Open addressing with linear probing and backward-shift deletion (no tombstones), so the cost of
//   find/insert/erase stays bounded by the probe length at load <= 0.5 whatever the history of
//   inserts and erases (expected < 2.5 probes for hits, < 8.5 for misses; Knuth, TAOCP vol.
//   3, 6.4).
// - Keys are any 64-bit value; the hash is a fixed 64-bit mixer (SplitMix64 finaliser), so the
//   layout and iteration order are the same on every platform and run (no pointer-derived order).
// - Value must be trivially copyable.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>

#include "lcv/core/status.hpp"

namespace lcv {

/// Fixed 64-bit mixer (the SplitMix64 finaliser of Steele, Lea and Flood, OOPSLA 2014).
[[nodiscard]] inline std::uint64_t mix64(std::uint64_t x) noexcept {
  x ^= x >> 30U;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27U;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31U;
  return x;
}

template <typename Value>
class FixedHashMap {
  static_assert(std::is_trivially_copyable_v<Value>,
                "FixedHashMap values must be trivially copyable");

 public:
  FixedHashMap() noexcept = default;

  /// The one key value that cannot be stored: it marks free slots.
  static constexpr std::uint64_t kEmptyKey = ~std::uint64_t{0};

  /// Allocates room for `max_entries` entries. Calling it again re-initialises (empties) the map.
  Status init(std::size_t max_entries) {
    std::size_t slots = 2;
    while (slots * 3 < max_entries * 4) {
      slots *= 2;
    }
    keys_.reset(new (std::nothrow) std::uint64_t[slots]);
    values_.reset(new (std::nothrow) Value[slots]());  // value-initialised: pages touched at init
    if (!keys_ || !values_) {
      return Status::error(StatusCode::kCapacityExceeded, "FixedHashMap: cannot allocate %zu slots",
                           slots);
    }
    mask_ = slots - 1;
    max_entries_ = max_entries;
    clear();
    return Status();
  }

  /// Inserts or overwrites. Returns false, changing nothing, when the key is new and the map holds
  /// max_entries entries already, or when key == kEmptyKey.
  [[nodiscard]] bool insert(std::uint64_t key, const Value& value) noexcept {
    if (key == kEmptyKey || !keys_) {
      return false;
    }
    std::size_t slot = home(key);
    while (keys_[slot] != kEmptyKey) {
      if (keys_[slot] == key) {
        values_[slot] = value;
        return true;
      }
      slot = (slot + 1) & mask_;
    }
    if (size_ == max_entries_) {
      return false;
    }
    keys_[slot] = key;
    values_[slot] = value;
    ++size_;
    return true;
  }

  /// The value of `key`, or nullptr.
  [[nodiscard]] const Value* find(std::uint64_t key) const noexcept {
    const std::size_t slot = locate(key);
    return slot == kAbsent ? nullptr : &values_[slot];
  }
  [[nodiscard]] Value* find(std::uint64_t key) noexcept {
    const std::size_t slot = locate(key);
    return slot == kAbsent ? nullptr : &values_[slot];
  }
  [[nodiscard]] bool contains(std::uint64_t key) const noexcept { return locate(key) != kAbsent; }

  /// Removes `key`; returns false when it was absent.
  bool erase(std::uint64_t key) noexcept {
    std::size_t hole = locate(key);
    if (hole == kAbsent) {
      return false;
    }
    // Backward-shift deletion: move later members of the probe run into the hole when their home
    // slot does not lie cyclically in (hole, slot].
    std::size_t slot = (hole + 1) & mask_;
    while (keys_[slot] != kEmptyKey) {
      const std::size_t home_slot = home(keys_[slot]);
      const bool stays = ((slot - home_slot) & mask_) < ((slot - hole) & mask_);
      if (!stays) {
        keys_[hole] = keys_[slot];
        values_[hole] = values_[slot];
        hole = slot;
      }
      slot = (slot + 1) & mask_;
    }
    keys_[hole] = kEmptyKey;
    --size_;
    return true;
  }

  void clear() noexcept {
    if (keys_) {
      for (std::size_t i = 0; i <= mask_; ++i) {
        keys_[i] = kEmptyKey;
      }
    }
    size_ = 0;
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t max_entries() const noexcept { return max_entries_; }
  [[nodiscard]] std::size_t slot_count() const noexcept { return keys_ ? mask_ + 1 : 0; }
  [[nodiscard]] std::size_t storage_bytes() const noexcept {
    return slot_count() * (sizeof(std::uint64_t) + sizeof(Value));
  }

 private:
  static constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);

  [[nodiscard]] std::size_t home(std::uint64_t key) const noexcept {
    return static_cast<std::size_t>(mix64(key)) & mask_;
  }
  [[nodiscard]] std::size_t locate(std::uint64_t key) const noexcept {
    if (!keys_ || key == kEmptyKey) {
      return kAbsent;
    }
    std::size_t slot = home(key);
    while (keys_[slot] != kEmptyKey) {
      if (keys_[slot] == key) {
        return slot;
      }
      slot = (slot + 1) & mask_;
    }
    return kAbsent;
  }

  std::unique_ptr<std::uint64_t[]> keys_;
  std::unique_ptr<Value[]> values_;
  std::size_t mask_ = 0;
  std::size_t max_entries_ = 0;
  std::size_t size_ = 0;
};

}  // namespace lcv

// Arena: a bump allocator for init-time allocation. One block is reserved once; components carve
// their fixed-size storage from it during init, and nothing is freed until the arena is reset or
// destroyed. This makes the memory budget of a configuration one number (used()) and keeps the
// per-frame phase free of heap calls.
//
// Contract
// - init(bytes) (or attach(buffer, bytes) over caller-owned memory) is the only allocation.
// - allocate() returns nullptr when the request does not fit; it never falls back to the heap.
// - allocate_array<T>(n) value-initialises n objects. Only trivially destructible T are allowed,
//   because the arena runs no destructors.
// - Not thread-safe; meant to be used from the init phase of one owner.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>

#include "lcv/core/status.hpp"

namespace lcv {

class Arena {
 public:
  Arena() noexcept = default;
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  /// Reserves `capacity_bytes` from the heap (the only allocation).
  Status init(std::size_t capacity_bytes);
  /// Uses caller-owned memory instead of the heap (e.g. a static buffer on a board).
  void attach(void* buffer, std::size_t capacity_bytes) noexcept;

  /// `bytes` bytes aligned to `alignment` (a power of two), or nullptr when they do not fit.
  [[nodiscard]] void* allocate(std::size_t bytes, std::size_t alignment) noexcept;

  /// `count` value-initialised objects of T, or nullptr when they do not fit.
  template <typename T>
  [[nodiscard]] T* allocate_array(std::size_t count) noexcept {
    static_assert(std::is_trivially_destructible_v<T>,
                  "Arena runs no destructors: only trivially destructible types");
    if (count != 0 && count > static_cast<std::size_t>(-1) / sizeof(T)) {
      return nullptr;
    }
    void* memory = allocate(count * sizeof(T), alignof(T));
    if (memory == nullptr) {
      return nullptr;
    }
    T* objects = static_cast<T*>(memory);
    for (std::size_t i = 0; i < count; ++i) {
      new (objects + i) T();
    }
    return objects;
  }

  /// Forgets every allocation (the memory is reused by later allocations).
  void reset() noexcept { used_ = 0; }

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::size_t used() const noexcept { return used_; }
  [[nodiscard]] std::size_t remaining() const noexcept { return capacity_ - used_; }
  /// Largest used() ever reached: the budget a configuration really needs.
  [[nodiscard]] std::size_t high_water_mark() const noexcept { return high_water_mark_; }

 private:
  std::unique_ptr<unsigned char[]> owned_;
  unsigned char* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  std::size_t high_water_mark_ = 0;
};

}  // namespace lcv

// AllocationGuard: counts heap allocations inside a scope, so that a test can assert that a
// per-frame step allocated nothing.
//
//   lcv::test::AllocationGuard guard;
//   engine.step(...);
//   EXPECT_EQ(guard.allocations(), 0u);
//
// How it counts: the test executable replaces malloc, calloc, realloc, free, posix_memalign,
// aligned_alloc, memalign and every form of operator new/delete, forwarding to glibc's allocator.
// Being defined in the executable, these replacements interpose for every shared library too
// (OpenCV, SuiteSparse, libstdc++), on x86-64 and aarch64 (qemu) alike. Under AddressSanitizer,
// which owns malloc itself, the guard counts through the sanitizer's allocation hooks instead.
//
// The counters are global and atomic: allocations on any thread count. A guard reports the
// difference between the counters now and at its construction, so guards nest.
// Linking tests/support (an object library) into a test executable is all it takes.
#pragma once

#include <cstdint>

namespace lcv::test {

struct AllocationCounts {
  std::uint64_t allocations = 0;  ///< malloc, calloc, aligned allocations, operator new
  std::uint64_t reallocations = 0;
  std::uint64_t deallocations = 0;  ///< free of a non-null pointer, operator delete
  std::uint64_t bytes = 0;          ///< bytes requested by allocations and reallocations
};

/// Counts since the process started.
AllocationCounts allocation_counts_now() noexcept;

/// True when allocations are being counted in this build (false would make every guard useless,
/// so tests assert it).
bool allocation_counting_active() noexcept;

class AllocationGuard {
 public:
  AllocationGuard() noexcept : start_(allocation_counts_now()) {}

  /// Heap allocations and reallocations since construction.
  [[nodiscard]] std::uint64_t allocations() const noexcept {
    const AllocationCounts now = allocation_counts_now();
    return (now.allocations - start_.allocations) + (now.reallocations - start_.reallocations);
  }
  [[nodiscard]] std::uint64_t deallocations() const noexcept {
    return allocation_counts_now().deallocations - start_.deallocations;
  }
  [[nodiscard]] std::uint64_t bytes() const noexcept {
    return allocation_counts_now().bytes - start_.bytes;
  }
  /// Starts counting afresh from now.
  void restart() noexcept { start_ = allocation_counts_now(); }

 private:
  AllocationCounts start_;
};

}  // namespace lcv::test

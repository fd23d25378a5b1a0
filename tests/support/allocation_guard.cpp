#include "allocation_guard.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace lcv::test {
namespace {

std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_reallocations{0};
std::atomic<std::uint64_t> g_deallocations{0};
std::atomic<std::uint64_t> g_bytes{0};
std::atomic<bool> g_active{false};

inline void count_allocation(std::size_t bytes) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(bytes, std::memory_order_relaxed);
}
inline void count_deallocation() noexcept {
  g_deallocations.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

AllocationCounts allocation_counts_now() noexcept {
  AllocationCounts counts;
  counts.allocations = g_allocations.load(std::memory_order_relaxed);
  counts.reallocations = g_reallocations.load(std::memory_order_relaxed);
  counts.deallocations = g_deallocations.load(std::memory_order_relaxed);
  counts.bytes = g_bytes.load(std::memory_order_relaxed);
  return counts;
}

bool allocation_counting_active() noexcept {
  return g_active.load(std::memory_order_relaxed);
}

}  // namespace lcv::test

#if defined(__SANITIZE_ADDRESS__)
// ---- AddressSanitizer build: count through the sanitizer's hooks (ASan owns malloc). ----
// Declared by the sanitizer runtime (compiler-rt sanitizer/allocator_interface.h, which GCC does
// not install); exported by libasan.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {

void on_malloc(const volatile void* pointer, std::size_t size) {
  if (pointer != nullptr) {
    lcv::test::count_allocation(size);
  }
}
void on_free(const volatile void* pointer) {
  if (pointer != nullptr) {
    lcv::test::count_deallocation();
  }
}

struct InstallHooks {
  InstallHooks() noexcept {
    lcv::test::g_active.store(__sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0);
  }
};
const InstallHooks g_install_hooks;

}  // namespace

#else
// ---- Normal build: replace the C allocation functions and forward to glibc. ----
extern "C" {
void* __libc_malloc(std::size_t size);  // NOLINT(bugprone-reserved-identifier)
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void __libc_free(void* pointer);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  lcv::test::count_allocation(size);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  lcv::test::count_allocation(count * size);
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  if (pointer == nullptr) {
    lcv::test::count_allocation(size);
  } else if (size == 0) {
    lcv::test::count_deallocation();
  } else {
    lcv::test::g_reallocations.fetch_add(1, std::memory_order_relaxed);
    lcv::test::g_bytes.fetch_add(size, std::memory_order_relaxed);
  }
  return __libc_realloc(pointer, size);
}
void free(void* pointer) {
  if (pointer != nullptr) {
    lcv::test::count_deallocation();
  }
  __libc_free(pointer);
}
void* memalign(std::size_t alignment, std::size_t size) {
  lcv::test::count_allocation(size);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  lcv::test::count_allocation(size);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) {
    return EINVAL;
  }
  lcv::test::count_allocation(size);
  void* memory = __libc_memalign(alignment, size);
  if (memory == nullptr) {
    return ENOMEM;
  }
  *pointer = memory;
  return 0;
}
void* valloc(std::size_t size) {
  lcv::test::count_allocation(size);
  return __libc_memalign(4096, size);
}
}  // extern "C"

namespace {
struct MarkActive {
  MarkActive() noexcept { lcv::test::g_active.store(true); }
};
const MarkActive g_mark_active;
}  // namespace

// operator new/delete: libstdc++'s versions call malloc/free and would be counted already, but a
// library could bring its own; replacing them here makes sure every form goes through the counter.
namespace {
void* counted_new(std::size_t size) {
  for (;;) {
    void* memory = malloc(size == 0 ? 1 : size);
    if (memory != nullptr) {
      return memory;
    }
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) {
      throw std::bad_alloc();
    }
    handler();
  }
}
void* counted_new_aligned(std::size_t size, std::align_val_t alignment) {
  auto align = static_cast<std::size_t>(alignment);
  if (align < sizeof(void*)) {
    align = sizeof(void*);
  }
  for (;;) {
    void* memory = nullptr;
    if (posix_memalign(&memory, align, size == 0 ? 1 : size) == 0) {
      return memory;
    }
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) {
      throw std::bad_alloc();
    }
    handler();
  }
}
}  // namespace

void* operator new(std::size_t size) {
  return counted_new(size);
}
void* operator new[](std::size_t size) {
  return counted_new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return counted_new_aligned(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return counted_new_aligned(size, alignment);
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  void* memory = nullptr;
  const auto align = static_cast<std::size_t>(alignment);
  return posix_memalign(&memory, align < sizeof(void*) ? sizeof(void*) : align,
                        size == 0 ? 1 : size) == 0
             ? memory
             : nullptr;
}
void* operator new[](std::size_t size, std::align_val_t alignment,
                     const std::nothrow_t& tag) noexcept {
  return operator new(size, alignment, tag);
}
void operator delete(void* pointer) noexcept {
  free(pointer);
}
void operator delete[](void* pointer) noexcept {
  free(pointer);
}
void operator delete(void* pointer, std::size_t) noexcept {
  free(pointer);
}
void operator delete[](void* pointer, std::size_t) noexcept {
  free(pointer);
}
void operator delete(void* pointer, const std::nothrow_t&) noexcept {
  free(pointer);
}
void operator delete[](void* pointer, const std::nothrow_t&) noexcept {
  free(pointer);
}
void operator delete(void* pointer, std::align_val_t) noexcept {
  free(pointer);
}
void operator delete[](void* pointer, std::align_val_t) noexcept {
  free(pointer);
}
void operator delete(void* pointer, std::size_t, std::align_val_t) noexcept {
  free(pointer);
}
void operator delete[](void* pointer, std::size_t, std::align_val_t) noexcept {
  free(pointer);
}
void operator delete(void* pointer, std::align_val_t, const std::nothrow_t&) noexcept {
  free(pointer);
}
void operator delete[](void* pointer, std::align_val_t, const std::nothrow_t&) noexcept {
  free(pointer);
}
#endif

#include "lcv/pose_graph/suitesparse_allocator.hpp"

#include <SuiteSparse_config.h>
#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "block_cache.hpp"

namespace lcv::pose_graph {

namespace detail {
namespace {

thread_local BlockCache* t_active_cache = nullptr;

std::atomic<std::uint64_t> g_requests{0};
std::atomic<std::uint64_t> g_heap_allocations{0};
std::atomic<std::uint64_t> g_cache_hits{0};
std::atomic<std::uint64_t> g_frees{0};

void* allocate(std::size_t size) noexcept {
  BlockCache* cache = t_active_cache;
  if (cache != nullptr) {
    void* pointer = cache->take(size);
    if (pointer != nullptr) {
      g_cache_hits.fetch_add(1, std::memory_order_relaxed);
      return pointer;
    }
  }
  g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  void* pointer = std::malloc(size);
  if (pointer != nullptr && cache != nullptr) {
    cache->record(pointer, size);
  }
  return pointer;
}

void* hook_malloc(std::size_t size) {
  g_requests.fetch_add(1, std::memory_order_relaxed);
  return allocate(size);
}

void* hook_calloc(std::size_t count, std::size_t size) {
  g_requests.fetch_add(1, std::memory_order_relaxed);
  if (size != 0 && count > std::numeric_limits<std::size_t>::max() / size) {
    return nullptr;
  }
  const std::size_t bytes = count * size;
  if (t_active_cache == nullptr) {
    g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
    return std::calloc(count, size);
  }
  void* pointer = allocate(bytes);
  if (pointer != nullptr) {
    std::memset(pointer, 0, bytes);
  }
  return pointer;
}

void* hook_realloc(void* pointer, std::size_t size) {
  g_requests.fetch_add(1, std::memory_order_relaxed);
  if (pointer == nullptr) {
    return allocate(size);
  }
  BlockCache* cache = t_active_cache;
  const std::size_t capacity = cache != nullptr ? cache->capacity_of(pointer) : 0;
  if (capacity == 0) {
    g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
    return std::realloc(pointer, size);
  }
  if (size <= capacity) {
    return pointer;  // one of our blocks, large enough already
  }
  // One of our blocks, too small: it leaves the table and grows on the heap.
  cache->forget(pointer);
  g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::realloc(pointer, size);
}

void hook_free(void* pointer) {
  if (pointer == nullptr) {
    return;
  }
  g_frees.fetch_add(1, std::memory_order_relaxed);
  BlockCache* cache = t_active_cache;
  if (cache != nullptr && cache->retain(pointer)) {
    return;
  }
  std::free(pointer);
}

}  // namespace

void* BlockCache::take(std::size_t size) noexcept {
  Block* best = nullptr;
  for (Block& block : blocks_) {
    if (block.pointer != nullptr && !block.in_use && block.capacity >= size &&
        (best == nullptr || block.capacity < best->capacity)) {
      best = &block;
    }
  }
  if (best == nullptr) {
    return nullptr;
  }
  best->in_use = true;
  return best->pointer;
}

void BlockCache::record(void* pointer, std::size_t size) noexcept {
  for (Block& block : blocks_) {
    if (block.pointer == nullptr) {
      block.pointer = pointer;
      block.capacity = size;
      block.in_use = true;
      return;
    }
  }
}

bool BlockCache::retain(void* pointer) noexcept {
  for (Block& block : blocks_) {
    if (block.pointer == pointer) {
      block.in_use = false;
      return true;
    }
  }
  return false;
}

std::size_t BlockCache::capacity_of(const void* pointer) const noexcept {
  for (const Block& block : blocks_) {
    if (block.pointer == pointer) {
      return block.capacity;
    }
  }
  return 0;
}

void BlockCache::forget(const void* pointer) noexcept {
  for (Block& block : blocks_) {
    if (block.pointer == pointer) {
      block = Block{};
    }
  }
}

void BlockCache::forget_blocks_in_use() noexcept {
  for (Block& block : blocks_) {
    if (block.in_use) {
      block = Block{};
    }
  }
}

void BlockCache::release() noexcept {
  for (Block& block : blocks_) {
    if (block.pointer != nullptr && !block.in_use) {
      std::free(block.pointer);
    }
    block = Block{};
  }
}

BlockCacheScope::BlockCacheScope(BlockCache& cache) noexcept
    : cache_(cache), previous_(t_active_cache) {
  t_active_cache = &cache;
}

BlockCacheScope::~BlockCacheScope() {
  cache_.forget_blocks_in_use();
  t_active_cache = previous_;
}

}  // namespace detail

void install_suitesparse_allocator() noexcept {
  SuiteSparse_config.malloc_func = detail::hook_malloc;
  SuiteSparse_config.calloc_func = detail::hook_calloc;
  SuiteSparse_config.realloc_func = detail::hook_realloc;
  SuiteSparse_config.free_func = detail::hook_free;
}

bool suitesparse_allocator_installed() noexcept {
  return SuiteSparse_config.malloc_func == detail::hook_malloc &&
         SuiteSparse_config.calloc_func == detail::hook_calloc &&
         SuiteSparse_config.realloc_func == detail::hook_realloc &&
         SuiteSparse_config.free_func == detail::hook_free;
}

bool use_single_threaded_cholmod() noexcept {
  using SetLevels = void (*)(int);
  void* symbol = dlsym(RTLD_DEFAULT, "omp_set_max_active_levels");
  if (symbol == nullptr) {
    return false;
  }
  SetLevels set_levels = nullptr;
  static_assert(sizeof(set_levels) == sizeof(symbol), "function and object pointers differ");
  std::memcpy(&set_levels, &symbol, sizeof(symbol));
  set_levels(0);
  return true;
}

SuiteSparseAllocationCounts suitesparse_allocation_counts() noexcept {
  SuiteSparseAllocationCounts counts;
  counts.requests = detail::g_requests.load(std::memory_order_relaxed);
  counts.heap_allocations = detail::g_heap_allocations.load(std::memory_order_relaxed);
  counts.cache_hits = detail::g_cache_hits.load(std::memory_order_relaxed);
  counts.frees = detail::g_frees.load(std::memory_order_relaxed);
  return counts;
}

}  // namespace lcv::pose_graph

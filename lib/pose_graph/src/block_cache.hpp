// Internal: the fixed table of retained SuiteSparse blocks of one solver, and the scope that makes
// it the active table of the calling thread (suitesparse_allocator.hpp explains why).
#pragma once

#include <cstddef>

namespace lcv::pose_graph::detail {

class BlockCache {
 public:
  static constexpr std::size_t kCapacity = 8;

  BlockCache() = default;
  BlockCache(const BlockCache&) = delete;
  BlockCache& operator=(const BlockCache&) = delete;
  ~BlockCache() { release(); }

  /// A retained free block of at least `size` bytes (the smallest that fits), marked in use; or
  /// nullptr.
  void* take(std::size_t size) noexcept;
  /// Records a block just allocated from the heap (in use). Ignored when the table is full.
  void record(void* pointer, std::size_t size) noexcept;
  /// If `pointer` is one of ours: marks it free (retained), returns true.
  bool retain(void* pointer) noexcept;
  /// The capacity of one of our blocks, or 0 when `pointer` is not ours.
  [[nodiscard]] std::size_t capacity_of(const void* pointer) const noexcept;
  /// Drops a block from the table without freeing it (it becomes an ordinary heap block).
  void forget(const void* pointer) noexcept;
  /// Drops every block that is still in use (it belongs to CHOLMOD now, e.g. the numeric factor).
  void forget_blocks_in_use() noexcept;
  /// Frees every retained block.
  void release() noexcept;

 private:
  struct Block {
    void* pointer = nullptr;
    std::size_t capacity = 0;
    bool in_use = false;
  };
  Block blocks_[kCapacity];
};

/// Makes `cache` the active table of this thread for its lifetime (nests).
class BlockCacheScope {
 public:
  explicit BlockCacheScope(BlockCache& cache) noexcept;
  BlockCacheScope(const BlockCacheScope&) = delete;
  BlockCacheScope& operator=(const BlockCacheScope&) = delete;
  ~BlockCacheScope();

 private:
  BlockCache& cache_;
  BlockCache* previous_;
};

}  // namespace lcv::pose_graph::detail

#include "lcv/core/arena.hpp"

namespace lcv {

Status Arena::init(std::size_t capacity_bytes) {
  owned_.reset(new (std::nothrow) unsigned char[capacity_bytes == 0 ? 1 : capacity_bytes]);
  if (!owned_) {
    attach(nullptr, 0);
    return Status::error(StatusCode::kCapacityExceeded, "Arena: cannot reserve %zu bytes",
                         capacity_bytes);
  }
  base_ = owned_.get();
  capacity_ = capacity_bytes;
  used_ = 0;
  high_water_mark_ = 0;
  return Status();
}

void Arena::attach(void* buffer, std::size_t capacity_bytes) noexcept {
  owned_.reset();
  base_ = static_cast<unsigned char*>(buffer);
  capacity_ = buffer == nullptr ? 0 : capacity_bytes;
  used_ = 0;
  high_water_mark_ = 0;
}

void* Arena::allocate(std::size_t bytes, std::size_t alignment) noexcept {
  if (base_ == nullptr || alignment == 0 || (alignment & (alignment - 1)) != 0) {
    return nullptr;
  }
  const auto address = reinterpret_cast<std::uintptr_t>(base_) + used_;
  const std::size_t padding =
      static_cast<std::size_t>((alignment - address % alignment) % alignment);
  if (padding > remaining() || bytes > remaining() - padding) {
    return nullptr;
  }
  void* memory = base_ + used_ + padding;
  used_ += padding + bytes;
  if (used_ > high_water_mark_) {
    high_water_mark_ = used_;
  }
  return memory;
}

}  // namespace lcv

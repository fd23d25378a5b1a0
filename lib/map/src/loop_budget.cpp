#include "lcv/map/loop_budget.hpp"

#include <limits>

namespace lcv {

Status LoopBudget::init(std::size_t max_loops, std::size_t frame_capacity, std::size_t burst) {
  tokens_ = capacity_ = per_frame_ = per_loop_ = 0;
  if (burst == 0) {
    return Status();  // no limit
  }
  if (max_loops == 0 || frame_capacity == 0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "loop budget: max_loops (%zu) and the frame capacity (%zu) must be > 0",
                         max_loops, frame_capacity);
  }
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() / 4;
  if (burst > limit / frame_capacity || max_loops > limit) {
    return Status::error(StatusCode::kInvalidArgument,
                         "loop budget: burst %zu x frame capacity %zu is out of range", burst,
                         frame_capacity);
  }
  // The bucket's loops and the rate's add up to max_loops over the frame capacity.
  const std::size_t bucket = burst < max_loops / 2 ? burst : max_loops / 2;
  per_frame_ = max_loops - bucket;
  per_loop_ = frame_capacity;
  capacity_ = std::uint64_t{bucket} * per_loop_;
  tokens_ = capacity_;
  return Status();
}

void LoopBudget::add_frame() noexcept {
  if (!limited()) {
    return;
  }
  tokens_ = capacity_ - tokens_ > per_frame_ ? tokens_ + per_frame_ : capacity_;
}

bool LoopBudget::take() noexcept {
  if (!limited()) {
    return true;
  }
  if (tokens_ < per_loop_) {
    return false;
  }
  tokens_ -= per_loop_;
  return true;
}

}  // namespace lcv

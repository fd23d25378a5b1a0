#include "lcv/features/feature_set.hpp"

#include <algorithm>
#include <new>

namespace lcv {

Status FeatureSet::init(std::size_t capacity) {
  if (capacity == 0 || capacity > UINT32_MAX) {
    return Status::error(StatusCode::kInvalidArgument,
                         "FeatureSet: capacity %zu is not in [1, 2^32 - 1]", capacity);
  }
  keypoints_.reset(new (std::nothrow) Keypoint[capacity]);
  descriptors_.reset(new (std::nothrow) Descriptor256[capacity]());  // pages touched at init
  if (!keypoints_ || !descriptors_) {
    return Status::error(StatusCode::kCapacityExceeded, "FeatureSet: cannot allocate %zu features",
                         capacity);
  }
  capacity_ = capacity;
  count_ = 0;
  image_width_ = 0;
  image_height_ = 0;
  return Status();
}

Status FeatureSet::assign(const FrameFeatures& source) noexcept {
  if (source.count > capacity_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "FeatureSet: %u features do not fit the capacity %zu", source.count,
                         capacity_);
  }
  std::copy(source.keypoints, source.keypoints + source.count, keypoints_.get());
  std::copy(source.descriptors, source.descriptors + source.count, descriptors_.get());
  count_ = source.count;
  image_width_ = source.image_width;
  image_height_ = source.image_height;
  return Status();
}

}  // namespace lcv

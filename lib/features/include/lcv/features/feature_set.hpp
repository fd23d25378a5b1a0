// FeatureSet and FrameFeatures: the features of one image.
//
// Contract
// - FeatureSet owns arrays for at most `capacity` features, allocated once by init(); filling it
//   (set_count, the extractor, the frame store) never allocates. Memory: capacity * 52 bytes
//   (Keypoint 20 + Descriptor256 32) plus the alignment of the descriptor array.
// - FrameFeatures is a non-owning view (pointers + count + image size). It stays valid as long as
//   the FeatureSet or frame-store slot it points into is neither refilled nor destroyed.
// - Indices are unchecked in release builds (asserted in debug builds).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/status.hpp"
#include "lcv/features/descriptor.hpp"

namespace lcv {

/// Read-only view of the features of one image.
struct FrameFeatures {
  const Keypoint* keypoints = nullptr;
  const Descriptor256* descriptors = nullptr;
  std::uint32_t count = 0;
  std::uint32_t image_width = 0;
  std::uint32_t image_height = 0;
};

class FeatureSet {
 public:
  FeatureSet() noexcept = default;
  FeatureSet(const FeatureSet&) = delete;
  FeatureSet& operator=(const FeatureSet&) = delete;
  FeatureSet(FeatureSet&&) noexcept = default;
  FeatureSet& operator=(FeatureSet&&) noexcept = default;
  ~FeatureSet() = default;

  /// Allocates room for `capacity` features (the only allocation); the set becomes empty.
  [[nodiscard]] Status init(std::size_t capacity);

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::uint32_t count() const noexcept { return count_; }
  /// Sets the number of valid features. Precondition: count <= capacity().
  void set_count(std::uint32_t count) noexcept {
    assert(count <= capacity_);
    count_ = count;
  }
  void set_image_size(std::uint32_t width, std::uint32_t height) noexcept {
    image_width_ = width;
    image_height_ = height;
  }
  [[nodiscard]] std::uint32_t image_width() const noexcept { return image_width_; }
  [[nodiscard]] std::uint32_t image_height() const noexcept { return image_height_; }

  [[nodiscard]] Keypoint* keypoints() noexcept { return keypoints_.get(); }
  [[nodiscard]] const Keypoint* keypoints() const noexcept { return keypoints_.get(); }
  [[nodiscard]] Descriptor256* descriptors() noexcept { return descriptors_.get(); }
  [[nodiscard]] const Descriptor256* descriptors() const noexcept { return descriptors_.get(); }

  /// Copies `source` (count, image size, features). Fails when it holds more than capacity().
  [[nodiscard]] Status assign(const FrameFeatures& source) noexcept;

  [[nodiscard]] FrameFeatures view() const noexcept {
    return FrameFeatures{keypoints_.get(), descriptors_.get(), count_, image_width_, image_height_};
  }
  /// Bytes held by the arrays.
  [[nodiscard]] std::size_t storage_bytes() const noexcept {
    return capacity_ * (sizeof(Keypoint) + sizeof(Descriptor256));
  }

 private:
  std::unique_ptr<Keypoint[]> keypoints_;
  std::unique_ptr<Descriptor256[]> descriptors_;
  std::size_t capacity_ = 0;
  std::uint32_t count_ = 0;
  std::uint32_t image_width_ = 0;
  std::uint32_t image_height_ = 0;
};

}  // namespace lcv

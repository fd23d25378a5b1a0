#include "lcv/features/orb_extractor.hpp"

#include "cell_quota.hpp"

#include <algorithm>
#include <cstring>
#include <exception>
#include <new>

#include <opencv2/features2d.hpp>

#include "lcv/core/opencv_runtime.hpp"

namespace lcv {

struct OrbExtractor::OpenCvState {
  cv::Ptr<cv::ORB> orb;
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};

OrbExtractor::OrbExtractor() noexcept = default;
OrbExtractor::~OrbExtractor() = default;

Status OrbExtractor::init(const OrbOptions& options) {
  opencv_.reset();
  own_.reset();
  if (options.implementation == OrbImplementation::kOwn) {
    own_.reset(new (std::nothrow) FastOrbExtractor());
    if (!own_) {
      return Status::error(StatusCode::kCapacityExceeded, "OrbExtractor: cannot allocate");
    }
    const Status status = own_->init(options);
    if (!status.ok()) {
      own_.reset();
      return status;
    }
    options_ = options;
    return Status();
  }
  if (options.max_features == 0 || options.max_features > 65535) {
    return Status::error(StatusCode::kOutOfRange,
                         "OrbExtractor: max_features %u is not in [1, 65535]",
                         options.max_features);
  }
  if (options.candidate_features < options.max_features) {
    return Status::error(StatusCode::kInvalidArgument,
                         "OrbExtractor: candidate_features %u is below max_features %u",
                         options.candidate_features, options.max_features);
  }
  if (options.grid_columns == 0 || options.grid_rows == 0 ||
      options.grid_columns * options.grid_rows > 4096) {
    return Status::error(StatusCode::kOutOfRange,
                         "OrbExtractor: grid %u x %u must have 1 to 4096 cells",
                         options.grid_columns, options.grid_rows);
  }
  if (options.pyramid_levels == 0 || options.pyramid_levels > 16 ||
      !(options.scale_factor > 1.0F && options.scale_factor <= 2.0F)) {
    return Status::error(StatusCode::kOutOfRange,
                         "OrbExtractor: pyramid_levels %u must be in [1, 16] and scale_factor %g "
                         "in (1, 2]",
                         options.pyramid_levels, static_cast<double>(options.scale_factor));
  }
  if (options.patch_size < 2 || options.patch_size > 255 || options.edge_threshold > 255 ||
      options.fast_threshold == 0 || options.fast_threshold > 255) {
    return Status::error(StatusCode::kOutOfRange,
                         "OrbExtractor: patch_size %u, edge_threshold %u or fast_threshold %u "
                         "out of range",
                         options.patch_size, options.edge_threshold, options.fast_threshold);
  }
  use_single_threaded_opencv();
  try {
    opencv_ = std::make_unique<OpenCvState>();
    opencv_->orb = cv::ORB::create(static_cast<int>(options.candidate_features),
                                   options.scale_factor, static_cast<int>(options.pyramid_levels),
                                   static_cast<int>(options.edge_threshold), 0, 2,
                                   cv::ORB::HARRIS_SCORE, static_cast<int>(options.patch_size),
                                   static_cast<int>(options.fast_threshold));
    opencv_->keypoints.reserve(options.candidate_features + options.candidate_features / 4U);
  } catch (const std::exception& error) {  // cv::Exception, std::bad_alloc
    return Status::error(StatusCode::kInternal, "OrbExtractor: cv::ORB::create failed: %s",
                         error.what());
  }
  // ORB can return slightly more than nfeatures (ties in its per-level retention); the work arrays
  // have room for 2x candidates and extra candidates beyond that are ignored.
  const std::size_t candidate_room = 2U * options.candidate_features;
  order_.reset(new (std::nothrow) std::uint32_t[candidate_room]);
  selected_.reset(new (std::nothrow) std::uint8_t[candidate_room]);
  cell_counts_.reset(new (std::nothrow) std::uint32_t[options.grid_columns * options.grid_rows]);
  if (!order_ || !selected_ || !cell_counts_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "OrbExtractor: cannot allocate work arrays");
  }
  options_ = options;
  return Status();
}

std::uint32_t OrbExtractor::last_candidate_count() const noexcept {
  return own_ ? own_->last_candidate_count() : last_candidates_;
}

std::uint32_t OrbExtractor::candidate_capacity() const noexcept {
  return own_ ? own_->candidate_capacity() : 2U * options_.candidate_features;
}

std::uint32_t OrbExtractor::last_full_cell_count() const noexcept {
  return own_ ? own_->last_full_cell_count() : last_full_cells_;
}

Status OrbExtractor::extract(const cv::Mat& image, FeatureSet* features) noexcept {
  if (own_) {
    return own_->extract(image, features);
  }
  if (!opencv_) {
    return Status::error(StatusCode::kFailedPrecondition, "OrbExtractor: extract() before init()");
  }
  if (features == nullptr || features->capacity() < options_.max_features) {
    return Status::error(StatusCode::kInvalidArgument,
                         "OrbExtractor: the feature set must hold at least max_features = %u",
                         options_.max_features);
  }
  features->set_count(0);
  if (image.empty() || image.type() != CV_8UC1) {
    return Status::error(StatusCode::kInvalidArgument,
                         "OrbExtractor: image must be 8-bit single-channel (type %d given, %dx%d)",
                         image.empty() ? -1 : image.type(), image.cols, image.rows);
  }
  const auto minimum_side = static_cast<int>(2U * options_.edge_threshold + 1U);
  if (image.cols < minimum_side || image.rows < minimum_side) {
    return Status::error(StatusCode::kInvalidArgument,
                         "OrbExtractor: image %dx%d is smaller than %d pixels per side", image.cols,
                         image.rows, minimum_side);
  }
  try {
    opencv_->keypoints.clear();
    opencv_->orb->detectAndCompute(image, cv::noArray(), opencv_->keypoints, opencv_->descriptors);
  } catch (const cv::Exception& error) {
    return Status::error(StatusCode::kInternal, "OrbExtractor: cv::ORB failed: %s", error.what());
  } catch (const std::exception& error) {  // std::bad_alloc inside OpenCV, among others
    return Status::error(StatusCode::kInternal, "OrbExtractor: cv::ORB failed: %s", error.what());
  }
  const std::vector<cv::KeyPoint>& candidates = opencv_->keypoints;
  const cv::Mat& descriptors = opencv_->descriptors;
  const auto candidate_count = static_cast<std::uint32_t>(
      std::min<std::size_t>(candidates.size(), 2U * options_.candidate_features));
  last_candidates_ = candidate_count;
  if (candidate_count > 0 &&
      (descriptors.rows < static_cast<int>(candidate_count) ||
       descriptors.cols != Descriptor256::kBytes || descriptors.type() != CV_8UC1)) {
    return Status::error(StatusCode::kInternal,
                         "OrbExtractor: ORB returned %d descriptors of %d bytes for %u keypoints",
                         descriptors.rows, descriptors.cols, candidate_count);
  }

  std::uint32_t* const order = order_.get();
  for (std::uint32_t i = 0; i < candidate_count; ++i) {
    order[i] = i;
  }
  std::sort(order, order + candidate_count, [&candidates](std::uint32_t a, std::uint32_t b) {
    const float response_a = candidates[a].response;
    const float response_b = candidates[b].response;
    return response_a > response_b || (response_a == response_b && a < b);
  });

  const std::uint32_t cells = options_.grid_columns * options_.grid_rows;
  const float cell_width =
      static_cast<float>(image.cols) / static_cast<float>(options_.grid_columns);
  const float cell_height = static_cast<float>(image.rows) / static_cast<float>(options_.grid_rows);
  const auto cell_of = [&](std::uint32_t k) {
    const cv::KeyPoint& keypoint = candidates[order[k]];
    const auto column =
        std::min(options_.grid_columns - 1U,
                 static_cast<std::uint32_t>(std::max(0.0F, keypoint.pt.x / cell_width)));
    const auto row =
        std::min(options_.grid_rows - 1U,
                 static_cast<std::uint32_t>(std::max(0.0F, keypoint.pt.y / cell_height)));
    return row * options_.grid_columns + column;
  };
  const detail::CellQuotaResult quota = detail::take_by_cell_quota(
      candidate_count, cells, options_.max_features, cell_of, cell_counts_.get(), selected_.get());
  const std::uint32_t kept = quota.kept;
  last_full_cells_ = quota.full_cells;

  Keypoint* const out_keypoints = features->keypoints();
  Descriptor256* const out_descriptors = features->descriptors();
  std::uint32_t written = 0;
  for (std::uint32_t k = 0; k < candidate_count && written < kept; ++k) {
    if (selected_[k] == 0) {
      continue;
    }
    const std::uint32_t index = order[k];
    const cv::KeyPoint& keypoint = candidates[index];
    out_keypoints[written] =
        Keypoint{keypoint.pt.x, keypoint.pt.y, keypoint.response, keypoint.angle, keypoint.octave};
    std::memcpy(out_descriptors[written].words,
                descriptors.ptr<std::uint8_t>(static_cast<int>(index)), Descriptor256::kBytes);
    ++written;
  }
  features->set_count(written);
  features->set_image_size(static_cast<std::uint32_t>(image.cols),
                           static_cast<std::uint32_t>(image.rows));
  return Status();
}

}  // namespace lcv

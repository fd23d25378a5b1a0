#include "lcv/verification/pair_verifier.hpp"

#include <algorithm>
#include <new>

namespace lcv {
namespace {

// SplitMix64 finaliser (S. Vigna): mixes the frame indices into a well-spread generator seed.
std::uint64_t mix64(std::uint64_t value) noexcept {
  value += 0x9e3779b97f4a7c15ULL;
  value = (value ^ (value >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  value = (value ^ (value >> 27U)) * 0x94d049bb133111ebULL;
  return value ^ (value >> 31U);
}

// Stream of the RANSAC generator (any odd constant; fixed so results are reproducible).
constexpr std::uint64_t kRansacStream = 0x7665726966696572ULL;

}  // namespace

Status PairVerifier::init(const FrameStore* store, const PairVerifierOptions& options) {
  if (options.max_features < FundamentalRansac::kSampleSize) {
    return Status::error(StatusCode::kOutOfRange,
                         "PairVerifier: max_features %u is below the 8 a fundamental matrix needs",
                         options.max_features);
  }
  LCV_RETURN_IF_ERROR(matcher_.init(options.max_features, options.matching));
  if (options.max_ransac_points < FundamentalRansac::kSampleSize) {
    return Status::error(StatusCode::kOutOfRange,
                         "PairVerifier: max_ransac_points %u is below the 8 a fundamental matrix "
                         "needs",
                         options.max_ransac_points);
  }
  LCV_RETURN_IF_ERROR(
      ransac_.init(std::min(options.max_features, options.max_ransac_points), options.ransac));
  matches_.reset(new (std::nothrow) DescriptorMatch[options.max_features]);
  sorted_matches_.reset(new (std::nothrow) DescriptorMatch[options.max_features]);
  correspondences_.reset(new (std::nothrow) PointCorrespondence[options.max_features]);
  inlier_mask_.reset(new (std::nothrow) std::uint8_t[options.max_features]);
  if (!matches_ || !sorted_matches_ || !correspondences_ || !inlier_mask_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "PairVerifier: cannot allocate buffers for %u features",
                         options.max_features);
  }
  store_ = store;
  options_ = options;
  last_ = PairVerification{};
  return Status();
}

std::uint64_t PairVerifier::pair_seed(FrameIndex query, FrameIndex match) const noexcept {
  return mix64(options_.seed ^ mix64(query ^ mix64(match)));
}

PairVerification PairVerifier::verify_features(const FrameFeatures& query,
                                               const FrameFeatures& match,
                                               std::uint64_t pair_seed) noexcept {
  PairVerification result;
  result.available = ransac_.max_points() > 0;
  if (!result.available) {
    last_ = result;
    return result;
  }
  const std::uint32_t match_count = matcher_.match(query.descriptors, query.count,
                                                   match.descriptors, match.count, matches_.get());
  std::uint32_t ransac_count = match_count;
  if (match_count > ransac_.max_points()) {
    // Keep the matches of smallest distance (ties by first index): a stable counting sort by
    // distance (<= 256) of the matches, which the matcher wrote in increasing first index.
    // O(matches + 257), no comparison sort.
    std::fill(histogram_.begin(), histogram_.end(), 0U);
    for (std::uint32_t k = 0; k < match_count; ++k) {
      ++histogram_[std::min<std::uint32_t>(matches_[k].distance, kMaxDistance)];
    }
    std::uint32_t offset = 0;
    for (std::uint32_t& bin : histogram_) {
      const std::uint32_t size = bin;
      bin = offset;
      offset += size;
    }
    for (std::uint32_t k = 0; k < match_count; ++k) {
      const DescriptorMatch m = matches_[k];
      sorted_matches_[histogram_[std::min<std::uint32_t>(m.distance, kMaxDistance)]++] = m;
    }
    std::copy(sorted_matches_.get(), sorted_matches_.get() + match_count, matches_.get());
    ransac_count = static_cast<std::uint32_t>(ransac_.max_points());
  }
  for (std::uint32_t k = 0; k < ransac_count; ++k) {
    const Keypoint& first = query.keypoints[matches_[k].first];
    const Keypoint& second = match.keypoints[matches_[k].second];
    correspondences_[k] = PointCorrespondence{first.x, first.y, second.x, second.y};
  }
  Pcg32 generator(pair_seed, kRansacStream);
  result.model =
      ransac_.estimate(correspondences_.get(), ransac_count, generator, inlier_mask_.get());
  result.matches = match_count;
  result.ransac_points = ransac_count;
  result.inliers = result.model.valid() ? result.model.inliers : 0U;
  last_ = result;
  return result;
}

VerificationResult PairVerifier::verify(FrameIndex query, FrameIndex match) noexcept {
  VerificationResult result;
  if (store_ == nullptr || !store_->contains(query) || !store_->contains(match)) {
    last_ = PairVerification{};
    return result;
  }
  const PairVerification detail =
      verify_features(store_->find(query), store_->find(match), pair_seed(query, match));
  result.available = detail.available;
  result.inliers = detail.inliers;
  result.matches = detail.matches;
  return result;
}

}  // namespace lcv

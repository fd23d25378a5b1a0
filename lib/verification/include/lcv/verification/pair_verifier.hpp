// PairVerifier: the geometric verification of a loop-closure candidate (step 4 of the pipeline in
// MISSION.md): descriptor matching of two stored frames, then a fundamental-matrix RANSAC. It
// implements lcv::Verifier (lcv/core/verifier.hpp), which the guided sampler calls.
//
// Method: HammingMatcher (ratio test + mutual check, lcv/features/hamming_matcher.hpp) from the
// query frame to the match frame, then FundamentalRansac (normalised 8-point, fixed iterations,
// Sampson distance, local refinement; lcv/verification/fundamental_ransac.hpp) on the matched
// keypoint positions. The caller decides "matched" by inliers >= TH (the seed paper's TH = 8).
//
// Contract
// - init() allocates everything (matcher and RANSAC work arrays, the match and inlier buffers,
//   about 100 bytes per feature for max_features). verify() and verify_features() never allocate
//   (tests/verification proves it with the allocation guard).
// - Fixed worst-case cost for F = max_features, P = max_ransac_points and I = ransac.iterations:
//   F^2 Hamming distances (always: both sets are padded to F, lcv/features/hamming_matcher.hpp) +
//   a counting sort of at most F matches + I * (8-point solve + P Sampson evaluations, always over
//   the P slots with the unused ones masked) + refinement rounds, no early exit; measured by
//   lcv_bench_verify (docs/vision.md).
// - Deterministic: the RANSAC generator is re-seeded on every call from options.seed and the two
//   frame indices (verify) or the given pair seed (verify_features), so a pair gives the same
//   result whenever and in whatever order it is verified. Matching is directed (query -> match):
//   verify(a, b) and verify(b, a) may differ slightly.
// - verify() returns available == false when a frame is not (or no longer) in the frame store.
//   The FrameStore must outlive the verifier.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "lcv/core/status.hpp"
#include "lcv/core/verifier.hpp"
#include "lcv/features/feature_set.hpp"
#include "lcv/features/frame_store.hpp"
#include "lcv/features/hamming_matcher.hpp"
#include "lcv/verification/fundamental_ransac.hpp"

namespace lcv {

// Defaults: the recall-oriented setting chosen by `lcv_bench_verify --sweep` on the 462 real pairs
// (docs/vision.md): no ratio test (ratio 1.0: the mutual check alone, as OpenCV's cross-checked
// path), Hamming distance <= 128, Sampson 2.5 px, 256 iterations. At TH = 8 it has OpenCV RANSAC's
// recall (0.944) and precision (0.506); like OpenCV it accepts most different-place pairs at that
// threshold. precision_oriented() is the setting for callers that decide at TH = 8 and need to
// reject different places (precision 0.816, recall 0.809 on the same pairs).
struct PairVerifierOptions {
  /// Features per frame the verifier accepts (more are cut, strongest kept).
  std::uint32_t max_features = 500;
  HammingMatchOptions matching{1.0F, 128, true};
  /// Putative matches given to RANSAC at most: when there are more, the ones with the smallest
  /// Hamming distance are kept (ties by index). Bounds the RANSAC cost independently of the
  /// matcher's output; inlier counts saturate at this value, far above TH = 8..16.
  std::uint32_t max_ransac_points = 128;
  FundamentalRansacOptions ransac{256, 2.5F, 3};
  /// Seed of the RANSAC generator (combined with the frame indices on every call).
  std::uint64_t seed = 0x6c63762d76657269ULL;

  /// The precision-oriented setting (the default before the sweep): Lowe ratio 0.8, distance
  /// <= 80 bits, Sampson 1.4 px; rejects most different-place pairs at TH = 8.
  [[nodiscard]] static PairVerifierOptions precision_oriented() noexcept {
    PairVerifierOptions options;
    options.matching = HammingMatchOptions{0.8F, 80, true};
    options.ransac.sampson_threshold = 1.4F;
    return options;
  }
};

/// Everything one verification found (verify_features, or the last verify()).
struct PairVerification {
  bool available = false;
  std::uint32_t matches = 0;        ///< putative matches of the matcher
  std::uint32_t ransac_points = 0;  ///< of them given to RANSAC (<= max_ransac_points)
  std::uint32_t inliers = 0;
  FundamentalSummary model;
};

class PairVerifier final : public Verifier {
 public:
  PairVerifier() noexcept = default;
  PairVerifier(const PairVerifier&) = delete;
  PairVerifier& operator=(const PairVerifier&) = delete;
  ~PairVerifier() override = default;

  /// `store` may be null when only verify_features() is used.
  [[nodiscard]] Status init(const FrameStore* store, const PairVerifierOptions& options);

  /// lcv::Verifier: verifies the stored frames (query, match).
  VerificationResult verify(FrameIndex query, FrameIndex match) noexcept override;

  /// Verifies two feature sets directly, with RANSAC seeded by `pair_seed`.
  PairVerification verify_features(const FrameFeatures& query, const FrameFeatures& match,
                                   std::uint64_t pair_seed) noexcept;

  /// The last call's putative matches (`matches` of them), the correspondences given to RANSAC
  /// and their inlier flags (`ransac_points` of them), valid until the next call.
  [[nodiscard]] const DescriptorMatch* last_matches() const noexcept { return matches_.get(); }
  [[nodiscard]] const PointCorrespondence* last_correspondences() const noexcept {
    return correspondences_.get();
  }
  [[nodiscard]] const std::uint8_t* last_inlier_mask() const noexcept { return inlier_mask_.get(); }
  [[nodiscard]] const PairVerification& last_verification() const noexcept { return last_; }
  [[nodiscard]] const PairVerifierOptions& options() const noexcept { return options_; }

  /// The seed verify(query, match) uses for that pair.
  [[nodiscard]] std::uint64_t pair_seed(FrameIndex query, FrameIndex match) const noexcept;

 private:
  const FrameStore* store_ = nullptr;
  PairVerifierOptions options_;
  HammingMatcher matcher_;
  FundamentalRansac ransac_;
  static constexpr std::uint32_t kMaxDistance = 256;
  std::unique_ptr<DescriptorMatch[]> matches_;
  std::unique_ptr<DescriptorMatch[]> sorted_matches_;
  std::array<std::uint32_t, kMaxDistance + 1> histogram_{};
  std::unique_ptr<PointCorrespondence[]> correspondences_;
  std::unique_ptr<std::uint8_t[]> inlier_mask_;
  PairVerification last_;
};

}  // namespace lcv

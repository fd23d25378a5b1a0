// FundamentalRansac: robust fundamental matrix of a set of point correspondences with a fixed
// worst-case cost.
//
// Method
// - Hartley normalisation (R. Hartley, "In defense of the eight-point algorithm", PAMI 1997): each
//   image's points are shifted to their centroid and scaled to a mean distance of sqrt(2), once
//   per call.
// - RANSAC (M. Fischler, R. Bolles, CACM 1981) with exactly `iterations` hypotheses: 8 distinct
//   correspondences drawn by a partial Fisher-Yates shuffle from a seeded Pcg32; the minimal
//   8-point solution is the null vector of the 8x9 system x2^T F x1 = 0 (Hartley & Zisserman,
//   "Multiple View Geometry", 2nd ed., eq. 11.3), found by Gaussian elimination with partial
//   pivoting (a sample whose system is rank-deficient is counted as degenerate and skipped).
//   Every hypothesis is scored on every correspondence by the Sampson distance (H&Z eq. 11.9):
//   d^2 = (x2^T F x1)^2 / ((F x1)_1^2 + (F x1)_2^2 + (F^T x2)_1^2 + (F^T x2)_2^2), inlier iff
//   d <= sampson_threshold pixels. The first hypothesis with the most inliers wins (deterministic).
// - Local refinement (optional, `refinement_rounds` rounds, in the spirit of LO-RANSAC, O. Chum et
//   al., DAGM 2003): the 8-point least-squares fit on the current inliers (the smallest
//   eigenvector of the 9x9 normal matrix; from the second round weighted by 1 / Sampson
//   denominator, i.e. one iteratively-reweighted step towards the Sampson error), projected to rank
//   2 (H&Z section 11.1.1) and rescored; it replaces the current model when it has at least as many
//   inliers, otherwise refinement stops.
//
// Contract
// - init(max_points, options) allocates the work arrays (about 25 bytes per point); estimate()
//   never allocates (Eigen fixed-size matrices only).
// - Fixed cost for m = max_points, whatever the count n (>= 8) of correspondences: the unused
//   slots are padded and masked, so every call does iterations * (8-point solve, about 700 flops,
//   + m Sampson evaluations of about 25 flops) + refinement_rounds * (45 m + a 9x9 symmetric
//   eigen-decomposition + m Sampson evaluations). No early termination; degenerate samples are
//   scored (and ignored) too; all refinement rounds run (those after the first rejected one are
//   discarded). With fewer than 8 correspondences the call returns at once.
// - Deterministic: the same points, options and generator state give the same result on x86-64
//   and aarch64 (no FMA contraction in this module, fixed evaluation order).
// - Preconditions: count <= max_points (more are cut to max_points). With fewer than 8 points the
//   result is invalid with 0 inliers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "lcv/core/random.hpp"
#include "lcv/core/status.hpp"

namespace lcv {

/// A correspondence between a point of the first image and one of the second, in pixels.
struct PointCorrespondence {
  float first_x = 0.0F;
  float first_y = 0.0F;
  float second_x = 0.0F;
  float second_y = 0.0F;
};

struct FundamentalRansacOptions {
  /// RANSAC hypotheses per call, fixed (no adaptive stopping). 8-point samples with an inlier ratio
  /// of 0.6 contain no outlier with probability 0.017; 256 hypotheses find one with probability
  /// 0.99, and local refinement recovers the model from a nearly clean sample otherwise.
  std::uint32_t iterations = 256;
  /// Inlier threshold on the Sampson distance, in pixels. 1.4 px Sampson is about 2 px of distance
  /// to the epipolar line in each image (the Sampson distance of equal errors d in both images is
  /// d / sqrt(2)), the threshold used with OpenCV in ../shared/data/README.md.
  float sampson_threshold = 1.4F;
  /// Local refinement rounds after the hypotheses (0 disables).
  std::uint32_t refinement_rounds = 3;
};

/// How estimate() ended.
enum class FundamentalTermination : std::uint8_t {
  kEstimated,      ///< a model with >= 8 inliers was found
  kTooFewPoints,   ///< fewer than 8 correspondences were given
  kAllDegenerate,  ///< every sample was rank-deficient (e.g. all points on a line)
};

struct FundamentalSummary {
  /// F in pixel coordinates, x2^T F x1 = 0, Frobenius norm 1. Zero when not estimated.
  Eigen::Matrix3d fundamental = Eigen::Matrix3d::Zero();
  std::uint32_t inliers = 0;
  std::uint32_t degenerate_samples = 0;
  std::uint32_t refinement_rounds_accepted = 0;
  /// True when the returned model has rank 2 (it came from refinement).
  bool rank_two = false;
  FundamentalTermination termination = FundamentalTermination::kTooFewPoints;
  [[nodiscard]] bool valid() const noexcept {
    return termination == FundamentalTermination::kEstimated;
  }
};

class FundamentalRansac {
 public:
  static constexpr std::uint32_t kSampleSize = 8;

  FundamentalRansac() noexcept = default;
  FundamentalRansac(const FundamentalRansac&) = delete;
  FundamentalRansac& operator=(const FundamentalRansac&) = delete;

  [[nodiscard]] Status init(std::size_t max_points, const FundamentalRansacOptions& options);

  /// Estimates F from `correspondences[0..count)`, drawing samples from `generator`. When
  /// `inlier_mask` is not null, inlier_mask[i] is set to 1 for the inliers of the returned model
  /// and 0 otherwise (count entries).
  FundamentalSummary estimate(const PointCorrespondence* correspondences, std::uint32_t count,
                              Pcg32& generator, std::uint8_t* inlier_mask) noexcept;

  [[nodiscard]] const FundamentalRansacOptions& options() const noexcept { return options_; }
  [[nodiscard]] std::size_t max_points() const noexcept { return max_points_; }

  /// Sampson distance (pixels) of one correspondence under F. For tests and tools.
  [[nodiscard]] static double sampson_distance(const Eigen::Matrix3d& fundamental,
                                               const PointCorrespondence& correspondence) noexcept;

 private:
  struct Normalisation {
    double first_center_x = 0, first_center_y = 0, first_scale = 1;
    double second_center_x = 0, second_center_y = 0, second_scale = 1;
  };

  std::uint32_t score(const Eigen::Matrix3d& fundamental_pixels, std::uint32_t count) noexcept;
  void mark_inliers(const Eigen::Matrix3d& fundamental_pixels, std::uint32_t count,
                    std::uint8_t* mask) noexcept;
  bool refine(const Eigen::Matrix3d& fundamental_pixels, std::uint32_t count, bool weighted,
              Eigen::Matrix3d* refined_pixels) noexcept;
  [[nodiscard]] Eigen::Matrix3d to_pixels(
      const Eigen::Matrix3d& fundamental_normalised) const noexcept;

  FundamentalRansacOptions options_;
  std::size_t max_points_ = 0;
  Normalisation normalisation_;
  // Structure of arrays (pixels) so that the scoring loop vectorises.
  std::unique_ptr<float[]> first_x_, first_y_, second_x_, second_y_;
  std::unique_ptr<std::uint32_t[]> permutation_;
  std::unique_ptr<std::uint8_t[]> work_mask_;
  std::unique_ptr<std::uint8_t[]> valid_;  // 1 for the call's correspondences, 0 for padding
};

}  // namespace lcv

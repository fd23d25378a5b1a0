// Test doubles for the guided-sampling tests: a verifier with a known answer per pair and a cycle
// solver that spreads the loop's position error linearly along the chain.
#pragma once

#include <cstdint>
#include <functional>

#include "lcv/core/verifier.hpp"
#include "lcv/guided_sampling/hypothesis_pool.hpp"

namespace lcv::test {

class FunctionVerifier final : public Verifier {
 public:
  explicit FunctionVerifier(std::uint32_t (*inliers)(FrameIndex, FrameIndex)) : inliers_(inliers) {}
  VerificationResult verify(FrameIndex query, FrameIndex match) noexcept override {
    ++calls;
    VerificationResult result;
    result.available = true;
    result.inliers = inliers_(query, match);
    result.matches = result.inliers;
    return result;
  }
  std::uint64_t calls = 0;

 private:
  std::uint32_t (*inliers_)(FrameIndex, FrameIndex);
};

/// Moves node k by -k/(count-1) of the loop's position error: node count-1 lands on node 0.
class LinearCycleSolver final : public CycleSolver {
 public:
  Status solve(const SE2* odometry, const Eigen::Matrix3d*, const Eigen::Matrix2d&,
               std::size_t count, SE2* solved) noexcept override {
    ++calls;
    const Eigen::Vector2d error = odometry[count - 1].translation() - odometry[0].translation();
    for (std::size_t k = 0; k < count; ++k) {
      const double fraction = static_cast<double>(k) / static_cast<double>(count - 1);
      solved[k] = SE2(odometry[k].translation() - fraction * error, odometry[k].angle());
    }
    return Status();
  }
  std::uint64_t calls = 0;
};

}  // namespace lcv::test

#include <cmath>
#include <vector>

#include "lcv/core/random.hpp"
#include "lcv/guided_sampling/guided_sampler.hpp"

namespace lcv::test {

/// A robot driving laps of a 50 m x 50 m square at 1 m per frame (200 frames per lap), with
/// odometry whose heading drifts, and retrieval candidates: up to 5 true revisits (< 10 m, >= 100 m
/// of travel) plus random distractors, N_t = 50 in all.
struct SquareWorld {
  static constexpr int kFramesPerLap = 200;

  static Eigen::Vector2d truth(std::uint32_t frame) {
    const int s = static_cast<int>(frame % kFramesPerLap);
    const int side = s / 50;
    const double along = s % 50;
    switch (side) {
      case 0:
        return {along, 0.0};
      case 1:
        return {50.0, along};
      case 2:
        return {50.0 - along, 50.0};
      default:
        return {0.0, 50.0 - along};
    }
  }
  static bool same_place(FrameIndex a, FrameIndex b) {
    return (truth(static_cast<std::uint32_t>(a)) - truth(static_cast<std::uint32_t>(b))).norm() <
           10.0;
  }
  /// Odometry motion from frame - 1 to frame, with a heading drift of 0.002 rad per frame.
  static SE2 motion(std::uint32_t frame) {
    if (frame == 0) {
      return SE2();
    }
    const bool corner = frame % 50 == 0;
    return SE2(1.0, 0.0, (corner ? M_PI / 2 : 0.0) + 0.002);
  }
  /// Candidates of `frame`: true revisits first, then distractors, up to 50.
  static std::size_t candidates(std::uint32_t frame, Pcg32& random,
                                std::vector<RetrievalCandidate>* out) {
    out->clear();
    if (frame < 100) {
      return 0;
    }
    for (std::uint32_t earlier = 0; earlier + 100 <= frame && out->size() < 5; ++earlier) {
      if (same_place(frame, earlier)) {
        out->push_back({earlier, 0.5F + 0.5F * static_cast<float>(random.uniform_real())});
      }
    }
    while (out->size() < 50) {
      out->push_back(
          {random.uniform_below(frame - 99), 0.6F * static_cast<float>(random.uniform_real())});
    }
    return out->size();
  }
};

inline std::uint32_t square_world_inliers(FrameIndex query, FrameIndex match) {
  return SquareWorld::same_place(query, match)
             ? 60U
             : static_cast<std::uint32_t>((query * 7 + match) % 6);
}

}  // namespace lcv::test

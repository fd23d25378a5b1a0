// Verifier: the interface between the guided sampler (which chooses which pair of frames to verify)
// and the pair verifier of the vision front end (which matches descriptors and runs RANSAC on the
// two stored frames). It lives in core, below both, so that the two wings stay siblings: the
// sampler is tested with a simulated verifier, the vision verifier on real images, neither knowing
// the other.
//
// Contract for implementations
// - verify() is called at most K times per frame from the real-time loop: it must not allocate and
//   must have a fixed worst-case cost (bounded features, fixed RANSAC iterations). Say the bound in
//   the implementation's header.
// - Frames are named by their frame index t (0, 1, 2, ... in capture order). An implementation
// keeps
//   the frames it can verify (e.g. a ring of feature records); asking for a frame it no longer
//   holds returns a result with `available == false`, never undefined behaviour.
// - Deterministic: the same two frames and the same configuration give the same result.
// - Whether a pair counts as "matched" is the caller's decision (inliers >= TH, swept for curves);
//   the verifier reports the inlier count.
#pragma once

#include <cstdint>

namespace lcv {

/// Index of a frame in capture order.
using FrameIndex = std::uint64_t;

struct VerificationResult {
  bool available = false;     ///< both frames were held and the verification ran
  std::uint32_t inliers = 0;  ///< geometric inliers (e.g. of the fundamental matrix)
  std::uint32_t matches = 0;  ///< putative descriptor matches before RANSAC
};

class Verifier {
 public:
  virtual ~Verifier() = default;
  /// Verifies the pair (query, match) of stored frames. See the contract above.
  virtual VerificationResult verify(FrameIndex query, FrameIndex match) noexcept = 0;
};

}  // namespace lcv

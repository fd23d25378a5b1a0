// Descriptor256 and Keypoint: the per-feature record of lcv (an ORB keypoint and its 256-bit rBRIEF
// descriptor, E. Rublee et al., "ORB: an efficient alternative to SIFT or SURF", ICCV 2011), and
// the Hamming distance between two descriptors.
//
// Contract
// - Plain trivially copyable structs, no allocation. sizeof(Descriptor256) = 32 bytes,
//   sizeof(Keypoint) = 20 bytes: 52 bytes per feature.
// - hamming_distance() is four 64-bit XORs and four population counts: O(1), at most 256.
//   popcount64 compiles to one instruction where the target has one (x86-64 with POPCNT, aarch64
//   NEON CNT) and to the portable bit-counting routine of the compiler runtime elsewhere; the
//   matcher (hamming_matcher.hpp) selects the POPCNT build of its inner loop at run time on x86-64.
#pragma once

#include <cstdint>
#include <type_traits>

#include "lcv/core/bit_set.hpp"

namespace lcv {

/// A 256-bit binary descriptor (ORB's rBRIEF), as four 64-bit words in OpenCV's byte order.
struct alignas(32) Descriptor256 {
  static constexpr int kBits = 256;
  static constexpr int kBytes = 32;
  std::uint64_t words[4] = {0, 0, 0, 0};
};

/// One detected feature: position in pixels (OpenCV convention: the centre of the top-left pixel
/// is (0, 0)), detector response, orientation and pyramid level.
struct Keypoint {
  float x = 0.0F;
  float y = 0.0F;
  float response = 0.0F;    ///< Harris score of ORB (larger is stronger)
  float angle = 0.0F;       ///< orientation in degrees [0, 360)
  std::int32_t octave = 0;  ///< pyramid level the feature was detected at (0 = full resolution)
};

static_assert(std::is_trivially_copyable_v<Descriptor256>);
static_assert(std::is_trivially_copyable_v<Keypoint>);
static_assert(sizeof(Descriptor256) == 32);

/// Number of differing bits between `a` and `b`, in [0, 256].
[[nodiscard]] inline std::uint32_t hamming_distance(const Descriptor256& a,
                                                    const Descriptor256& b) noexcept {
  return popcount64(a.words[0] ^ b.words[0]) + popcount64(a.words[1] ^ b.words[1]) +
         popcount64(a.words[2] ^ b.words[2]) + popcount64(a.words[3] ^ b.words[3]);
}

}  // namespace lcv

// Pcg32: the deterministic random generator of lcv (PCG-XSH-RR 64/32, M. E. O'Neill, "PCG: A Family
// of Simple Fast Space-Efficient Statistically Good Algorithms for Random Number Generation",
// HMC-CS-2014-0905). Every random decision in lcv (RANSAC samples, sampling strategies, simulators)
// draws from one explicitly seeded Pcg32, so that the same input, configuration and seed give
// bit-identical decisions on x86-64 and aarch64.
//
// Contract
// - Pure integer arithmetic on fixed-width types: identical sequences on every platform.
//   Seeding follows the reference pcg32_srandom_r(state, sequence); with (42, 54) the first outputs
//   are 0xa15c02b7 0x7b47f409 0xba1d3330 ... (the reference pcg32-demo; tests/core checks them).
// - uniform_below(n) is unbiased: it rejects the 2^32 mod n lowest raw outputs (the reference
//   pcg32_boundedrand_r), so each value in [0, n) has exactly the same probability. Expected
//   iterations < 2; the worst case is unbounded in theory, with probability < 2^-32 per extra draw
//   for small n.
// - uniform_real() has 53 random bits, in [0, 1).
// - No allocation, 16 bytes of state, copyable (a copy continues the same sequence).
#pragma once

#include <cstdint>

namespace lcv {

class Pcg32 {
 public:
  /// Seeds like the reference pcg32_srandom_r(&rng, seed, sequence). Different `sequence` values
  /// give independent streams from the same seed.
  explicit Pcg32(std::uint64_t seed = 0x853c49e6748fea9bULL,
                 std::uint64_t sequence = 0xda3e39cb94b95bdbULL) noexcept {
    this->seed(seed, sequence);
  }

  void seed(std::uint64_t seed, std::uint64_t sequence) noexcept {
    state_ = 0;
    increment_ = (sequence << 1U) | 1U;
    next_u32();
    state_ += seed;
    next_u32();
  }

  /// The next raw 32-bit output.
  std::uint32_t next_u32() noexcept {
    const std::uint64_t old_state = state_;
    state_ = old_state * kMultiplier + increment_;
    const auto xorshifted = static_cast<std::uint32_t>(((old_state >> 18U) ^ old_state) >> 27U);
    const auto rotation = static_cast<std::uint32_t>(old_state >> 59U);
    return (xorshifted >> rotation) | (xorshifted << ((32U - rotation) & 31U));
  }

  /// 64 random bits from two outputs (high word first).
  std::uint64_t next_u64() noexcept {
    const std::uint64_t high = next_u32();
    return (high << 32U) | next_u32();
  }

  /// Uniform integer in [0, bound), without modulo bias. Precondition: bound > 0.
  std::uint32_t uniform_below(std::uint32_t bound) noexcept {
    const std::uint32_t threshold = (0U - bound) % bound;  // 2^32 mod bound
    for (;;) {
      const std::uint32_t value = next_u32();
      if (value >= threshold) {
        return value % bound;
      }
    }
  }

  /// Uniform integer in [low, high]. Precondition: low <= high and high - low < 2^32 - 1.
  std::int64_t uniform_int(std::int64_t low, std::int64_t high) noexcept {
    const auto span = static_cast<std::uint32_t>(static_cast<std::uint64_t>(high - low) + 1U);
    return low + static_cast<std::int64_t>(uniform_below(span));
  }

  /// Uniform real in [0, 1) with 53 random bits.
  double uniform_real() noexcept {
    constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
    return static_cast<double>(next_u64() >> 11U) * kTwoToMinus53;
  }

  /// Uniform real in [low, high).
  double uniform_real(double low, double high) noexcept {
    return low + (high - low) * uniform_real();
  }

  /// True with probability p (p <= 0: never, p >= 1: always).
  bool bernoulli(double p) noexcept { return uniform_real() < p; }

  /// Standard normal variate (Box-Muller on two uniform draws; deterministic, no cached spare).
  double normal() noexcept;

  friend bool operator==(const Pcg32& a, const Pcg32& b) noexcept {
    return a.state_ == b.state_ && a.increment_ == b.increment_;
  }

 private:
  static constexpr std::uint64_t kMultiplier = 6364136223846793005ULL;

  std::uint64_t state_ = 0;
  std::uint64_t increment_ = 0;
};

}  // namespace lcv

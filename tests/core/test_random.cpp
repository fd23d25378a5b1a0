#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "allocation_guard.hpp"
#include "lcv/core/random.hpp"

// The reference pcg32-demo of O'Neill's pcg-c-basic (pcg-random.org), seed 42, sequence 54:
// six raw outputs, then 65 coin tosses (bounded by 2) and 33 dice rolls (bounded by 6, plus 1).
// The same test runs natively and under qemu-aarch64, which shows the sequences are identical.
TEST(Pcg32, ReproducesTheReferenceDemo) {
  lcv::Pcg32 random(42, 54);
  const std::array<std::uint32_t, 6> expected = {0xa15c02b7U, 0x7b47f409U, 0xba1d3330U,
                                                 0x83d2f293U, 0xbfa4784bU, 0xcbed606eU};
  for (const std::uint32_t value : expected) {
    EXPECT_EQ(random.next_u32(), value);
  }
  std::string coins;
  for (int i = 0; i < 65; ++i) {
    coins += random.uniform_below(2) != 0 ? 'H' : 'T';
  }
  EXPECT_EQ(coins, "HHTTTHTHHHTHTTTHHHHHTTTHHHTHTHTHTTHTTTHHHHHHTTTTHHTTTTTHTTTTTTTHT");
  std::string rolls;
  for (int i = 0; i < 33; ++i) {
    rolls += std::to_string(random.uniform_below(6) + 1) + (i + 1 < 33 ? " " : "");
  }
  EXPECT_EQ(rolls, "3 4 1 1 2 2 3 2 4 3 2 4 3 3 5 2 3 1 3 1 5 1 4 1 5 6 4 6 6 2 6 3 3");
}

TEST(Pcg32, SameSeedSameSequenceOtherSeedOtherSequence) {
  lcv::Pcg32 a(123, 9);
  lcv::Pcg32 b(123, 9);
  lcv::Pcg32 other_stream(123, 10);
  int differences = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint32_t value = a.next_u32();
    ASSERT_EQ(value, b.next_u32());
    differences += value != other_stream.next_u32() ? 1 : 0;
  }
  EXPECT_GT(differences, 990);
  EXPECT_TRUE(a == b);
  lcv::Pcg32 copy = a;  // a copy continues the same sequence
  EXPECT_EQ(copy.next_u64(), a.next_u64());
}

// With bound 3 * 2^30, "raw % bound" maps [0, 2^32) so that values below 2^30 come up twice as
// often (probability 1/2 instead of 1/3). Rejection sampling must give 1/3.
TEST(Pcg32, BoundedIntegersHaveNoModuloBias) {
  constexpr std::uint32_t kBound = 3U << 30U;
  lcv::Pcg32 random(5, 5);
  constexpr int kDraws = 60000;
  int low = 0;
  for (int i = 0; i < kDraws; ++i) {
    const std::uint32_t value = random.uniform_below(kBound);
    ASSERT_LT(value, kBound);
    low += value < (1U << 30U) ? 1 : 0;
  }
  const double fraction = static_cast<double>(low) / kDraws;
  // 1/3 with a standard deviation of 0.0019; biased modulo would give 0.5.
  EXPECT_NEAR(fraction, 1.0 / 3.0, 0.01);
}

TEST(Pcg32, SmallBoundsAreUniform) {
  lcv::Pcg32 random(77, 1);
  constexpr int kBins = 7;
  constexpr int kDraws = 70000;
  std::array<int, kBins> counts{};
  for (int i = 0; i < kDraws; ++i) {
    ++counts[random.uniform_below(kBins)];
  }
  double chi2 = 0.0;
  const double expected = static_cast<double>(kDraws) / kBins;
  for (const int count : counts) {
    chi2 += (count - expected) * (count - expected) / expected;
  }
  EXPECT_LT(chi2, 22.46);  // chi-square, 6 degrees of freedom, p = 0.001
}

TEST(Pcg32, RealsAndIntegersInRange) {
  lcv::Pcg32 random(1, 2);
  double sum = 0.0;
  double sum_squares = 0.0;
  lcv::test::AllocationGuard guard;
  for (int i = 0; i < 100000; ++i) {
    const double u = random.uniform_real();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const std::int64_t value = random.uniform_int(-3, 3);
    ASSERT_GE(value, -3);
    ASSERT_LE(value, 3);
    const double z = random.normal();
    sum += z;
    sum_squares += z * z;
  }
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_NEAR(sum / 100000, 0.0, 0.02);
  EXPECT_NEAR(sum_squares / 100000, 1.0, 0.03);
  EXPECT_EQ(random.uniform_below(1), 0U);
}

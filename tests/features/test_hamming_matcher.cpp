#include <gtest/gtest.h>

#include <vector>

#include "allocation_guard.hpp"
#include "lcv/core/random.hpp"
#include "lcv/features/hamming_matcher.hpp"

namespace lcv {
namespace {

std::uint32_t naive_distance(const Descriptor256& a, const Descriptor256& b) {
  std::uint32_t bits = 0;
  for (int w = 0; w < 4; ++w) {
    for (int bit = 0; bit < 64; ++bit) {
      bits += static_cast<std::uint32_t>(((a.words[w] ^ b.words[w]) >> bit) & 1U);
    }
  }
  return bits;
}

// Second-set descriptors are noisy copies of some first-set ones (flip `flips` random bits), plus
// unrelated ones.
void make_sets(std::vector<Descriptor256>* first, std::vector<Descriptor256>* second, int flips) {
  Pcg32 generator(17, 3);
  first->resize(300);
  for (auto& d : *first) {
    for (auto& w : d.words) {
      w = generator.next_u64();
    }
  }
  second->clear();
  for (int i = 0; i < 200; ++i) {
    Descriptor256 d = (*first)[static_cast<std::size_t>(i)];
    for (int f = 0; f < flips; ++f) {
      const auto bit = generator.uniform_below(256);
      d.words[bit / 64] ^= std::uint64_t{1} << (bit % 64);
    }
    second->push_back(d);
  }
  for (int i = 0; i < 150; ++i) {
    Descriptor256 d;
    for (auto& w : d.words) {
      w = generator.next_u64();
    }
    second->push_back(d);
  }
}

TEST(HammingMatcher, DistanceAgreesWithBitByBitCount) {
  std::vector<Descriptor256> first, second;
  make_sets(&first, &second, 20);
  std::vector<std::uint16_t> row(second.size());
  hamming_distance_row(first[3], second.data(), static_cast<std::uint32_t>(second.size()),
                       row.data());
  for (std::size_t j = 0; j < second.size(); ++j) {
    ASSERT_EQ(row[j], naive_distance(first[3], second[j]));
    ASSERT_EQ(hamming_distance(first[3], second[j]), naive_distance(first[3], second[j]));
  }
}

TEST(HammingMatcher, MatchesTheNaiveRatioAndMutualDefinitionWithoutAllocating) {
  std::vector<Descriptor256> first, second;
  make_sets(&first, &second, 40);
  HammingMatchOptions options;
  HammingMatcher matcher;
  ASSERT_TRUE(matcher.init(500, options).ok());
  std::vector<DescriptorMatch> matches(first.size());
  const test::AllocationGuard guard;
  const std::uint32_t count =
      matcher.match(first.data(), static_cast<std::uint32_t>(first.size()), second.data(),
                    static_cast<std::uint32_t>(second.size()), matches.data());
  EXPECT_EQ(guard.allocations(), 0U);
  // The naive definition.
  std::vector<DescriptorMatch> expected;
  for (std::uint32_t i = 0; i < first.size(); ++i) {
    std::uint32_t best = 999, second_best = 999, best_j = 0;
    for (std::uint32_t j = 0; j < second.size(); ++j) {
      const std::uint32_t d = naive_distance(first[i], second[j]);
      if (d < best) {
        second_best = best;
        best = d;
        best_j = j;
      } else if (d < second_best) {
        second_best = d;
      }
    }
    std::uint32_t reverse_best = 999, reverse_i = 0;
    for (std::uint32_t k = 0; k < first.size(); ++k) {
      const std::uint32_t d = naive_distance(first[k], second[best_j]);
      if (d < reverse_best) {
        reverse_best = d;
        reverse_i = k;
      }
    }
    if (best <= options.max_distance &&
        static_cast<float>(best) < options.ratio * static_cast<float>(second_best) &&
        reverse_i == i) {
      expected.push_back({i, best_j, best});
    }
  }
  ASSERT_EQ(count, expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(matches[k].first, expected[k].first);
    EXPECT_EQ(matches[k].second, expected[k].second);
    EXPECT_EQ(matches[k].distance, expected[k].distance);
  }
  // 40 flipped bits of 256 keep the copies far closer than unrelated descriptors (~128 bits).
  EXPECT_EQ(count, 200U);
}

TEST(HammingMatcher, HandlesEmptyAndOversizedSets) {
  std::vector<Descriptor256> first, second;
  make_sets(&first, &second, 10);
  HammingMatcher matcher;
  ASSERT_TRUE(matcher.init(100, HammingMatchOptions{}).ok());
  std::vector<DescriptorMatch> matches(first.size());
  EXPECT_EQ(matcher.match(first.data(), 0, second.data(), 10, matches.data()), 0U);
  // Both sets cut to their first 100: first[0..100) match second[0..100).
  EXPECT_EQ(matcher.match(first.data(), 300, second.data(), 350, matches.data()), 100U);
  HammingMatchOptions bad;
  bad.ratio = 0.0F;
  EXPECT_FALSE(matcher.init(10, bad).ok());
}

}  // namespace
}  // namespace lcv

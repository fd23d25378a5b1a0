#include "orb_pattern_learner.hpp"

#include <algorithm>
#include <numeric>

#include "lcv/core/random.hpp"

namespace lcv {

namespace {

__extension__ typedef unsigned __int128 U128;  // GCC and Clang on x86-64 and aarch64

std::int64_t divide_rounded(std::int64_t numerator, std::int64_t denominator) noexcept {
  return numerator >= 0 ? (numerator + denominator / 2) / denominator
                        : -((-numerator + denominator / 2) / denominator);
}

std::uint32_t popcount_and(const std::uint64_t* a, const std::uint64_t* b,
                           std::size_t words) noexcept {
  std::uint32_t count = 0;
  for (std::size_t w = 0; w < words; ++w) {
    count += static_cast<std::uint32_t>(__builtin_popcountll(a[w] & b[w]));
  }
  return count;
}

// |correlation(i, j)| < threshold / 1000, exactly (header comment, step 4).
bool below_threshold(std::uint64_t n, std::uint64_t ni, std::uint64_t nj, std::uint64_t nij,
                     std::uint64_t threshold_permille) noexcept {
  const auto both = static_cast<std::int64_t>(n * nij);
  const auto product = static_cast<std::int64_t>(ni * nj);
  const std::int64_t covariance = both - product;  // |.| <= n^2
  const auto magnitude = static_cast<std::uint64_t>(covariance < 0 ? -covariance : covariance);
  const U128 left = U128{magnitude} * magnitude * 1000000U;
  const U128 right =
      U128{threshold_permille * threshold_permille} * (ni * (n - ni)) * (nj * (n - nj));
  return left < right;
}

}  // namespace

OrbPatchSet::OrbPatchSet(std::int32_t radius) : radius_(radius) {
  for (std::int32_t y = -radius; y <= radius; ++y) {
    for (std::int32_t x = -radius; x <= radius; ++x) {
      const bool inside = x * x + y * y <= radius * radius;
      grid_.push_back(inside ? static_cast<std::int32_t>(point_x_.size()) : -1);
      if (inside) {
        point_x_.push_back(x);
        point_y_.push_back(y);
      }
    }
  }
  values_.resize(point_x_.size());
}

std::int32_t OrbPatchSet::point_index(std::int32_t x, std::int32_t y) const noexcept {
  if (x < -radius_ || x > radius_ || y < -radius_ || y > radius_) {
    return -1;
  }
  const std::int32_t side = 2 * radius_ + 1;
  return grid_[static_cast<std::size_t>((y + radius_) * side + (x + radius_))];
}

bool OrbPatchSet::add_feature(const FastOrbExtractor& extractor, std::uint32_t index) {
  FastOrbFeatureOrigin origin;
  if (!extractor.last_feature_origin(index, &origin)) {
    return false;
  }
  std::uint16_t patch[FastOrbExtractor::kPatchSide * FastOrbExtractor::kPatchSide];
  if (!extractor.last_smoothed_patch(index, patch)) {
    return false;
  }
  constexpr std::int32_t kRadius = FastOrbExtractor::kPatchRadius;
  constexpr std::int32_t kSide = static_cast<std::int32_t>(FastOrbExtractor::kPatchSide);
  const std::size_t points = point_x_.size();
  std::vector<std::size_t> offsets(points);
  for (std::size_t k = 0; k < points; ++k) {
    std::int32_t rx = 0;
    std::int32_t ry = 0;
    rotate_orb_point(origin.angle_bins, origin.angle_bin, point_x_[k], point_y_[k], &rx, &ry);
    if (rx < -kRadius || rx > kRadius || ry < -kRadius || ry > kRadius) {
      return false;
    }
    offsets[k] = static_cast<std::size_t>((ry + kRadius) * kSide + rx + kRadius);
  }
  for (std::size_t k = 0; k < points; ++k) {
    values_[k].push_back(patch[offsets[k]]);
  }
  ++patches_;
  return true;
}

bool OrbPatchSet::bit(const OrbPatternPair& pair, std::uint32_t patch) const noexcept {
  const std::int32_t p = point_index(pair.px, pair.py);
  const std::int32_t q = point_index(pair.qx, pair.qy);
  return values_[static_cast<std::size_t>(p)][patch] < values_[static_cast<std::size_t>(q)][patch];
}

Status learn_orb_pattern(const OrbPatchSet& patches, const OrbPatternLearnerOptions& options,
                         OrbPatternLearned* learned) {
  if (learned == nullptr || patches.patch_count() == 0) {
    return Status::error(StatusCode::kInvalidArgument, "learn_orb_pattern: no patches");
  }
  if (options.tests == 0 || options.first_threshold_permille == 0 ||
      options.threshold_step_permille == 0 || options.max_threshold_permille > 1000 ||
      options.min_separation < 1 || options.radius != patches.radius()) {
    return Status::error(StatusCode::kOutOfRange,
                         "learn_orb_pattern: tests %u, thresholds %u + k * %u (<= %u <= 1000), "
                         "min_separation %d (>= 1) or radius %d (patches: %d) out of range",
                         options.tests, options.first_threshold_permille,
                         options.threshold_step_permille, options.max_threshold_permille,
                         options.min_separation, options.radius, patches.radius());
  }
  *learned = OrbPatternLearned{};
  const std::vector<std::int32_t>& px = patches.point_x();
  const std::vector<std::int32_t>& py = patches.point_y();
  const auto points = static_cast<std::uint32_t>(px.size());
  // Step 2: the candidate pairs, raster order.
  std::vector<std::uint32_t> first;
  std::vector<std::uint32_t> second;
  for (std::uint32_t i = 0; i < points; ++i) {
    for (std::uint32_t j = i + 1; j < points; ++j) {
      const std::int32_t dx = px[i] > px[j] ? px[i] - px[j] : px[j] - px[i];
      const std::int32_t dy = py[i] > py[j] ? py[i] - py[j] : py[j] - py[i];
      if (std::max(dx, dy) >= options.min_separation) {
        first.push_back(i);
        second.push_back(j);
      }
    }
  }
  std::vector<std::uint32_t> chosen(first.size());
  std::iota(chosen.begin(), chosen.end(), 0U);
  if (options.candidate_tests > 0 && options.candidate_tests < chosen.size()) {
    Pcg32 random(options.seed, 1);
    const auto total = static_cast<std::uint32_t>(chosen.size());
    for (std::uint32_t k = 0; k < options.candidate_tests; ++k) {
      const std::uint32_t pick = k + random.uniform_below(total - k);
      std::swap(chosen[k], chosen[pick]);
    }
    chosen.resize(options.candidate_tests);
    std::sort(chosen.begin(), chosen.end());
  }
  const auto candidates = static_cast<std::uint32_t>(chosen.size());
  // Step 3: bits and counts.
  const std::uint32_t n = patches.patch_count();
  const std::size_t words = (std::size_t{n} + 63U) / 64U;
  std::vector<std::uint64_t> bits(std::size_t{candidates} * words, 0U);
  std::vector<std::uint32_t> ones(candidates, 0U);
  for (std::uint32_t c = 0; c < candidates; ++c) {
    const std::uint32_t p = first[chosen[c]];
    const std::uint32_t q = second[chosen[c]];
    std::uint64_t* const row = bits.data() + std::size_t{c} * words;
    const std::uint16_t* const vp = patches.values(p);
    const std::uint16_t* const vq = patches.values(q);
    std::uint32_t count = 0;
    for (std::uint32_t base = 0; base < n; base += 64U) {
      const std::uint32_t end = std::min(n, base + 64U);
      std::uint64_t word = 0;
      for (std::uint32_t k = base; k < end; ++k) {
        word |= std::uint64_t{vp[k] < vq[k]} << (k - base);
      }
      row[base / 64U] = word;
      count += static_cast<std::uint32_t>(__builtin_popcountll(word));
    }
    ones[c] = count;
  }
  std::vector<std::uint32_t> order;
  for (std::uint32_t c = 0; c < candidates; ++c) {
    const std::int64_t d = 2 * std::int64_t{ones[c]} - n;
    const std::uint64_t distance = static_cast<std::uint64_t>(d < 0 ? -d : d);
    const bool capped = options.max_bias_permille > 0 &&
                        distance * 1000U > std::uint64_t{2U} * options.max_bias_permille * n;
    if (ones[c] != 0 && ones[c] != n && !capped) {
      order.push_back(c);
    }
  }
  auto bias = [&](std::uint32_t c) {
    const std::int64_t d = 2 * std::int64_t{ones[c]} - n;
    return d < 0 ? -d : d;
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return bias(a) < bias(b); });
  // Steps 4 and 5.
  std::vector<std::uint32_t> kept;
  std::uint32_t passes = 0;
  std::uint32_t threshold = options.first_threshold_permille;
  for (; threshold <= options.max_threshold_permille;
       threshold += options.threshold_step_permille) {
    ++passes;
    kept.clear();
    for (const std::uint32_t c : order) {
      const std::uint64_t* const row = bits.data() + std::size_t{c} * words;
      bool keep = true;
      for (const std::uint32_t k : kept) {
        const std::uint32_t both = popcount_and(row, bits.data() + std::size_t{k} * words, words);
        if (!below_threshold(n, ones[c], ones[k], both, threshold)) {
          keep = false;
          break;
        }
      }
      if (keep) {
        kept.push_back(c);
        if (kept.size() == options.tests) {
          break;
        }
      }
    }
    if (kept.size() == options.tests) {
      break;
    }
  }
  learned->candidates = candidates;
  learned->passes = passes;
  learned->patches = n;
  if (kept.size() != options.tests) {
    return Status::error(StatusCode::kNotFound,
                         "learn_orb_pattern: no threshold up to %u per mille keeps %u of %u "
                         "candidate tests on %u patches (%zu kept)",
                         options.max_threshold_permille, options.tests, candidates, n, kept.size());
  }
  learned->threshold_permille = threshold;
  for (const std::uint32_t c : kept) {
    const std::uint32_t p = first[chosen[c]];
    const std::uint32_t q = second[chosen[c]];
    learned->pairs.push_back(
        OrbPatternPair{static_cast<std::int8_t>(px[p]), static_cast<std::int8_t>(py[p]),
                       static_cast<std::int8_t>(px[q]), static_cast<std::int8_t>(py[q])});
    learned->ones.push_back(ones[c]);
  }
  return Status();
}

void random_orb_pattern(std::uint32_t patch_size, OrbPatternPair* pairs) noexcept {
  // Coordinates ~ N(0, (patch_size / 5)^2) (BRIEF, Calonder et al. ECCV 2010, sampling G II): the
  // sum of 12 uniforms on [0, 2^16) minus 6 * 2^16 has mean 0 and standard deviation 2^16.
  Pcg32 random(0x4c43564f52423031ULL, patch_size);  // "LCVORB01"
  const std::int64_t denominator = std::int64_t{5} << 16U;
  auto draw_point = [&](std::int8_t* out_x, std::int8_t* out_y) {
    for (;;) {
      std::int64_t coordinate[2];
      for (std::int64_t& value : coordinate) {
        std::int64_t sum = 0;
        for (int k = 0; k < 12; ++k) {
          sum += random.uniform_below(1U << 16U);
        }
        value = divide_rounded((sum - (std::int64_t{6} << 16U)) * patch_size, denominator);
      }
      const std::int64_t radius = FastOrbExtractor::kPatchRadius;
      if (coordinate[0] * coordinate[0] + coordinate[1] * coordinate[1] <= radius * radius) {
        *out_x = static_cast<std::int8_t>(coordinate[0]);
        *out_y = static_cast<std::int8_t>(coordinate[1]);
        return;
      }
    }
  };
  std::uint32_t count = 0;
  while (count < FastOrbExtractor::kDescriptorPairs) {
    OrbPatternPair pair;
    draw_point(&pair.px, &pair.py);
    draw_point(&pair.qx, &pair.qy);
    if (pair.px == pair.qx && pair.py == pair.qy) {
      continue;
    }
    bool repeated = false;
    for (std::uint32_t i = 0; i < count && !repeated; ++i) {
      const OrbPatternPair& other = pairs[i];
      const bool same =
          other.px == pair.px && other.py == pair.py && other.qx == pair.qx && other.qy == pair.qy;
      const bool swapped =
          other.px == pair.qx && other.py == pair.qy && other.qx == pair.px && other.qy == pair.py;
      repeated = same || swapped;
    }
    if (!repeated) {
      pairs[count++] = pair;
    }
  }
}

}  // namespace lcv

// Synthetic training and query data for the place-recognition tests and benchmark: "places" are
// sets of prototype descriptors; an image of a place draws its descriptors from the place's
// prototypes with a few bits flipped, so that images of one place share words.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lcv/core/random.hpp"
#include "lcv/features/descriptor.hpp"

namespace lcv::test {

inline Descriptor256 random_descriptor(Pcg32& rng) {
  Descriptor256 d;
  for (auto& word : d.words) {
    word = rng.next_u64();
  }
  return d;
}

inline Descriptor256 flip_bits(Descriptor256 d, std::uint32_t bits, Pcg32& rng) {
  for (std::uint32_t i = 0; i < bits; ++i) {
    const std::uint32_t bit = rng.uniform_below(256);
    d.words[bit / 64U] ^= std::uint64_t{1} << (bit % 64U);
  }
  return d;
}

/// `images` images of `descriptors_per_image` descriptors each, drawn from a pool of
/// `prototypes` random descriptors: image i uses the prototypes of place i % places.
struct SyntheticImages {
  std::vector<Descriptor256> descriptors;
  std::vector<std::size_t> offsets;
  std::uint32_t images = 0;
  std::uint32_t per_image = 0;
  const Descriptor256* image(std::uint32_t i) const { return descriptors.data() + offsets[i]; }
};

inline SyntheticImages make_synthetic_images(std::uint32_t images, std::uint32_t places,
                                             std::uint32_t per_image, std::uint32_t noise_bits,
                                             std::uint64_t seed) {
  Pcg32 rng(seed, 7);
  std::vector<Descriptor256> prototypes(static_cast<std::size_t>(places) * per_image);
  for (auto& p : prototypes) {
    p = random_descriptor(rng);
  }
  SyntheticImages result;
  result.images = images;
  result.per_image = per_image;
  result.offsets.push_back(0);
  for (std::uint32_t i = 0; i < images; ++i) {
    const std::uint32_t place = i % places;
    for (std::uint32_t f = 0; f < per_image; ++f) {
      result.descriptors.push_back(
          flip_bits(prototypes[static_cast<std::size_t>(place) * per_image + f], noise_bits, rng));
    }
    result.offsets.push_back(result.descriptors.size());
  }
  return result;
}

}  // namespace lcv::test

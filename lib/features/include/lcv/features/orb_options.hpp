// OrbOptions: the settings of lcv's ORB feature extractors (the own FastOrbExtractor, the
// pipeline's default, and OpenCV's cv::ORB behind the same OrbExtractor facade, kept as the
// reference).
//
// Contract
// - Plain struct with in-class defaults; no allocation. The extractors check the ranges in init().
#pragma once

#include <cstdint>

namespace lcv {

/// Which implementation OrbExtractor runs.
enum class OrbImplementation : std::uint8_t {
  kOwn = 0,     ///< FastOrbExtractor (fast_orb.hpp): allocation-free, bounded, bit-identical
  kOpenCv = 1,  ///< cv::ORB + grid bucketing: the reference (allocates inside OpenCV)
};

struct OrbOptions {
  /// The default stays OpenCV's until the own extractor's loop quality matches it (docs/vision.md).
  OrbImplementation implementation = OrbImplementation::kOpenCv;
  /// Features kept per image (the verifier's cost is quadratic in it).
  std::uint32_t max_features = 500;
  /// Candidates before the final selection (must be >= max_features): for OpenCV, what cv::ORB is
  /// asked for; for the own extractor, the sum of the per-cell heap capacities (about).
  std::uint32_t candidate_features = 1500;
  std::uint32_t grid_columns = 8;
  std::uint32_t grid_rows = 6;
  /// ORB pyramid: levels and scale ratio between them (OpenCV's defaults).
  std::uint32_t pyramid_levels = 8;
  float scale_factor = 1.2F;
  /// Border without features, and the rBRIEF patch size (OpenCV's defaults, 31 each).
  std::uint32_t edge_threshold = 31;
  std::uint32_t patch_size = 31;
  /// FAST threshold on grey-level differences (OpenCV's default 20).
  std::uint32_t fast_threshold = 20;
  /// Own extractor: the steered pattern is rotated to the nearest of this many orientations (a
  /// divisor of 360). 120 (3 degrees, the default since 2026-12-18; 30 of 12 degrees before): the
  /// coarsest bins whose steering error, half a bin at the pattern's radius of 15 px, stays below
  /// the half pixel to which every rotated point is rounded anyway (15 x 1.5 degrees = 0.39 px;
  /// docs/vision.md "Angle bins"). Each bin costs 2 kB of tables at init() and nothing per call
  /// (cv::ORB rotates its pattern exactly and ignores this).
  std::uint32_t angle_bins = 120;
  /// Largest image the own extractor accepts: its pyramid buffers are sized for it at init().
  std::uint32_t max_image_width = 752;
  std::uint32_t max_image_height = 480;
};

}  // namespace lcv

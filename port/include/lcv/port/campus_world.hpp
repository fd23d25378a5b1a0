// CampusWorld and StereoRenderer: the procedural campus of the software-in-the-loop camera
// (port/sim) and its column ray-casting renderer. See docs/simulator.md.
//
// World model (planar, z up, x-y the ground plane)
// - The street grid of lcv::campus_route: street centre lines x = i * block (i = 0..blocks_x) and
//   y = j * block (j = 0..blocks_y); the streets run on across the whole world, which spans one
//   extra ring of blocks around the grid ([-block, (blocks + 1) * block] on each axis).
// - Every block (the ring included) holds buildings along each side that faces a street of the
//   grid: axis-aligned boxes whose street facade stands `setback_metres` from the street centre
//   line, widths, gaps, depths and heights drawn from a Pcg32 seeded with the world seed.
// - Each street facade has its own procedural texture (wall pattern, grid of framed windows, door,
//   sign, noise), except a fraction `repeated_fraction` of them, which copy one of
//   `repeated_textures` building templates (same texture, width and height): look-alike places.
//   Side and back walls share a few plain textures. Textures are 8-bit, column-major, tiled in u.
// - The ground is one 8-bit map over the world (asphalt noise, dashed centre lines, crosswalks,
//   curbs, paving slabs, manhole covers at random places, courtyard noise); the sky a gradient.
// - Optional moving occluders: boxes ("vehicles") driving along the streets, placed by frame index.
//
// World along a route (build_along: the world of a KITTI trajectory, SimCamera with
// kitti_pose_path)
// - The streets are where the route drives: an occupancy grid of `corridor_cell_metres` cells,
//   aligned to multiples of the cell in absolute coordinates, marks as street every cell whose
//   centre lies within `setback_metres` of the route polyline (sampled every half cell). Walls
//   stand on every edge between a street cell and a non-street cell, so the route runs in a closed
//   canyon: every route position is at least setback_metres - corridor_cell_metres / sqrt(2) from
//   every wall (test). The boundary is traced into closed contours (street on the right, a fixed
//   right-first rule at diagonal touches); collinear edges merge into straight pieces (streets
//   off the axes become staircases of corridor cells).
// - Each contour is cut into buildings of min..max_building_width with gaps of min..max_gap
//   between them (a gap is a plain wall of min_height in the facade line); a building spans the
//   contour across corners with a continuous texture coordinate. Every draw of a building (width,
//   height, tint, gap, look-alike template or not) and its texture come from a Pcg32 seeded with
//   the world seed and the building's start cell in absolute coordinates: the same place looks
//   the same on every pass of the route. The same repeated_fraction of look-alike templates as the
//   grid world; the last building of a contour stretches to close it.
// - Ground map and ray grid over the route's bounding box plus setback_metres + 2 corridor cells,
//   the ground at the coarser texel max(ground_texel_metres, along_ground_texel_metres) (0.2 m by
//   default: KITTI 00's 590 x 522 m at 0.1 m would be 31 MB, 7.7 MB at 0.2 m); options() reports
//   the texel used. min_depth / max_depth are not used (the land between streets is solid).
//   Asphalt within street_half_width_metres of the route, a curb ring, a dashed centre line on
//   the route, paving slabs on the rest of the street cells, covers and patches every ~20 m.
// - Occluders drive along the route polyline (both directions, right of their direction).
//
// Rendering (StereoRenderer::render): an ideal rectified stereo pair, right camera at +baseline on
// the camera x axis, pinhole with the same intrinsics, camera axis horizontal at camera_height.
// Per image column one ray through a uniform grid of cells holding wall-segment lists (DDA,
// Amanatides & Woo, Eurographics 1987): cost O(cells crossed + segments in them). The wall
// column spans the rows between the projected top and bottom; below it floor casting (the row
// gives the depth, the column the direction: one ground-map lookup per pixel); above it the sky.
// Per-frame sensor noise and exposure gain come from the seed and the frame index.
// With a Bayer pattern each image is the mosaic of an RGB rendering (wall tints).
//
// Contract
// - CampusWorld::build(), build_along() and StereoRenderer::init() allocate (textures: 20 KB per
//   facade at the defaults; ground map: 1 byte per ground texel, 10.8 MB for the default 4 x 3
//   grid). build_along() also holds the route polyline (24 bytes per pose) and allocates, while it
//   runs, the occupancy grid and edge flags (3 bytes per corridor cell: ~0.3 MB for KITTI 00). Its
//   cost: O(route samples * (setback / cell)^2 + cells + boundary edges + texels).
// - StereoRenderer::render() never allocates; cost O(columns * cells crossed + pixels), measured by
//   lcv_bench_sim (docs/simulator.md).
// - Deterministic: same options, seed, pose and frame index give bit-identical images on every
//   platform: x86-64 and aarch64 give the same bytes (test). Float arithmetic compiled with
//   -ffp-contract=off, no libm transcendental on the frame path (sim_sin_cos), integer textures
//   and noise, every random draw in its own statement (docs/simulator.md, determinism).
// - Errors (kInvalidArgument) name the option that is out of range.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "lcv/capture/stereo_decoder.hpp"
#include "lcv/core/status.hpp"
#include "lcv/evaluation/route.hpp"
#include "lcv/geometry/se2.hpp"

namespace lcv::port {

struct CampusWorldOptions {
  double setback_metres = 8.0;            ///< facade line from the street centre line
  double street_half_width_metres = 5.0;  ///< asphalt half width (curb line)
  double min_building_width = 7.0;        ///< metres along the street
  double max_building_width = 16.0;
  double min_gap = 1.0;  ///< metres between neighbouring buildings
  double max_gap = 5.0;
  double min_height = 8.0;
  double max_height = 20.0;
  double min_depth = 8.0;  ///< metres from the facade into the block
  double max_depth = 14.0;
  /// Fraction of street facades that copy one of `repeated_textures` templates (look-alikes).
  double repeated_fraction = 0.25;
  std::uint32_t repeated_textures = 4;
  double texel_metres = 0.125;       ///< facade texture resolution
  double ground_texel_metres = 0.1;  ///< ground map resolution
  double cell_metres = 4.0;          ///< ray-casting grid cell
  /// build_along(): occupancy grid cell of the street corridor (walls stand on its edges).
  double corridor_cell_metres = 2.0;
  /// build_along(): ground map resolution (the larger of this and ground_texel_metres).
  double along_ground_texel_metres = 0.2;
  std::uint32_t occluders = 0;  ///< moving boxes on the streets (0: none)
  double occluder_metres_per_frame = 0.3;
};

/// One vertical wall: a segment on the ground from (x0, y0) along the unit vector (dx, dy).
struct WallSegment {
  float x0 = 0.0F;
  float y0 = 0.0F;
  float dx = 1.0F;
  float dy = 0.0F;
  float length = 0.0F;
  float height = 0.0F;
  float u_offset = 0.0F;                    ///< texture coordinate (metres) at (x0, y0)
  std::uint32_t texture = 0;                ///< index into the texture array
  std::uint16_t tint[3] = {256, 256, 256};  ///< R, G, B gains in 1/256 (<= 256)
};

/// A street facade (for tests and tools): where it is and which texture it shows.
struct Facade {
  std::uint32_t segment = 0;  ///< index into segments()
  std::uint32_t texture = 0;
  bool repeated = false;  ///< shows a look-alike template texture
  double centre_x = 0.0;
  double centre_y = 0.0;
  double normal_x = 0.0;  ///< unit normal towards the street
  double normal_y = 0.0;
  double width = 0.0;
  double height = 0.0;
};

/// Sine and cosine of one angle.
struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};

/// The renderer's own sine and cosine (the camera heading): Cody-Waite reduction to
/// [-pi/4, pi/4] with a 3-part pi/2 and the fdlibm kernel polynomials, a fixed sequence of IEEE
/// double operations compiled without FMA contraction, so every platform gets the same bits
/// whatever its libm. Within 2e-16 of the true values for |angle| <= 1e5 (headings lie in
/// [-pi, pi)); NaN for non-finite angles and |angle| > 1e9. O(1), no allocation.
[[nodiscard]] SinCos sim_sin_cos(double angle) noexcept;

/// Result of one ray.
struct RayHit {
  bool hit = false;
  float depth = 0.0F;  ///< distance along the ray parameter (the camera depth Z for image rays)
  float along = 0.0F;  ///< metres along the segment from its start
  std::uint32_t segment = 0;  ///< static segment, or kOccluderBit | occluder segment
};

class CampusWorld {
 public:
  static constexpr std::uint32_t kOccluderBit = 0x80000000U;

  CampusWorld() noexcept = default;
  CampusWorld(const CampusWorld&) = delete;
  CampusWorld& operator=(const CampusWorld&) = delete;

  /// Builds the world around the street grid of `grid` (block_metres, blocks_x, blocks_y; its
  /// other fields are ignored); every random choice comes from `seed`.
  [[nodiscard]] Status build(const CampusWorldOptions& options, const CampusRouteOptions& grid,
                             std::uint64_t seed);

  /// Builds the world along `route` (see "World along a route" above): the streets follow its
  /// positions; every random choice comes from `seed` and the place. kInvalidArgument when the
  /// route has fewer than 2 poses, a non-finite position, travels less than corridor_cell_metres,
  /// spans more than 100 km, or an option is out of range (corridor_cell_metres must be in
  /// [0.25, setback_metres / 2]).
  [[nodiscard]] Status build_along(const CampusWorldOptions& options, const Route& route,
                                   std::uint64_t seed);

  /// Casts a ray from (x, y) along (dx, dy) (not necessarily unit) up to parameter max_t; tests
  /// the static walls (grid DDA) and the first `occluder_count` occluder segments. No allocation.
  [[nodiscard]] RayHit cast(float x, float y, float dx, float dy, float max_t,
                            const WallSegment* occluders,
                            std::uint32_t occluder_count) const noexcept;

  /// Fills up to 4 * options.occluders segments with the occluders at `frame`; returns the count.
  std::uint32_t occluders_at(std::uint64_t frame, WallSegment* out,
                             std::uint32_t capacity) const noexcept;

  [[nodiscard]] const std::vector<WallSegment>& segments() const noexcept { return segments_; }
  [[nodiscard]] const std::vector<Facade>& facades() const noexcept { return facades_; }
  [[nodiscard]] const CampusWorldOptions& options() const noexcept { return options_; }
  [[nodiscard]] bool built() const noexcept { return built_; }

  /// Texture column (texture_height() texels, row 0 at the ground) of texture `texture` at u.
  [[nodiscard]] const std::uint8_t* texture_column(std::uint32_t texture,
                                                   std::uint32_t u) const noexcept {
    return textures_.get() +
           (std::size_t{texture} * texture_width_ + (u & texture_mask_)) * texture_height_;
  }
  [[nodiscard]] std::uint32_t texture_width() const noexcept { return texture_width_; }
  [[nodiscard]] std::uint32_t texture_height() const noexcept { return texture_height_; }
  [[nodiscard]] std::uint32_t texture_count() const noexcept { return texture_count_; }

  /// Ground map: value at texel (ix, iy) of the map whose texel (0, 0) starts at ground_origin.
  [[nodiscard]] const std::uint8_t* ground() const noexcept { return ground_.get(); }
  [[nodiscard]] std::uint32_t ground_width() const noexcept { return ground_width_; }
  [[nodiscard]] std::uint32_t ground_height() const noexcept { return ground_height_; }
  [[nodiscard]] double ground_origin_x() const noexcept { return origin_x_; }
  [[nodiscard]] double ground_origin_y() const noexcept { return origin_y_; }
  /// Bytes held by textures, ground map and grid.
  [[nodiscard]] std::size_t memory_bytes() const noexcept;
  /// What build() will allocate for these options, computed before anything is allocated (the
  /// textures of the most facades the grid can hold, the ground map, the ray-casting grid's cell
  /// table and the wall segments; the grid's per-cell segment lists, a few % more, are left out).
  /// Saturates at SIZE_MAX: the memory budget check (memory.limit_mb) refuses a world too large
  /// for the board in microseconds instead of build() failing after seconds and gigabytes.
  [[nodiscard]] static std::size_t estimate_memory_bytes(const CampusWorldOptions& options,
                                                         const CampusRouteOptions& grid) noexcept;
  /// An upper bound of what build_along() will hold for this route and seed (textures and ground
  /// map exactly; ray grid with its per-cell lists, segments at twice their count, the route
  /// polyline), computed by planning the layout without textures or ground (a temporary occupancy
  /// grid and wall list: ~1 MB for KITTI 00). 0 when build_along() would refuse the route or
  /// options (it then reports why); SIZE_MAX when out of memory or too large to count.
  [[nodiscard]] static std::size_t estimate_memory_bytes(const CampusWorldOptions& options,
                                                         const Route& route,
                                                         std::uint64_t seed) noexcept;

 private:
  void generate_facade_texture(std::uint32_t texture, double width, double height,
                               std::uint64_t texture_seed);
  void generate_plain_texture(std::uint32_t texture, std::uint64_t texture_seed, bool vehicle);
  void generate_ground();
  void generate_ground_along(const std::vector<std::uint8_t>& street, int street_columns,
                             double corridor_cell);
  void build_grid();

  CampusWorldOptions options_;
  std::uint64_t seed_ = 1;
  double block_ = 60.0;
  int blocks_x_ = 4;
  int blocks_y_ = 3;
  double extent_x_ = 360.0;  // world size (metres) from origin_x_, origin_y_
  double extent_y_ = 300.0;
  bool along_ = false;  // built by build_along()
  // build_along(): the route polyline and its cumulative distance (occluders drive along it).
  std::vector<double> route_x_;
  std::vector<double> route_y_;
  std::vector<double> route_s_;
  std::vector<WallSegment> segments_;
  std::vector<Facade> facades_;
  // Textures: texture_count_ x texture_width_ columns x texture_height_ texels (column-major).
  std::unique_ptr<std::uint8_t[]> textures_;
  std::uint32_t texture_width_ = 0;  // power of two
  std::uint32_t texture_mask_ = 0;
  std::uint32_t texture_height_ = 0;
  std::uint32_t texture_count_ = 0;
  std::uint32_t vehicle_texture_ = 0;
  // Ground map, row-major, ground_width_ x ground_height_.
  std::unique_ptr<std::uint8_t[]> ground_;
  std::uint32_t ground_width_ = 0;
  std::uint32_t ground_height_ = 0;
  double origin_x_ = 0.0;
  double origin_y_ = 0.0;
  // Ray grid: cells_x_ x cells_y_ cells, CSR lists of segment indices.
  std::uint32_t cells_x_ = 0;
  std::uint32_t cells_y_ = 0;
  float cell_size_ = 4.0F;
  std::vector<std::uint32_t> cell_start_;  // cells + 1
  std::vector<std::uint32_t> cell_segments_;
  bool built_ = false;
};

/// Camera and image settings of the renderer.
struct StereoRenderOptions {
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  double focal = 500.0;    ///< pixels (Bumblebee2 BB2-03S2, 3.8 mm lens, 7.4 um pixels: ~513)
  double baseline = 0.12;  ///< metres (Bumblebee2: 12 cm)
  double camera_height = 1.5;
  BayerPattern bayer = BayerPattern::kNone;
  double noise_sigma = 2.0;          ///< grey levels, per-frame sensor noise (0: none)
  double exposure_variation = 0.04;  ///< per-frame gain in [1 - v, 1 + v] (0: none)
  double max_distance = 250.0;       ///< metres; rays and floor beyond it show haze
  std::uint64_t seed = 1;            ///< noise and exposure stream
};

/// The rectified model of the rendered pair: cx = (width - 1) / 2, cy = (height - 1) / 2 (pixel
/// centres at integer coordinates).
struct SimCameraModel {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  double focal = 0.0;
  double center_x = 0.0;
  double center_y = 0.0;
  double baseline = 0.0;
};

class StereoRenderer {
 public:
  StereoRenderer() noexcept = default;
  StereoRenderer(const StereoRenderer&) = delete;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  /// Allocates the per-column, per-row and noise tables. `world` must outlive the renderer.
  [[nodiscard]] Status init(const CampusWorld* world, const StereoRenderOptions& options);

  /// Renders the left and right 8-bit images (grey, or Bayer mosaics) of the camera at `pose`
  /// (x, y, heading of the direction of travel) for frame `frame` (noise, exposure, occluders).
  /// Rows are `stride` bytes apart, pixels `pixel_step` bytes apart (1: planes; 2: straight into
  /// a 16-bit interleaved frame, `left` and `right` pointing at byte 0 and byte 1). Never
  /// allocates. Precondition: init() succeeded.
  void render(const SE2& pose, std::uint64_t frame, std::uint8_t* left, std::uint8_t* right,
              std::size_t stride, std::size_t pixel_step = 1) noexcept;

  [[nodiscard]] SimCameraModel camera_model() const noexcept;
  [[nodiscard]] const StereoRenderOptions& options() const noexcept { return options_; }

 private:
  struct Column {
    const std::uint8_t* texels = nullptr;
    std::int32_t first_wall = 0;  // first wall row
    std::int32_t last_wall = -1;  // last wall row (floor below)
    std::int32_t texel_a = 0;     // texture row (16.16) = (texel_a - row * texel_b) >> 16
    std::int32_t texel_b = 0;
    std::uint16_t tint[2] = {256, 256};  // by row parity
  };
  void render_one(float camera_x, float camera_y, float forward_x, float forward_y, float right_x,
                  float right_y, std::uint32_t noise_key, std::int32_t gain_q8,
                  std::uint32_t occluder_count, std::uint8_t* image, std::size_t stride,
                  std::size_t pixel_step) noexcept;

  const CampusWorld* world_ = nullptr;
  StereoRenderOptions options_;
  float center_x_ = 0.0F;
  float center_y_ = 0.0F;
  std::vector<float> column_slope_;  // (u - cx) / f
  std::vector<float> row_depth_;     // floor depth per row (0: sky / haze)
  std::vector<std::uint8_t> sky_;    // per row
  std::vector<Column> columns_;
  std::vector<std::int8_t> noise_;  // kNoiseSize values
  std::vector<WallSegment> occluders_;
  std::uint16_t channel_[2][2] = {{0, 0}, {0, 0}};  // Bayer channel by (row & 1, column & 1)
  bool bayer_ = false;
};

}  // namespace lcv::port

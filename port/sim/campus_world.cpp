#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>

#include "lcv/core/random.hpp"
#include "lcv/port/campus_world.hpp"

namespace lcv::port {
namespace {

// Integer hash (the "lowbias32" finaliser of C. Wellons' hash prospector): platform-independent
// texture noise without a generator stream per texel.
constexpr std::uint32_t hash32(std::uint32_t x) noexcept {
  x ^= x >> 16U;
  x *= 0x7feb352dU;
  x ^= x >> 15U;
  x *= 0x846ca68bU;
  x ^= x >> 16U;
  return x;
}

constexpr std::uint32_t hash3(std::uint32_t a, std::uint32_t b, std::uint32_t c) noexcept {
  return hash32(a ^ hash32(b ^ hash32(c + 0x9e3779b9U)));
}

// The ground maps' coarse texture: bilinear value noise 0..255 on a lattice of 8 texels.
int ground_noise(std::uint32_t seed32, std::uint32_t ix, std::uint32_t iy) noexcept {
  constexpr int kLattice = 8;
  const std::uint32_t cx = ix / kLattice;
  const std::uint32_t cy = iy / kLattice;
  const int fx = static_cast<int>(ix % kLattice);
  const int fy = static_cast<int>(iy % kLattice);
  const int a = static_cast<int>(hash3(seed32, cx, cy) & 255U);
  const int b = static_cast<int>(hash3(seed32, cx + 1U, cy) & 255U);
  const int c = static_cast<int>(hash3(seed32, cx, cy + 1U) & 255U);
  const int d = static_cast<int>(hash3(seed32, cx + 1U, cy + 1U) & 255U);
  const int top = a * (kLattice - fx) + b * fx;
  const int bottom = c * (kLattice - fx) + d * fx;
  return (top * (kLattice - fy) + bottom * fy) / (kLattice * kLattice);
}

std::uint8_t clamp_byte(int value) noexcept {
  return static_cast<std::uint8_t>(std::clamp(value, 0, 255));
}

// Facade tints (R, G, B in 1/256): brick, concrete, sandstone, blue glass, green render, white.
constexpr std::uint16_t kTints[6][3] = {{256, 196, 168}, {244, 244, 240}, {256, 236, 192},
                                        {188, 214, 256}, {206, 242, 212}, {256, 256, 256}};

// Streams of the world generator (Pcg32 sequences), so that changing one part keeps the others.
constexpr std::uint64_t kLayoutStream = 0x6c61796f7574ULL;  // "layout"
constexpr std::uint64_t kTextureStream = 0x7465787475ULL;   // "textu"
constexpr std::uint64_t kGroundStream = 0x67726f756eULL;    // "groun"
constexpr std::uint32_t kPlainTextures = 4;                 // side and back walls
constexpr double kVehicleLength = 4.4;                      // metres
constexpr double kVehicleWidth = 1.9;
constexpr double kVehicleHeight = 2.2;   // above the camera: see the column-casting limitation
constexpr double kVehicleLateral = 2.5;  // metres right of the street centre line

// The building, texture and resolution options both world modes share.
Status check_building_options(const CampusWorldOptions& options);

struct PlannedBuilding {
  double left_x, left_y;  // facade start, seen from the street
  double ex, ey;          // along the facade (unit)
  double nx, ny;          // towards the street (unit)
  double width, height, depth;
  std::uint32_t texture;
  bool repeated;
  const std::uint16_t* tint;
};

}  // namespace

Status CampusWorld::build(const CampusWorldOptions& options, const CampusRouteOptions& grid,
                          std::uint64_t seed) {
  built_ = false;
  if (!(grid.block_metres > 0.0) || grid.blocks_x < 1 || grid.blocks_y < 1) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: route.block_metres must be > 0 and route.blocks_x, "
                         "route.blocks_y >= 1 (got %g, %d, %d)",
                         grid.block_metres, grid.blocks_x, grid.blocks_y);
  }
  if (!(options.street_half_width_metres > 0.0) ||
      !(options.setback_metres > options.street_half_width_metres + 0.5) ||
      !(2.0 * options.setback_metres + options.min_building_width < grid.block_metres)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: world.setback_metres (%g) must exceed "
                         "world.street_half_width_metres (%g) + 0.5 and leave room for a building "
                         "in a block of %g m",
                         options.setback_metres, options.street_half_width_metres,
                         grid.block_metres);
  }
  LCV_RETURN_IF_ERROR(check_building_options(options));
  options_ = options;
  seed_ = seed;
  block_ = grid.block_metres;
  blocks_x_ = grid.blocks_x;
  blocks_y_ = grid.blocks_y;
  origin_x_ = -block_;
  origin_y_ = -block_;
  extent_x_ = (blocks_x_ + 2) * block_;
  extent_y_ = (blocks_y_ + 2) * block_;
  along_ = false;
  route_x_.clear();
  route_y_.clear();
  route_s_.clear();
  segments_.clear();
  facades_.clear();

  // Texture size: the widest facade fits in one tile, the highest wall in the column.
  texture_width_ = 1;
  while (texture_width_ <
         static_cast<std::uint32_t>(std::ceil(options.max_building_width / options.texel_metres))) {
    texture_width_ *= 2U;
  }
  texture_mask_ = texture_width_ - 1U;
  texture_height_ =
      static_cast<std::uint32_t>(std::ceil(options.max_height / options.texel_metres)) + 1U;

  // Texture indices: plain side textures, the vehicle, the look-alike templates, then one per
  // unique facade.
  Pcg32 layout(seed, kLayoutStream);
  vehicle_texture_ = kPlainTextures;
  const std::uint32_t first_template = kPlainTextures + 1U;
  const std::uint32_t templates = options.repeated_fraction > 0.0 ? options.repeated_textures : 0U;
  std::vector<double> template_width(templates);
  std::vector<double> template_height(templates);
  std::vector<const std::uint16_t*> template_tint(templates);
  for (std::uint32_t k = 0; k < templates; ++k) {
    template_width[k] = layout.uniform_real(options.min_building_width, options.max_building_width);
    template_height[k] = layout.uniform_real(options.min_height, options.max_height);
    template_tint[k] = kTints[layout.uniform_below(6)];
  }
  std::uint32_t next_texture = first_template + templates;

  std::vector<PlannedBuilding> planned;
  const double setback = options.setback_metres;
  for (int bj = -1; bj <= blocks_y_; ++bj) {
    for (int bi = -1; bi <= blocks_x_; ++bi) {
      const double x0 = bi * block_;
      const double y0 = bj * block_;
      const double x1 = x0 + block_;
      const double y1 = y0 + block_;
      // Sides: south, east, north, west, each with its street index, origin, along e, normal n.
      struct Side {
        bool street;
        double ox, oy, ex, ey, nx, ny;
      };
      const Side sides[4] = {
          {bj >= 0 && bj <= blocks_y_, x0, y0 + setback, 1, 0, 0, -1},
          {bi + 1 >= 0 && bi + 1 <= blocks_x_, x1 - setback, y0, 0, 1, 1, 0},
          {bj + 1 >= 0 && bj + 1 <= blocks_y_, x1, y1 - setback, -1, 0, 0, 1},
          {bi >= 0 && bi <= blocks_x_, x0 + setback, y1, 0, -1, -1, 0},
      };
      for (const Side& side : sides) {
        if (!side.street) {
          continue;
        }
        double along = setback + layout.uniform_real(0.0, options.max_gap);
        const double end = block_ - setback;
        while (along + options.min_building_width <= end) {
          PlannedBuilding building{};
          building.repeated = templates > 0 && layout.bernoulli(options.repeated_fraction);
          std::uint32_t template_index = 0;
          if (building.repeated) {
            template_index = layout.uniform_below(templates);
            if (along + template_width[template_index] > end) {
              building.repeated = false;  // no room for the template: an ordinary building
            }
          }
          if (building.repeated) {
            building.width = template_width[template_index];
            building.height = template_height[template_index];
            building.texture = first_template + template_index;
            building.tint = template_tint[template_index];
          } else {
            building.width = std::min(
                layout.uniform_real(options.min_building_width, options.max_building_width),
                end - along);
            building.height = layout.uniform_real(options.min_height, options.max_height);
            building.texture = next_texture++;
            building.tint = kTints[layout.uniform_below(6)];
          }
          building.depth = layout.uniform_real(options.min_depth, options.max_depth);
          building.left_x = side.ox + along * side.ex;
          building.left_y = side.oy + along * side.ey;
          building.ex = side.ex;
          building.ey = side.ey;
          building.nx = side.nx;
          building.ny = side.ny;
          planned.push_back(building);
          along += building.width + layout.uniform_real(options.min_gap, options.max_gap);
        }
      }
    }
  }
  texture_count_ = next_texture;

  // Segments: the facade, then the right side, back and left side walls.
  for (const PlannedBuilding& b : planned) {
    const double rx = b.left_x + b.width * b.ex;
    const double ry = b.left_y + b.width * b.ey;
    const double bx = -b.nx * b.depth;
    const double by = -b.ny * b.depth;
    auto add = [&](double px, double py, double qx, double qy, std::uint32_t texture,
                   double u_offset) {
      WallSegment segment;
      const double length = std::sqrt((qx - px) * (qx - px) + (qy - py) * (qy - py));
      segment.x0 = static_cast<float>(px);
      segment.y0 = static_cast<float>(py);
      segment.dx = static_cast<float>((qx - px) / length);
      segment.dy = static_cast<float>((qy - py) / length);
      segment.length = static_cast<float>(length);
      segment.height = static_cast<float>(b.height);
      segment.u_offset = static_cast<float>(u_offset);
      segment.texture = texture;
      for (int c = 0; c < 3; ++c) {
        segment.tint[c] = b.tint[c];
      }
      segments_.push_back(segment);
    };
    Facade facade;
    facade.segment = static_cast<std::uint32_t>(segments_.size());
    facade.texture = b.texture;
    facade.repeated = b.repeated;
    facade.centre_x = b.left_x + 0.5 * b.width * b.ex;
    facade.centre_y = b.left_y + 0.5 * b.width * b.ey;
    facade.normal_x = b.nx;
    facade.normal_y = b.ny;
    facade.width = b.width;
    facade.height = b.height;
    facades_.push_back(facade);
    add(b.left_x, b.left_y, rx, ry, b.texture, 0.0);
    const std::uint32_t plain = layout.uniform_below(kPlainTextures);
    const double offset = layout.uniform_real(0.0, 16.0);
    add(rx, ry, rx + bx, ry + by, plain, offset);
    add(rx + bx, ry + by, b.left_x + bx, b.left_y + by, plain, offset + b.depth);
    add(b.left_x + bx, b.left_y + by, b.left_x, b.left_y, plain, offset + b.depth + b.width);
  }

  // Textures.
  textures_.reset(new std::uint8_t[std::size_t{texture_count_} * texture_width_ * texture_height_]);
  for (std::uint32_t t = 0; t < kPlainTextures; ++t) {
    generate_plain_texture(t, hash3(static_cast<std::uint32_t>(seed), t, 1U), false);
  }
  generate_plain_texture(vehicle_texture_, hash3(static_cast<std::uint32_t>(seed), 0, 2U), true);
  for (std::uint32_t k = 0; k < templates; ++k) {
    generate_facade_texture(first_template + k, template_width[k], template_height[k],
                            hash3(static_cast<std::uint32_t>(seed >> 32U),
                                  static_cast<std::uint32_t>(seed), first_template + k));
  }
  for (const PlannedBuilding& b : planned) {
    if (!b.repeated) {
      generate_facade_texture(b.texture, b.width, b.height,
                              hash3(static_cast<std::uint32_t>(seed >> 32U),
                                    static_cast<std::uint32_t>(seed), b.texture));
    }
  }
  generate_ground();
  build_grid();
  built_ = true;
  return Status::ok_status();
}

namespace {

constexpr double kMaxAlongExtent = 100000.0;  // metres: a route world spans at most 100 km

// The layout of build_along() without textures and ground: what estimate_memory_bytes() counts
// and what build_along() then fills in.
struct AlongPlan {
  double cell = 2.0;
  double origin_x = 0.0;  // corner of cell (0, 0): a multiple of `cell`
  double origin_y = 0.0;
  std::int64_t first_i = 0;  // absolute index of column 0 and row 0
  std::int64_t first_j = 0;
  int columns = 0;
  int rows = 0;
  std::vector<std::uint8_t> street;  // columns x rows, row-major: 1 street, 0 not
  std::vector<WallSegment> segments;
  std::vector<Facade> facades;
  struct UniqueTexture {
    std::uint32_t index;
    double width;
    double height;
    std::uint64_t seed;
  };
  std::vector<UniqueTexture> unique_textures;
  std::uint32_t templates = 0;
  std::uint32_t first_template = 0;
  std::uint32_t texture_count = 0;
  std::vector<double> template_width;
  std::vector<double> template_height;
  std::vector<std::uint64_t> template_seed;
};

// The street and building options both world modes share (the grid mode checks its block too).
Status check_building_options(const CampusWorldOptions& options) {
  if (!(options.min_building_width > 0.5) ||
      options.max_building_width < options.min_building_width || options.min_gap < 0.0 ||
      options.max_gap < options.min_gap || !(options.min_height > 0.0) ||
      options.max_height < options.min_height || !(options.min_depth > 0.5) ||
      options.max_depth < options.min_depth) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: world building ranges must satisfy 0.5 < min <= max "
                         "(width, depth), 0 <= min <= max (gap), 0 < min <= max (height)");
  }
  if (options.repeated_fraction < 0.0 || options.repeated_fraction > 1.0 ||
      (options.repeated_fraction > 0.0 && options.repeated_textures == 0)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: world.repeated_fraction must be in [0, 1] (got %g) with "
                         "world.repeated_textures >= 1",
                         options.repeated_fraction);
  }
  if (!(options.texel_metres >= 0.02) || !(options.ground_texel_metres >= 0.02) ||
      !(options.cell_metres >= 0.5)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:campus: world.texel_metres, world.ground_texel_metres must be >= "
                         "0.02 and world.cell_metres >= 0.5");
  }
  return Status::ok_status();
}

Status check_along(const CampusWorldOptions& options, const Route& route) {
  if (!(options.street_half_width_metres > 0.0) ||
      !(options.setback_metres > options.street_half_width_metres + 0.5)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:route-world: world.setback_metres (%g) must exceed "
                         "world.street_half_width_metres (%g) + 0.5",
                         options.setback_metres, options.street_half_width_metres);
  }
  LCV_RETURN_IF_ERROR(check_building_options(options));
  if (!(options.corridor_cell_metres >= 0.25) ||
      !(options.corridor_cell_metres <= 0.5 * options.setback_metres) ||
      !(options.along_ground_texel_metres >= 0.02)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:route-world: world.corridor_cell_metres (%g) must be in [0.25, "
                         "world.setback_metres / 2 = %g] and world.along_ground_texel_metres "
                         "(%g) >= 0.02",
                         options.corridor_cell_metres, 0.5 * options.setback_metres,
                         options.along_ground_texel_metres);
  }
  if (route.poses.size() < 2) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:route-world: route '%s' has %zu poses; a world along it needs at "
                         "least 2",
                         route.name.c_str(), route.poses.size());
  }
  double min_x = route.poses[0].x();
  double max_x = min_x;
  double min_y = route.poses[0].y();
  double max_y = min_y;
  double length = 0.0;
  for (std::size_t i = 0; i < route.poses.size(); ++i) {
    const double x = route.poses[i].x();
    const double y = route.poses[i].y();
    if (!std::isfinite(x) || !std::isfinite(y)) {
      return Status::error(StatusCode::kInvalidArgument,
                           "sim:route-world: pose %zu of route '%s' is not finite", i,
                           route.name.c_str());
    }
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
    if (i > 0) {
      const double dx = x - route.poses[i - 1].x();
      const double dy = y - route.poses[i - 1].y();
      length += std::sqrt(dx * dx + dy * dy);
    }
  }
  if (!(length >= options.corridor_cell_metres)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:route-world: route '%s' is degenerate: it travels %g m over %zu "
                         "poses (at least world.corridor_cell_metres = %g m needed)",
                         route.name.c_str(), length, route.poses.size(),
                         options.corridor_cell_metres);
  }
  if (!(max_x - min_x <= kMaxAlongExtent) || !(max_y - min_y <= kMaxAlongExtent)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "sim:route-world: route '%s' spans %g x %g m (at most %g m each way)",
                         route.name.c_str(), max_x - min_x, max_y - min_y, kMaxAlongExtent);
  }
  return Status::ok_status();
}

void texture_size(const CampusWorldOptions& options, std::uint32_t* width, std::uint32_t* height) {
  *width = 1;
  while (*width <
         static_cast<std::uint32_t>(std::ceil(options.max_building_width / options.texel_metres))) {
    *width *= 2U;
  }
  *height = static_cast<std::uint32_t>(std::ceil(options.max_height / options.texel_metres)) + 1U;
}

// Calls visit(x, y) at the route's positions and at points at most `spacing` apart between them.
template <typename Visit>
void sample_route(const Route& route, double spacing, Visit visit) {
  visit(route.poses[0].x(), route.poses[0].y(), 0.0);
  double s = 0.0;
  for (std::size_t i = 1; i < route.poses.size(); ++i) {
    const double x0 = route.poses[i - 1].x();
    const double y0 = route.poses[i - 1].y();
    const double dx = route.poses[i].x() - x0;
    const double dy = route.poses[i].y() - y0;
    const double length = std::sqrt(dx * dx + dy * dy);
    const auto steps = static_cast<int>(std::ceil(length / spacing));
    for (int k = 1; k <= steps; ++k) {
      const double f = static_cast<double>(k) / static_cast<double>(steps);
      visit(x0 + f * dx, y0 + f * dy, s + f * length);
    }
    s += length;
  }
}

// Directions of contour edges, counter-clockwise: +x, +y, -x, -y.
constexpr int kStepX[4] = {1, 0, -1, 0};
constexpr int kStepY[4] = {0, 1, 0, -1};

Status plan_along(const CampusWorldOptions& options, const Route& route, std::uint64_t seed,
                  AlongPlan* plan) {
  LCV_RETURN_IF_ERROR(check_along(options, route));
  const double cell = options.corridor_cell_metres;
  const double setback = options.setback_metres;
  double min_x = route.poses[0].x();
  double max_x = min_x;
  double min_y = route.poses[0].y();
  double max_y = min_y;
  for (const SE2& pose : route.poses) {
    min_x = std::min(min_x, pose.x());
    max_x = std::max(max_x, pose.x());
    min_y = std::min(min_y, pose.y());
    max_y = std::max(max_y, pose.y());
  }
  const double margin = setback + 2.0 * cell;
  plan->cell = cell;
  plan->first_i = static_cast<std::int64_t>(std::floor((min_x - margin) / cell));
  plan->first_j = static_cast<std::int64_t>(std::floor((min_y - margin) / cell));
  plan->columns = static_cast<int>(static_cast<std::int64_t>(std::ceil((max_x + margin) / cell)) -
                                   plan->first_i);
  plan->rows = static_cast<int>(static_cast<std::int64_t>(std::ceil((max_y + margin) / cell)) -
                                plan->first_j);
  plan->origin_x = static_cast<double>(plan->first_i) * cell;
  plan->origin_y = static_cast<double>(plan->first_j) * cell;
  const int columns = plan->columns;
  const int rows = plan->rows;

  // 1. Street cells: centre within `setback` of the route (sampled every half cell).
  plan->street.assign(static_cast<std::size_t>(columns) * static_cast<std::size_t>(rows), 0U);
  const int reach = static_cast<int>(std::ceil(setback / cell)) + 1;
  sample_route(route, 0.5 * cell, [&](double x, double y, double /*s*/) {
    const int ci = static_cast<int>(std::floor((x - plan->origin_x) / cell));
    const int cj = static_cast<int>(std::floor((y - plan->origin_y) / cell));
    for (int j = std::max(0, cj - reach); j <= std::min(rows - 1, cj + reach); ++j) {
      const double cy = plan->origin_y + (j + 0.5) * cell - y;
      for (int i = std::max(0, ci - reach); i <= std::min(columns - 1, ci + reach); ++i) {
        const double cx = plan->origin_x + (i + 0.5) * cell - x;
        if (cx * cx + cy * cy <= setback * setback) {
          plan->street[static_cast<std::size_t>(j) * static_cast<std::size_t>(columns) +
                       static_cast<std::size_t>(i)] = 1U;
        }
      }
    }
  });
  auto is_street = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < columns && j < rows &&
           plan->street[static_cast<std::size_t>(j) * static_cast<std::size_t>(columns) +
                        static_cast<std::size_t>(i)] != 0U;
  };
  // Is there a boundary edge leaving vertex (vx, vy) in direction k with the street on its right?
  auto outgoing = [&](int vx, int vy, int k) {
    switch (k) {
      case 0:
        return is_street(vx, vy - 1) && !is_street(vx, vy);
      case 1:
        return is_street(vx, vy) && !is_street(vx - 1, vy);
      case 2:
        return is_street(vx - 1, vy) && !is_street(vx - 1, vy - 1);
      default:
        return is_street(vx - 1, vy - 1) && !is_street(vx, vy - 1);
    }
  };
  const auto vertex_columns = static_cast<std::size_t>(columns) + 1U;
  const std::size_t vertices = vertex_columns * (static_cast<std::size_t>(rows) + 1U);
  std::vector<std::uint8_t> visited(2U * vertices, 0U);  // horizontal, then vertical edges
  auto edge_id = [&](int vx, int vy, int k) {
    const int ex = k == 2 ? vx - 1 : vx;
    const int ey = k == 3 ? vy - 1 : vy;
    const std::size_t id =
        static_cast<std::size_t>(ey) * vertex_columns + static_cast<std::size_t>(ex);
    return (k == 0 || k == 2) ? id : vertices + id;
  };

  // 2. Templates (look-alikes), from the layout stream as in the grid world.
  Pcg32 layout(seed, kLayoutStream);
  plan->first_template = kPlainTextures + 1U;
  plan->templates = options.repeated_fraction > 0.0 ? options.repeated_textures : 0U;
  const std::uint32_t templates = plan->templates;
  plan->template_width.resize(templates);
  plan->template_height.resize(templates);
  plan->template_seed.resize(templates);
  std::vector<const std::uint16_t*> template_tint(templates);
  for (std::uint32_t k = 0; k < templates; ++k) {
    plan->template_width[k] =
        layout.uniform_real(options.min_building_width, options.max_building_width);
    plan->template_height[k] = layout.uniform_real(options.min_height, options.max_height);
    template_tint[k] = kTints[layout.uniform_below(6)];
    plan->template_seed[k] = hash3(static_cast<std::uint32_t>(seed >> 32U),
                                   static_cast<std::uint32_t>(seed), plan->first_template + k);
  }
  std::uint32_t next_texture = plan->first_template + templates;

  // 3. Contours, their straight runs, and the buildings along them.
  struct Run {
    double s;  // contour distance at the run's start
    int vx, vy, k, edges;
  };
  std::vector<int> directions;
  std::vector<int> start_x;
  std::vector<int> start_y;
  std::vector<Run> runs;
  const auto seed_low = static_cast<std::uint32_t>(seed);
  const auto seed_high = static_cast<std::uint32_t>(seed >> 32U);
  for (int vy = 0; vy <= rows; ++vy) {
    for (int vx = 0; vx <= columns; ++vx) {
      for (int k0 = 0; k0 < 4; ++k0) {
        if (!outgoing(vx, vy, k0) || visited[edge_id(vx, vy, k0)] != 0U) {
          continue;
        }
        // Trace: right turn first, then straight, then left (a bijection of the edges at every
        // vertex, so the walk closes on its first edge).
        directions.clear();
        start_x.clear();
        start_y.clear();
        int x = vx;
        int y = vy;
        int k = k0;
        for (;;) {
          visited[edge_id(x, y, k)] = 1U;
          directions.push_back(k);
          start_x.push_back(x);
          start_y.push_back(y);
          x += kStepX[k];
          y += kStepY[k];
          int next = -1;
          for (const int candidate : {(k + 3) % 4, k, (k + 1) % 4}) {
            if (outgoing(x, y, candidate)) {
              next = candidate;
              break;
            }
          }
          k = next;
          if (next < 0 || visited[edge_id(x, y, k)] != 0U) {
            break;  // back on the first edge (next < 0 cannot happen on a closed boundary)
          }
        }
        // Runs of equal direction, starting at a corner.
        const std::size_t n = directions.size();
        std::size_t first = 0;
        while (first < n && directions[first] == directions[(first + n - 1U) % n]) {
          ++first;
        }
        first = first == n ? 0 : first;
        runs.clear();
        double s = 0.0;
        for (std::size_t m = 0; m < n; ++m) {
          const std::size_t e = (first + m) % n;
          if (runs.empty() || runs.back().k != directions[e]) {
            runs.push_back(Run{s, start_x[e], start_y[e], directions[e], 0});
          }
          ++runs.back().edges;
          s += cell;
        }
        const double contour = s;
        // Buildings and gaps along [0, contour).
        std::size_t run_index = 0;
        auto emit = [&](double a, double b, std::uint32_t texture, double height,
                        const std::uint16_t* tint, double u_base) {
          while (run_index + 1U < runs.size() &&
                 runs[run_index].s + runs[run_index].edges * cell <= a) {
            ++run_index;
          }
          for (std::size_t r = run_index; r < runs.size() && runs[r].s < b; ++r) {
            const double r1 = runs[r].s + runs[r].edges * cell;
            const double p0 = std::max(a, runs[r].s);
            const double p1 = std::min(b, r1);
            if (!(p1 - p0 > 1e-9)) {
              continue;
            }
            WallSegment segment;
            segment.dx = static_cast<float>(kStepX[runs[r].k]);
            segment.dy = static_cast<float>(kStepY[runs[r].k]);
            segment.x0 = static_cast<float>(plan->origin_x + runs[r].vx * cell +
                                            (p0 - runs[r].s) * kStepX[runs[r].k]);
            segment.y0 = static_cast<float>(plan->origin_y + runs[r].vy * cell +
                                            (p0 - runs[r].s) * kStepY[runs[r].k]);
            segment.length = static_cast<float>(p1 - p0);
            segment.height = static_cast<float>(height);
            segment.u_offset = static_cast<float>(u_base + (p0 - a));
            segment.texture = texture;
            for (int c = 0; c < 3; ++c) {
              segment.tint[c] = tint[c];
            }
            plan->segments.push_back(segment);
          }
        };
        auto point_at = [&](double at, double* px, double* py, int* k_at, int* edge_x,
                            int* edge_y) {
          std::size_t r = 0;
          while (r + 1U < runs.size() && runs[r + 1U].s <= at) {
            ++r;
          }
          const double along = at - runs[r].s;
          *px = plan->origin_x + runs[r].vx * cell + along * kStepX[runs[r].k];
          *py = plan->origin_y + runs[r].vy * cell + along * kStepY[runs[r].k];
          *k_at = runs[r].k;
          const int whole = std::min(runs[r].edges - 1, static_cast<int>(along / cell));
          *edge_x = runs[r].vx + whole * kStepX[runs[r].k];
          *edge_y = runs[r].vy + whole * kStepY[runs[r].k];
        };
        double at = 0.0;
        while (at < contour - 1e-9) {
          double px = 0.0;
          double py = 0.0;
          int k_at = 0;
          int edge_x = 0;
          int edge_y = 0;
          point_at(at, &px, &py, &k_at, &edge_x, &edge_y);
          // The building's own generator: seeded by the world seed and its first edge (absolute
          // cell coordinates and direction), so the same place gets the same building.
          const auto ax = static_cast<std::uint32_t>(plan->first_i + edge_x);
          const auto ay = static_cast<std::uint32_t>(plan->first_j + edge_y);
          const std::uint64_t place =
              (std::uint64_t{hash3(seed_high, ax, ay + 0x51U * static_cast<std::uint32_t>(k_at))}
               << 32U) |
              hash3(seed_low, ay, ax ^ (static_cast<std::uint32_t>(k_at) << 28U));
          Pcg32 random(place, kLayoutStream);
          bool repeated = templates > 0 && random.bernoulli(options.repeated_fraction);
          std::uint32_t template_index = 0;
          if (repeated) {
            template_index = random.uniform_below(templates);
          }
          const double drawn_width =
              random.uniform_real(options.min_building_width, options.max_building_width);
          const double drawn_height = random.uniform_real(options.min_height, options.max_height);
          const std::uint16_t* drawn_tint = kTints[random.uniform_below(6)];
          const double drawn_gap = random.uniform_real(options.min_gap, options.max_gap);
          const std::uint32_t plain = random.uniform_below(kPlainTextures);
          const double plain_offset = random.uniform_real(0.0, 16.0);
          const std::uint64_t texture_seed = random.next_u32();
          const double remaining = contour - at;
          if (repeated && plan->template_width[template_index] > remaining) {
            repeated = false;  // no room for the template: an ordinary building
          }
          double width =
              repeated ? plan->template_width[template_index] : std::min(drawn_width, remaining);
          double gap = std::min(drawn_gap, remaining - width);
          if (remaining - width - gap < options.min_building_width) {
            // No room for another building: this one (or its gap) closes the contour.
            if (repeated) {
              gap = remaining - width;
            } else {
              width = remaining - gap;
            }
          }
          const double height = repeated ? plan->template_height[template_index] : drawn_height;
          const std::uint16_t* tint = repeated ? template_tint[template_index] : drawn_tint;
          std::uint32_t texture = plan->first_template + template_index;
          if (!repeated) {
            texture = next_texture++;
            plan->unique_textures.push_back(
                AlongPlan::UniqueTexture{texture, width, height, texture_seed});
          }
          Facade facade;
          facade.segment = static_cast<std::uint32_t>(plan->segments.size());
          facade.texture = texture;
          facade.repeated = repeated;
          double cx = 0.0;
          double cy = 0.0;
          int k_centre = 0;
          int unused_x = 0;
          int unused_y = 0;
          point_at(at + 0.5 * width, &cx, &cy, &k_centre, &unused_x, &unused_y);
          facade.centre_x = cx;
          facade.centre_y = cy;
          facade.normal_x = kStepY[k_centre];  // right of the direction: towards the street
          facade.normal_y = -kStepX[k_centre];
          facade.width = width;
          facade.height = height;
          plan->facades.push_back(facade);
          emit(at, at + width, texture, height, tint, 0.0);
          if (gap > 1e-9) {
            emit(at + width, at + width + gap, plain, options.min_height, kTints[5], plain_offset);
          }
          at += width + gap;
        }
      }
    }
  }
  plan->texture_count = next_texture;
  return Status::ok_status();
}

}  // namespace

Status CampusWorld::build_along(const CampusWorldOptions& options, const Route& route,
                                std::uint64_t seed) {
  built_ = false;
  AlongPlan plan;
  LCV_RETURN_IF_ERROR(plan_along(options, route, seed, &plan));
  options_ = options;
  options_.ground_texel_metres =
      std::max(options.ground_texel_metres, options.along_ground_texel_metres);
  seed_ = seed;
  along_ = true;
  block_ = 0.0;
  blocks_x_ = 0;
  blocks_y_ = 0;
  origin_x_ = plan.origin_x;
  origin_y_ = plan.origin_y;
  extent_x_ = plan.columns * plan.cell;
  extent_y_ = plan.rows * plan.cell;
  route_x_.resize(route.poses.size());
  route_y_.resize(route.poses.size());
  route_s_.resize(route.poses.size());
  double s = 0.0;
  for (std::size_t i = 0; i < route.poses.size(); ++i) {
    if (i > 0) {
      const double dx = route.poses[i].x() - route.poses[i - 1].x();
      const double dy = route.poses[i].y() - route.poses[i - 1].y();
      s += std::sqrt(dx * dx + dy * dy);
    }
    route_x_[i] = route.poses[i].x();
    route_y_[i] = route.poses[i].y();
    route_s_[i] = s;
  }
  segments_ = std::move(plan.segments);
  facades_ = std::move(plan.facades);
  texture_size(options_, &texture_width_, &texture_height_);
  texture_mask_ = texture_width_ - 1U;
  vehicle_texture_ = kPlainTextures;
  texture_count_ = plan.texture_count;
  textures_.reset(new std::uint8_t[std::size_t{texture_count_} * texture_width_ * texture_height_]);
  for (std::uint32_t t = 0; t < kPlainTextures; ++t) {
    generate_plain_texture(t, hash3(static_cast<std::uint32_t>(seed), t, 1U), false);
  }
  generate_plain_texture(vehicle_texture_, hash3(static_cast<std::uint32_t>(seed), 0, 2U), true);
  for (std::uint32_t k = 0; k < plan.templates; ++k) {
    generate_facade_texture(plan.first_template + k, plan.template_width[k],
                            plan.template_height[k], plan.template_seed[k]);
  }
  for (const AlongPlan::UniqueTexture& texture : plan.unique_textures) {
    generate_facade_texture(texture.index, texture.width, texture.height, texture.seed);
  }
  generate_ground_along(plan.street, plan.columns, plan.cell);
  build_grid();
  built_ = true;
  return Status::ok_status();
}

void CampusWorld::generate_ground_along(const std::vector<std::uint8_t>& street, int street_columns,
                                        double corridor_cell) {
  const double texel = options_.ground_texel_metres;
  ground_width_ = static_cast<std::uint32_t>(std::ceil(extent_x_ / texel));
  ground_height_ = static_cast<std::uint32_t>(std::ceil(extent_y_ / texel));
  const std::size_t texels = std::size_t{ground_width_} * ground_height_;
  ground_.reset(new std::uint8_t[texels]);
  const int street_rows =
      static_cast<int>(street.size() / static_cast<std::size_t>(street_columns));
  const double half = options_.street_half_width_metres;
  const double curb = half + 0.3;
  // Classes first: 0 courtyard, 1 paving (street cell), 2 curb, 3 asphalt, 4 centre line.
  for (std::uint32_t iy = 0; iy < ground_height_; ++iy) {
    const int cj =
        std::min(street_rows - 1, static_cast<int>(((iy + 0.5) * texel) / corridor_cell));
    for (std::uint32_t ix = 0; ix < ground_width_; ++ix) {
      const int ci =
          std::min(street_columns - 1, static_cast<int>(((ix + 0.5) * texel) / corridor_cell));
      ground_[std::size_t{iy} * ground_width_ + ix] =
          street[static_cast<std::size_t>(cj) * static_cast<std::size_t>(street_columns) +
                 static_cast<std::size_t>(ci)];
    }
  }
  auto raise = [&](int ix, int iy, std::uint8_t value) {
    if (ix < 0 || iy < 0 || ix >= static_cast<int>(ground_width_) ||
        iy >= static_cast<int>(ground_height_)) {
      return;
    }
    std::uint8_t& texel_class =
        ground_[static_cast<std::size_t>(iy) * ground_width_ + static_cast<std::size_t>(ix)];
    texel_class = std::max(texel_class, value);
  };
  Route polyline;  // the stored route, for sample_route()
  polyline.poses.reserve(route_x_.size());
  for (std::size_t i = 0; i < route_x_.size(); ++i) {
    polyline.poses.emplace_back(route_x_[i], route_y_[i], 0.0);
  }
  const int reach = static_cast<int>(std::ceil(curb / texel)) + 1;
  sample_route(polyline, 0.5, [&](double x, double y, double /*s*/) {
    const int cx = static_cast<int>(std::floor((x - origin_x_) / texel));
    const int cy = static_cast<int>(std::floor((y - origin_y_) / texel));
    for (int iy = cy - reach; iy <= cy + reach; ++iy) {
      const double dy = origin_y_ + (iy + 0.5) * texel - y;
      for (int ix = cx - reach; ix <= cx + reach; ++ix) {
        const double dx = origin_x_ + (ix + 0.5) * texel - x;
        const double d2 = dx * dx + dy * dy;
        if (d2 <= curb * curb) {
          raise(ix, iy, d2 <= half * half ? 3U : 2U);
        }
      }
    }
  });
  sample_route(polyline, 0.5 * texel, [&](double x, double y, double s) {
    if (std::fmod(s, 6.0) < 3.0) {  // 3 m dash, 3 m gap
      raise(static_cast<int>(std::floor((x - origin_x_) / texel)),
            static_cast<int>(std::floor((y - origin_y_) / texel)), 4U);
    }
  });
  // Values from the classes, with the grid world's noise.
  const auto seed32 = static_cast<std::uint32_t>(seed_ ^ (seed_ >> 32U));
  for (std::uint32_t iy = 0; iy < ground_height_; ++iy) {
    const double y = origin_y_ + (iy + 0.5) * texel;
    std::uint8_t* row = ground_.get() + std::size_t{iy} * ground_width_;
    for (std::uint32_t ix = 0; ix < ground_width_; ++ix) {
      const double x = origin_x_ + (ix + 0.5) * texel;
      const std::uint32_t h = hash3(seed32 + 11U, ix, iy);
      const int fine = static_cast<int>(h & 15U) - 8;
      int value;
      switch (row[ix]) {
        case 4:
          value = 215 + fine;
          break;
        case 3:
          value = 72 + (ground_noise(seed32, ix, iy) - 128) / 7 + fine;
          break;
        case 2:
          value = 175 + fine;
          break;
        case 1: {
          const double sx = std::floor(x / 0.8);
          const double sy = std::floor(y / 0.8);
          const bool joint = x - sx * 0.8 < texel || y - sy * 0.8 < texel;
          const std::uint32_t slab =
              hash3(seed32 + 23U, static_cast<std::uint32_t>(static_cast<std::int64_t>(sx)),
                    static_cast<std::uint32_t>(static_cast<std::int64_t>(sy)));
          value = joint ? 95 + fine : 132 + static_cast<int>(slab % 33U) - 16 + fine / 2;
          break;
        }
        default:
          value = 95 + (ground_noise(seed32, ix, iy) - 128) / 3 + fine;
          break;
      }
      row[ix] = clamp_byte(value);
    }
  }
  // Manhole covers and repair patches every 20 m of route, at random places on the asphalt.
  Pcg32 random(seed_, kGroundStream);
  auto point_at = [&](double along, double* px, double* py, double* ux, double* uy) {
    const auto upper = std::upper_bound(route_s_.begin(), route_s_.end(), along);
    std::size_t i = static_cast<std::size_t>(upper - route_s_.begin());
    i = std::clamp<std::size_t>(i, 1, route_s_.size() - 1U) - 1U;
    while (i > 0 && !(route_s_[i + 1U] > route_s_[i])) {
      --i;
    }
    const double piece = route_s_[i + 1U] - route_s_[i];
    *ux = piece > 0.0 ? (route_x_[i + 1U] - route_x_[i]) / piece : 1.0;
    *uy = piece > 0.0 ? (route_y_[i + 1U] - route_y_[i]) / piece : 0.0;
    const double t = std::clamp(along - route_s_[i], 0.0, piece);
    *px = route_x_[i] + t * *ux;
    *py = route_y_[i] + t * *uy;
  };
  auto paint = [&](double cx, double cy, double rx, double ry, bool disc, int shade) {
    const int ix0 = static_cast<int>(std::floor((cx - origin_x_) / texel));
    const int iy0 = static_cast<int>(std::floor((cy - origin_y_) / texel));
    const int nx = static_cast<int>(std::ceil(rx / texel));
    const int ny = static_cast<int>(std::ceil(ry / texel));
    for (int iy = iy0 - ny; iy <= iy0 + ny; ++iy) {
      for (int ix = ix0 - nx; ix <= ix0 + nx; ++ix) {
        if (ix < 0 || iy < 0 || ix >= static_cast<int>(ground_width_) ||
            iy >= static_cast<int>(ground_height_)) {
          continue;
        }
        std::uint8_t& value =
            ground_[static_cast<std::size_t>(iy) * ground_width_ + static_cast<std::size_t>(ix)];
        if (disc) {
          const double d =
              std::sqrt(static_cast<double>((ix - ix0) * (ix - ix0) + (iy - iy0) * (iy - iy0))) *
              texel;
          if (d <= rx) {
            value = d > 0.75 * rx ? 130 : (((ix + iy) & 1) != 0 ? 75 : 50);
          }
        } else {
          value = clamp_byte(value + shade);
        }
      }
    }
  };
  const double route_length = route_s_.back();
  for (double s0 = 0.0; s0 < route_length; s0 += 20.0) {
    const std::uint32_t covers = random.uniform_below(3);
    for (std::uint32_t k = 0; k < covers; ++k) {
      const double offset = random.uniform_real(-(half - 1.2), half - 1.2);
      const double distance = random.uniform_real(0.0, 20.0);
      double px, py, ux, uy;
      point_at(std::min(s0 + distance, route_length), &px, &py, &ux, &uy);
      paint(px + uy * offset, py - ux * offset, 0.36, 0.36, true, 0);
    }
    const std::uint32_t patches = 1 + random.uniform_below(3);
    for (std::uint32_t k = 0; k < patches; ++k) {
      const double offset = random.uniform_real(-(half - 1.5), half - 1.5);
      const double distance = random.uniform_real(0.0, 20.0);
      const double s1 = random.uniform_real(0.4, 1.5);
      const double s2 = random.uniform_real(0.4, 1.5);
      const int shade = random.bernoulli(0.5) ? -18 : 16;
      double px, py, ux, uy;
      point_at(std::min(s0 + distance, route_length), &px, &py, &ux, &uy);
      paint(px + uy * offset, py - ux * offset, s1, s2, false, shade);
    }
  }
}

std::size_t CampusWorld::estimate_memory_bytes(const CampusWorldOptions& options,
                                               const Route& route, std::uint64_t seed) noexcept {
  try {
    AlongPlan plan;
    if (!plan_along(options, route, seed, &plan).ok()) {
      return 0;
    }
    std::uint32_t texture_width = 0;
    std::uint32_t texture_height = 0;
    texture_size(options, &texture_width, &texture_height);
    const double textures =
        static_cast<double>(plan.texture_count) * texture_width * texture_height;
    const double extent_x = plan.columns * plan.cell;
    const double extent_y = plan.rows * plan.cell;
    const double ground_texel =
        std::max(options.ground_texel_metres, options.along_ground_texel_metres);
    const double ground = std::ceil(extent_x / ground_texel) * std::ceil(extent_y / ground_texel);
    const double cells_x = std::ceil(extent_x / options.cell_metres);
    const double cells_y = std::ceil(extent_y / options.cell_metres);
    // Per-cell lists: each segment is listed in the cells its bounding box (+ 1 mm each side)
    // touches: at most floor((span + 2 mm) / cell) + 2 per axis.
    double listed = 0.0;
    for (const WallSegment& segment : plan.segments) {
      const double span_x =
          std::fabs(static_cast<double>(segment.dx)) * static_cast<double>(segment.length);
      const double span_y =
          std::fabs(static_cast<double>(segment.dy)) * static_cast<double>(segment.length);
      listed += (std::floor((span_x + 2e-3) / options.cell_metres) + 2.0) *
                (std::floor((span_y + 2e-3) / options.cell_metres) + 2.0);
    }
    const double grid = (cells_x * cells_y + 1.0 + listed) * sizeof(std::uint32_t);
    // The segment vector as grown by push_back: at most twice its size.
    const double segments = 2.0 * static_cast<double>(plan.segments.size()) * sizeof(WallSegment);
    const double polyline = 3.0 * static_cast<double>(route.poses.size()) * sizeof(double);
    const double total = textures + ground + grid + segments + polyline;
    if (!(total < static_cast<double>(std::numeric_limits<std::size_t>::max()))) {
      return std::numeric_limits<std::size_t>::max();
    }
    return static_cast<std::size_t>(total);
  } catch (const std::bad_alloc&) {
    return std::numeric_limits<std::size_t>::max();
  }
}

void CampusWorld::generate_plain_texture(std::uint32_t texture, std::uint64_t texture_seed,
                                         bool vehicle) {
  Pcg32 random(texture_seed, kTextureStream);
  const int base = 110 + static_cast<int>(random.uniform_below(70));
  const auto tw = static_cast<int>(texture_width_);
  const auto th = static_cast<int>(texture_height_);
  const int vehicle_window_low = static_cast<int>(1.1 / options_.texel_metres);
  const int vehicle_window_high = static_cast<int>(1.8 / options_.texel_metres);
  for (int u = 0; u < tw; ++u) {
    std::uint8_t* column =
        textures_.get() +
        (std::size_t{texture} * texture_width_ + static_cast<std::size_t>(u)) * texture_height_;
    for (int v = 0; v < th; ++v) {
      const std::uint32_t h = hash3(static_cast<std::uint32_t>(texture_seed),
                                    static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v));
      int value = base + static_cast<int>(h & 15U) - 8;
      if (vehicle) {
        value = 70 + static_cast<int>(h & 7U);
        if (v >= vehicle_window_low && v < vehicle_window_high && (u % 12) > 1) {
          value = 30 + static_cast<int>(h & 15U);  // windows band
        }
        if (v < 3) {
          value = 20;  // tyres / shadow
        }
      } else if ((v % 24) == 0 || (u % 32) == 0) {
        value -= 25;  // slab joints: a few weak corners
      }
      column[v] = clamp_byte(value);
    }
  }
}

void CampusWorld::generate_facade_texture(std::uint32_t texture, double width, double height,
                                          std::uint64_t texture_seed) {
  Pcg32 random(texture_seed, kTextureStream);
  const double texel = options_.texel_metres;
  const auto tw = static_cast<int>(texture_width_);
  const auto th = static_cast<int>(texture_height_);
  const int wall_width = std::min(tw, static_cast<int>(std::ceil(width / texel)));
  const int wall_height = std::min(th, static_cast<int>(std::ceil(height / texel)));
  auto at = [&](int u, int v) -> std::uint8_t& {
    return textures_[(std::size_t{texture} * texture_width_ + static_cast<std::size_t>(u)) *
                         texture_height_ +
                     static_cast<std::size_t>(v)];
  };
  auto fill = [&](int u0, int v0, int u1, int v1, int value) {  // [u0, u1) x [v0, v1)
    for (int u = std::max(u0, 0); u < std::min(u1, tw); ++u) {
      for (int v = std::max(v0, 0); v < std::min(v1, th); ++v) {
        at(u, v) = clamp_byte(value);
      }
    }
  };
  const auto seed32 = static_cast<std::uint32_t>(texture_seed);
  const int base = 95 + static_cast<int>(random.uniform_below(100));
  const std::uint32_t style = random.uniform_below(3);
  const int contrast = base > 145 ? 40 : 225;  // frames and signs stand out of the wall
  // 1. Wall: brick, panels or rendered plaster, with fine noise.
  for (int u = 0; u < tw; ++u) {
    for (int v = 0; v < th; ++v) {
      const std::uint32_t h =
          hash3(seed32, static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v));
      int value = base + static_cast<int>(h & 15U) - 8;
      if (style == 0) {  // bricks 0.5 m x 0.25 m at 0.125 m texels (scaled with the texel)
        const int row = v / 2;
        if ((v % 2) == 0 || ((u + (row & 1) * 2) % 4) == 0) {
          value -= 16;
        }
      } else if (style == 1) {  // 3 m panels with dark seams, each panel its own shade
        const int panel_u = u / 24;
        const int panel_v = v / 24;
        value += static_cast<int>(hash3(seed32, static_cast<std::uint32_t>(panel_u) + 77U,
                                        static_cast<std::uint32_t>(panel_v)) %
                                  25U) -
                 12;
        if ((u % 24) == 0 || (v % 24) == 0) {
          value -= 45;
        }
      } else {  // plaster: blotches on a 1 m lattice
        value += static_cast<int>(hash3(seed32 + 5U, static_cast<std::uint32_t>(u / 8),
                                        static_cast<std::uint32_t>(v / 8)) %
                                  21U) -
                 10;
      }
      at(u, v) = clamp_byte(value);
    }
  }
  // 2. Storeys of framed windows.
  const int storey = 24 + static_cast<int>(random.uniform_below(6));  // 3.0 - 3.6 m
  const int ground_storey = storey + 4 + static_cast<int>(random.uniform_below(4));
  const int spacing = 20 + static_cast<int>(random.uniform_below(13));  // 2.5 - 4 m
  const int window_width = std::min(spacing - 5, 8 + static_cast<int>(random.uniform_below(7)));
  const int window_height = 10 + static_cast<int>(random.uniform_below(5));
  const int sill = 6 + static_cast<int>(random.uniform_below(3));
  const bool mullions = random.bernoulli(0.6);
  const int columns = std::max(1, (wall_width - 4) / spacing);
  const int first_u = (wall_width - columns * spacing) / 2;
  for (int floor_base = ground_storey; floor_base + sill + window_height < wall_height - 4;
       floor_base += storey) {
    fill(0, floor_base - 1, wall_width, floor_base, base - 22);  // storey line
    for (int c = 0; c < columns; ++c) {
      if (random.bernoulli(0.06)) {
        continue;  // a bricked-up window now and then
      }
      const int u0 = first_u + c * spacing + (spacing - window_width) / 2;
      const int v0 = floor_base + sill;
      const int glass = random.bernoulli(0.12) ? 185 + static_cast<int>(random.uniform_below(50))
                                               : 20 + static_cast<int>(random.uniform_below(60));
      fill(u0 - 1, v0 - 1, u0 + window_width + 1, v0 + window_height + 1, contrast);
      fill(u0, v0, u0 + window_width, v0 + window_height, glass);
      const int blind =
          static_cast<int>(random.uniform_below(static_cast<std::uint32_t>(window_height * 2 / 3)));
      if (blind > 1) {  // a blind drawn down from the top
        fill(u0, v0 + window_height - blind, u0 + window_width, v0 + window_height,
             150 + static_cast<int>(random.uniform_below(60)));
      }
      if (mullions) {
        fill(u0 + window_width / 2, v0, u0 + window_width / 2 + 1, v0 + window_height, contrast);
        fill(u0, v0 + window_height * 2 / 3, u0 + window_width, v0 + window_height * 2 / 3 + 1,
             contrast);
      }
    }
  }
  // 3. Ground storey: a door and shop windows.
  const int door_width = 10;
  const int door_u = 2 + static_cast<int>(random.uniform_below(
                             static_cast<std::uint32_t>(std::max(1, wall_width - door_width - 4))));
  fill(door_u - 1, 0, door_u + door_width + 1, 19, contrast);
  fill(door_u, 0, door_u + door_width, 18, 30 + static_cast<int>(random.uniform_below(40)));
  fill(door_u + door_width - 3, 8, door_u + door_width - 2, 10, 230);  // handle
  for (int u0 = 2; u0 + 18 < wall_width; u0 += 24) {
    if (u0 + 20 > door_u - 1 && u0 < door_u + door_width + 2) {
      continue;
    }
    const int glass = 35 + static_cast<int>(random.uniform_below(50));
    fill(u0 - 1, 5, u0 + 19, 20, contrast);
    for (int u = u0; u < u0 + 18; ++u) {  // shop window with a reflection gradient
      fill(u, 6, u + 1, 19, glass + (u - u0) * 3);
    }
  }
  // 4. A sign over the ground storey: "letters" as random 3x4 blocks.
  if (random.bernoulli(0.7)) {
    const int sign_width =
        std::min(wall_width - 4, 24 + static_cast<int>(random.uniform_below(25)));
    const int sign_u = 2 + static_cast<int>(random.uniform_below(static_cast<std::uint32_t>(
                               std::max(1, wall_width - sign_width - 3))));
    const int sign_v = ground_storey - 8;
    const int background = random.bernoulli(0.5) ? 230 : 35;
    fill(sign_u, sign_v, sign_u + sign_width, sign_v + 6, background);
    for (int letter = 0; (letter + 1) * 4 < sign_width - 1; ++letter) {
      const std::uint32_t glyph = random.next_u32();
      for (int bit = 0; bit < 12; ++bit) {
        if ((glyph >> static_cast<std::uint32_t>(bit)) & 1U) {
          const int u = sign_u + 1 + letter * 4 + bit % 3;
          const int v = sign_v + 1 + bit / 3;
          fill(u, v, u + 1, v + 1, 255 - background);
        }
      }
    }
  }
  // 5. Cornice at the roof line.
  fill(0, wall_height - 3, wall_width, wall_height, contrast);
  fill(0, wall_height - 4, wall_width, wall_height - 3, base - 40);
}

void CampusWorld::generate_ground() {
  const double texel = options_.ground_texel_metres;
  ground_width_ = static_cast<std::uint32_t>(std::ceil((blocks_x_ + 2) * block_ / texel));
  ground_height_ = static_cast<std::uint32_t>(std::ceil((blocks_y_ + 2) * block_ / texel));
  ground_.reset(new std::uint8_t[std::size_t{ground_width_} * ground_height_]);
  const double half = options_.street_half_width_metres;
  const double setback = options_.setback_metres;
  const auto seed32 = static_cast<std::uint32_t>(seed_ ^ (seed_ >> 32U));
  for (std::uint32_t iy = 0; iy < ground_height_; ++iy) {
    const double y = origin_y_ + (iy + 0.5) * texel;
    const int j = std::clamp(static_cast<int>(std::lround(y / block_)), 0, blocks_y_);
    const double street_y = j * block_;
    const double b = std::fabs(y - street_y);
    std::uint8_t* row = ground_.get() + std::size_t{iy} * ground_width_;
    for (std::uint32_t ix = 0; ix < ground_width_; ++ix) {
      const double x = origin_x_ + (ix + 0.5) * texel;
      const int i = std::clamp(static_cast<int>(std::lround(x / block_)), 0, blocks_x_);
      const double street_x = i * block_;
      const double a = std::fabs(x - street_x);
      const std::uint32_t h = hash3(seed32 + 11U, ix, iy);
      const int fine = static_cast<int>(h & 15U) - 8;
      int value;
      if (a < half || b < half) {
        value = 72 + (ground_noise(seed32, ix, iy) - 128) / 7 + fine;
        const bool on_vertical = a < half;
        const bool on_horizontal = b < half;
        // Dashed centre line (3 m dash, 3 m gap), not inside the crossing or its crosswalks.
        if (on_vertical && !on_horizontal && a < 0.075 && b > half + 4.0 &&
            std::fmod(y + 1000.0 * block_, 6.0) < 3.0) {
          value = 215 + fine;
        }
        if (on_horizontal && !on_vertical && b < 0.075 && a > half + 4.0 &&
            std::fmod(x + 1000.0 * block_, 6.0) < 3.0) {
          value = 215 + fine;
        }
        // Crosswalks just outside each crossing: 0.5 m stripes.
        if (on_vertical && !on_horizontal && a < half - 0.5 && b > half + 0.5 && b < half + 3.5 &&
            std::fmod(x - street_x + 100.0, 1.0) < 0.5) {
          value = 205 + fine;
        }
        if (on_horizontal && !on_vertical && b < half - 0.5 && a > half + 0.5 && a < half + 3.5 &&
            std::fmod(y - street_y + 100.0, 1.0) < 0.5) {
          value = 205 + fine;
        }
      } else if (std::min(a, b) < half + 0.3) {
        value = 175 + fine;  // curb
      } else if (std::min(a, b) < setback + 0.5) {
        // Paving slabs of 0.8 m with dark joints, each slab its own shade.
        const double sx = std::floor(x / 0.8);
        const double sy = std::floor(y / 0.8);
        const bool joint = x - sx * 0.8 < texel || y - sy * 0.8 < texel;
        const std::uint32_t slab =
            hash3(seed32 + 23U, static_cast<std::uint32_t>(static_cast<int>(sx) + 100000),
                  static_cast<std::uint32_t>(static_cast<int>(sy) + 100000));
        value = joint ? 95 + fine : 132 + static_cast<int>(slab % 33U) - 16 + fine / 2;
      } else {
        value = 95 + (ground_noise(seed32, ix, iy) - 128) / 3 + fine;  // courtyards
      }
      row[ix] = clamp_byte(value);
    }
  }
  // Manhole covers and repair patches at random places on each street segment.
  Pcg32 random(seed_, kGroundStream);
  auto paint_disc = [&](double cx, double cy) {
    const double radius = 0.36;
    const int r = static_cast<int>(std::ceil(radius / texel));
    const int ix0 = static_cast<int>((cx - origin_x_) / texel);
    const int iy0 = static_cast<int>((cy - origin_y_) / texel);
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const int ix = ix0 + dx;
        const int iy = iy0 + dy;
        if (ix < 0 || iy < 0 || ix >= static_cast<int>(ground_width_) ||
            iy >= static_cast<int>(ground_height_)) {
          continue;
        }
        const double d = std::sqrt(static_cast<double>(dx * dx + dy * dy)) * texel;
        if (d > radius) {
          continue;
        }
        std::uint8_t& texel_value =
            ground_[static_cast<std::size_t>(iy) * ground_width_ + static_cast<std::size_t>(ix)];
        texel_value = d > 0.29 ? 130 : (((ix + iy) & 1) != 0 ? 75 : 50);
      }
    }
  };
  auto paint_patch = [&](double cx, double cy, double sx, double sy, int shade) {
    const int ix0 = static_cast<int>((cx - origin_x_) / texel);
    const int iy0 = static_cast<int>((cy - origin_y_) / texel);
    const int rx = static_cast<int>(sx / texel);
    const int ry = static_cast<int>(sy / texel);
    for (int iy = std::max(0, iy0 - ry);
         iy <= std::min(static_cast<int>(ground_height_) - 1, iy0 + ry); ++iy) {
      for (int ix = std::max(0, ix0 - rx);
           ix <= std::min(static_cast<int>(ground_width_) - 1, ix0 + rx); ++ix) {
        std::uint8_t& value =
            ground_[static_cast<std::size_t>(iy) * ground_width_ + static_cast<std::size_t>(ix)];
        value = clamp_byte(value + shade);
      }
    }
  };
  const double margin = half + 4.0;
  for (int axis = 0; axis < 2; ++axis) {
    const int lines = axis == 0 ? blocks_x_ : blocks_y_;
    const int segments = axis == 0 ? blocks_y_ : blocks_x_;
    for (int line = 0; line <= lines; ++line) {
      for (int segment = 0; segment < segments; ++segment) {
        auto place = [&](double along, double lateral, double* px, double* py) {
          const double s = segment * block_ + along;
          const double l = line * block_ + lateral;
          *px = axis == 0 ? l : s;
          *py = axis == 0 ? s : l;
        };
        const std::uint32_t covers = random.uniform_below(3);
        for (std::uint32_t k = 0; k < covers; ++k) {
          double px = 0.0;
          double py = 0.0;
          // Two draws in separate statements: the evaluation order of function arguments is
          // unspecified (GCC draws right to left on x86-64, left to right on aarch64). This is
          // the order the x86-64 build always had.
          const double offset = random.uniform_real(-(half - 1.2), half - 1.2);
          const double distance = random.uniform_real(margin, block_ - margin);
          place(distance, offset, &px, &py);
          paint_disc(px, py);
        }
        const std::uint32_t patches = 1 + random.uniform_below(3);
        for (std::uint32_t k = 0; k < patches; ++k) {
          double px = 0.0;
          double py = 0.0;
          const double offset = random.uniform_real(-(half - 1.5), half - 1.5);
          const double distance = random.uniform_real(margin, block_ - margin);
          place(distance, offset, &px, &py);
          const double s1 = random.uniform_real(0.4, 1.5);
          const double s2 = random.uniform_real(0.4, 1.5);
          const int shade = random.bernoulli(0.5) ? -18 : 16;
          paint_patch(px, py, axis == 0 ? s2 : s1, axis == 0 ? s1 : s2, shade);
        }
      }
    }
  }
}

void CampusWorld::build_grid() {
  cell_size_ = static_cast<float>(options_.cell_metres);
  cells_x_ = static_cast<std::uint32_t>(std::ceil(extent_x_ / options_.cell_metres));
  cells_y_ = static_cast<std::uint32_t>(std::ceil(extent_y_ / options_.cell_metres));
  const std::size_t cells = std::size_t{cells_x_} * cells_y_;
  cell_start_.assign(cells + 1U, 0U);
  auto range = [&](const WallSegment& s, std::uint32_t* x0, std::uint32_t* y0, std::uint32_t* x1,
                   std::uint32_t* y1) {
    const double ax = s.x0;
    const double ay = s.y0;
    const double bx =
        static_cast<double>(s.x0) + static_cast<double>(s.dx) * static_cast<double>(s.length);
    const double by =
        static_cast<double>(s.y0) + static_cast<double>(s.dy) * static_cast<double>(s.length);
    auto cell = [&](double value, double origin, std::uint32_t count) {
      const double c = std::floor((value - origin) / options_.cell_metres);
      return static_cast<std::uint32_t>(std::clamp(c, 0.0, static_cast<double>(count - 1U)));
    };
    // A wall on a cell border belongs to both cells.
    const double eps = 1e-3;
    *x0 = cell(std::min(ax, bx) - eps, origin_x_, cells_x_);
    *x1 = cell(std::max(ax, bx) + eps, origin_x_, cells_x_);
    *y0 = cell(std::min(ay, by) - eps, origin_y_, cells_y_);
    *y1 = cell(std::max(ay, by) + eps, origin_y_, cells_y_);
  };
  for (const WallSegment& segment : segments_) {
    std::uint32_t x0, y0, x1, y1;
    range(segment, &x0, &y0, &x1, &y1);
    for (std::uint32_t cy = y0; cy <= y1; ++cy) {
      for (std::uint32_t cx = x0; cx <= x1; ++cx) {
        ++cell_start_[std::size_t{cy} * cells_x_ + cx + 1U];
      }
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    cell_start_[c + 1U] += cell_start_[c];
  }
  cell_segments_.assign(cell_start_[cells], 0U);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::uint32_t index = 0; index < segments_.size(); ++index) {
    std::uint32_t x0, y0, x1, y1;
    range(segments_[index], &x0, &y0, &x1, &y1);
    for (std::uint32_t cy = y0; cy <= y1; ++cy) {
      for (std::uint32_t cx = x0; cx <= x1; ++cx) {
        cell_segments_[fill[std::size_t{cy} * cells_x_ + cx]++] = index;
      }
    }
  }
}

namespace {

// Ray C + t d against segment P + s e (e unit, s in [0, L]); updates the nearest hit.
inline void intersect(const WallSegment& segment, float x, float y, float dx, float dy,
                      std::uint32_t index, RayHit* best) noexcept {
  const float denominator = dx * segment.dy - dy * segment.dx;
  if (std::fabs(denominator) < 1e-9F) {
    return;
  }
  const float wx = segment.x0 - x;
  const float wy = segment.y0 - y;
  const float t = (wx * segment.dy - wy * segment.dx) / denominator;
  if (t <= 1e-3F || t >= best->depth) {
    return;
  }
  const float s = (wx * dy - wy * dx) / denominator;
  if (s < 0.0F || s > segment.length) {
    return;
  }
  best->hit = true;
  best->depth = t;
  best->along = s;
  best->segment = index;
}

}  // namespace

RayHit CampusWorld::cast(float x, float y, float dx, float dy, float max_t,
                         const WallSegment* occluders,
                         std::uint32_t occluder_count) const noexcept {
  RayHit best;
  best.depth = max_t;
  for (std::uint32_t k = 0; k < occluder_count; ++k) {
    intersect(occluders[k], x, y, dx, dy, kOccluderBit | k, &best);
  }
  const float gx = (x - static_cast<float>(origin_x_)) / cell_size_;
  const float gy = (y - static_cast<float>(origin_y_)) / cell_size_;
  if (!(gx >= 0.0F && gy >= 0.0F && gx < static_cast<float>(cells_x_) &&
        gy < static_cast<float>(cells_y_))) {
    return best;  // outside the world: only occluders
  }
  auto ix = static_cast<std::int32_t>(gx);
  auto iy = static_cast<std::int32_t>(gy);
  const std::int32_t step_x = dx > 0.0F ? 1 : -1;
  const std::int32_t step_y = dy > 0.0F ? 1 : -1;
  constexpr float kInfinity = 1e30F;
  const float delta_x = dx != 0.0F ? cell_size_ / std::fabs(dx) : kInfinity;
  const float delta_y = dy != 0.0F ? cell_size_ / std::fabs(dy) : kInfinity;
  float next_x = kInfinity;
  float next_y = kInfinity;
  if (dx > 0.0F) {
    next_x = (static_cast<float>(ix + 1) - gx) * delta_x;
  } else if (dx < 0.0F) {
    next_x = (gx - static_cast<float>(ix)) * delta_x;
  }
  if (dy > 0.0F) {
    next_y = (static_cast<float>(iy + 1) - gy) * delta_y;
  } else if (dy < 0.0F) {
    next_y = (gy - static_cast<float>(iy)) * delta_y;
  }
  const auto cells_x = static_cast<std::int32_t>(cells_x_);
  const auto cells_y = static_cast<std::int32_t>(cells_y_);
  for (;;) {
    const std::size_t cell = static_cast<std::size_t>(iy) * cells_x_ + static_cast<std::size_t>(ix);
    for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1U]; ++k) {
      const std::uint32_t index = cell_segments_[k];
      intersect(segments_[index], x, y, dx, dy, index, &best);
    }
    const float exit = std::min(next_x, next_y);
    if (best.depth <= exit || exit >= max_t) {
      break;
    }
    if (next_x < next_y) {
      ix += step_x;
      if (ix < 0 || ix >= cells_x) {
        break;
      }
      next_x += delta_x;
    } else {
      iy += step_y;
      if (iy < 0 || iy >= cells_y) {
        break;
      }
      next_y += delta_y;
    }
  }
  return best;
}

std::uint32_t CampusWorld::occluders_at(std::uint64_t frame, WallSegment* out,
                                        std::uint32_t capacity) const noexcept {
  std::uint32_t count = 0;
  const auto seed32 = static_cast<std::uint32_t>(seed_);
  for (std::uint32_t k = 0; k < options_.occluders && count + 4U <= capacity; ++k) {
    const std::uint32_t h = hash3(seed32, k, 0x0cc1U);
    double ex = 1.0;
    double ey = 0.0;
    double rx = 0.0;
    double ry = -1.0;
    double centre_x = 0.0;
    double centre_y = 0.0;
    if (along_) {
      // Along the route polyline: the piece [s_i, s_i+1) that holds the distance `along`.
      const double direction = ((h >> 8U) & 1U) != 0 ? 1.0 : -1.0;
      const double route_length = route_s_.back();
      const double start = static_cast<double>((h >> 9U) % 1000U) / 1000.0 * route_length;
      double along = std::fmod(
          start + direction * options_.occluder_metres_per_frame * static_cast<double>(frame),
          route_length);
      if (along < 0.0) {
        along += route_length;
      }
      const auto upper = std::upper_bound(route_s_.begin(), route_s_.end(), along);
      std::size_t i = static_cast<std::size_t>(upper - route_s_.begin());
      i = std::clamp<std::size_t>(i, 1, route_s_.size() - 1U) - 1U;
      while (i > 0 && !(route_s_[i + 1U] > route_s_[i])) {
        --i;
      }
      const double piece = route_s_[i + 1U] - route_s_[i];
      const double ux = (route_x_[i + 1U] - route_x_[i]) / piece;
      const double uy = (route_y_[i + 1U] - route_y_[i]) / piece;
      const double t = std::clamp(along - route_s_[i], 0.0, piece);
      ex = direction * ux;
      ey = direction * uy;
      rx = ey;
      ry = -ex;
      centre_x = route_x_[i] + t * ux + rx * kVehicleLateral;
      centre_y = route_y_[i] + t * uy + ry * kVehicleLateral;
    } else {
      const bool vertical = (h & 1U) != 0;
      const int lines = vertical ? blocks_x_ : blocks_y_;
      const int length_blocks = vertical ? blocks_y_ : blocks_x_;
      const int line = static_cast<int>((h >> 1U) % static_cast<std::uint32_t>(lines + 1));
      const double direction = ((h >> 8U) & 1U) != 0 ? 1.0 : -1.0;
      const double street_length = length_blocks * block_;
      const double start = static_cast<double>((h >> 9U) % 1000U) / 1000.0 * street_length;
      double along = std::fmod(
          start + direction * options_.occluder_metres_per_frame * static_cast<double>(frame),
          street_length);
      if (along < 0.0) {
        along += street_length;
      }
      // Drive on the right: the lane is to the right of the direction of travel.
      ex = vertical ? 0.0 : direction;
      ey = vertical ? direction : 0.0;
      rx = ey;  // right of (ex, ey)
      ry = -ex;
      centre_x = (vertical ? line * block_ : along) + rx * kVehicleLateral;
      centre_y = (vertical ? along : line * block_) + ry * kVehicleLateral;
    }
    const double hx = 0.5 * kVehicleLength;
    const double hw = 0.5 * kVehicleWidth;
    const double corners[4][2] = {
        {centre_x - ex * hx - rx * hw, centre_y - ey * hx - ry * hw},
        {centre_x + ex * hx - rx * hw, centre_y + ey * hx - ry * hw},
        {centre_x + ex * hx + rx * hw, centre_y + ey * hx + ry * hw},
        {centre_x - ex * hx + rx * hw, centre_y - ey * hx + ry * hw},
    };
    double u = 0.0;
    for (int c = 0; c < 4; ++c) {
      const double* p = corners[c];
      const double* q = corners[(c + 1) % 4];
      const double length =
          std::sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]));
      WallSegment& segment = out[count++];
      segment.x0 = static_cast<float>(p[0]);
      segment.y0 = static_cast<float>(p[1]);
      segment.dx = static_cast<float>((q[0] - p[0]) / length);
      segment.dy = static_cast<float>((q[1] - p[1]) / length);
      segment.length = static_cast<float>(length);
      segment.height = static_cast<float>(kVehicleHeight);
      segment.u_offset = static_cast<float>(u);
      segment.texture = vehicle_texture_;
      const std::uint16_t* tint = kTints[(h >> 20U) % 6U];
      for (int channel = 0; channel < 3; ++channel) {
        segment.tint[channel] = tint[channel];
      }
      u += length;
    }
  }
  return count;
}

std::size_t CampusWorld::estimate_memory_bytes(const CampusWorldOptions& options,
                                               const CampusRouteOptions& grid) noexcept {
  // In double: a configuration may ask for more than size_t holds.
  const double block = grid.block_metres;
  const double extent_x = (static_cast<double>(grid.blocks_x) + 2.0) * block;
  const double extent_y = (static_cast<double>(grid.blocks_y) + 2.0) * block;
  const double per_side =
      std::ceil(block / std::max(0.5, options.min_building_width + options.min_gap));
  const double facades =
      4.0 * static_cast<double>(grid.blocks_x) * static_cast<double>(grid.blocks_y) * per_side;
  double texture_width = 1.0;
  while (texture_width < std::ceil(options.max_building_width / options.texel_metres) &&
         texture_width < 1e12) {
    texture_width *= 2.0;
  }
  const double texture_height = std::ceil(options.max_height / options.texel_metres) + 1.0;
  const double textures =
      (kPlainTextures + 1.0 + static_cast<double>(options.repeated_textures) + facades) *
      texture_width * texture_height;
  const double ground = std::ceil(extent_x / options.ground_texel_metres) *
                        std::ceil(extent_y / options.ground_texel_metres);
  const double cells = std::ceil(extent_x / options.cell_metres) *
                       std::ceil(extent_y / options.cell_metres) *
                       static_cast<double>(sizeof(std::uint32_t));
  const double segments = 4.0 * facades * static_cast<double>(sizeof(WallSegment));
  const double total = textures + ground + cells + segments;
  if (!(total < static_cast<double>(std::numeric_limits<std::size_t>::max()))) {
    return std::numeric_limits<std::size_t>::max();
  }
  return static_cast<std::size_t>(total);
}

std::size_t CampusWorld::memory_bytes() const noexcept {
  return std::size_t{texture_count_} * texture_width_ * texture_height_ +
         std::size_t{ground_width_} * ground_height_ +
         (cell_start_.size() + cell_segments_.size()) * sizeof(std::uint32_t) +
         segments_.size() * sizeof(WallSegment) +
         (route_x_.size() + route_y_.size() + route_s_.size()) * sizeof(double);
}

}  // namespace lcv::port

// Ground-truth routes for the constraint-level evaluation: a KITTI pose file (the ground plane is
// the camera's x-z plane) or the built-in campus route generator.
//
// A route is a planar pose per frame: position (x, y) in metres and heading (rad, direction of
// travel). Loading and generating allocate (they are init-time tools).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lcv/core/status.hpp"
#include "lcv/geometry/se2.hpp"

namespace lcv {

struct Route {
  std::vector<SE2> poses;  ///< ground truth, one per frame
  std::string name;        ///< e.g. "KITTI_00_gt" or "campus"
  /// Travelled distance from frame 0 (m), one per frame.
  [[nodiscard]] std::vector<double> cumulative_distance() const;
};

/// Reads a KITTI odometry pose file (12 numbers per line: row-major 3x4 [R | t], camera frame x
/// right, y down, z forward). The planar pose is (t_x, t_z) with heading atan2(r33, r13) — the
/// direction of the camera's z axis in the x-z plane. Errors name the file, line and field.
[[nodiscard]] Result<Route> load_kitti_route(const std::string& path);

struct CampusRouteOptions {
  std::size_t frames = 6000;       ///< route length in frames
  double metres_per_frame = 0.22;  ///< the paper: about 1300 m in about 6000 frames
  double block_metres = 60.0;      ///< street grid spacing
  int blocks_x = 4;                ///< campus of blocks_x x blocks_y blocks
  int blocks_y = 3;
  double explore_probability = 0.6;  ///< at a crossing: least-visited street (else any street)
  /// 0: the position turns at the crossing and the heading follows at most 0.35 rad per frame
  /// (the constraint-level evaluation's route). > 0: every corner is a circular arc of this
  /// radius (at most block_metres / 2) tangent to both streets, as a vehicle drives it — the
  /// image simulator's route, whose camera must not jump. The same streets in the same order.
  double corner_radius_m = 0.0;
  std::uint64_t seed = 1;
};

/// A drive on a street grid of a campus: at every intersection the route turns left, right or goes
/// straight (never back): with probability explore_probability onto a least-visited street, else
/// onto any street, chosen by a seeded generator — so the route closes several loops and revisits
/// streets in both directions. Corners are rounded over a
/// few metres. Deterministic given the options.
[[nodiscard]] Route campus_route(const CampusRouteOptions& options);

}  // namespace lcv

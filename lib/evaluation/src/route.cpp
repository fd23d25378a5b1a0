#include "lcv/evaluation/route.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "lcv/core/random.hpp"

namespace lcv {

std::vector<double> Route::cumulative_distance() const {
  std::vector<double> distance(poses.size(), 0.0);
  for (std::size_t i = 1; i < poses.size(); ++i) {
    distance[i] = distance[i - 1] + (poses[i].translation() - poses[i - 1].translation()).norm();
  }
  return distance;
}

Result<Route> load_kitti_route(const std::string& path) {
  std::ifstream file(path);
  if (!file) {
    return Status::error(StatusCode::kNotFound, "%s: cannot open the KITTI pose file",
                         path.c_str());
  }
  Route route;
  const std::size_t slash = path.find_last_of('/');
  route.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  if (route.name.size() > 4 && route.name.compare(route.name.size() - 4, 4, ".txt") == 0) {
    route.name.resize(route.name.size() - 4);
  }
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      continue;
    }
    double values[12];
    const char* cursor = line.c_str();
    for (int field = 0; field < 12; ++field) {
      char* end = nullptr;
      values[field] = std::strtod(cursor, &end);
      if (end == cursor || !std::isfinite(values[field])) {
        return Status::error(StatusCode::kParseError,
                             "%s: line %zu: field %d of 12: expected a number", path.c_str(),
                             line_number, field + 1);
      }
      cursor = end;
    }
    while (*cursor == ' ' || *cursor == '\t' || *cursor == '\r') {
      ++cursor;
    }
    if (*cursor != '\0') {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: more than 12 fields (a KITTI pose is a 3x4 matrix)",
                           path.c_str(), line_number);
    }
    // values: r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz
    route.poses.emplace_back(values[3], values[11], std::atan2(values[10], values[2]));
  }
  if (route.poses.size() < 2) {
    return Status::error(StatusCode::kParseError, "%s: fewer than 2 poses", path.c_str());
  }
  return route;
}

namespace {

// Headings of the four street directions, counter-clockwise from +x.
constexpr int kDx[4] = {1, 0, -1, 0};
constexpr int kDy[4] = {0, 1, 0, -1};

}  // namespace

Route campus_route(const CampusRouteOptions& options) {
  Route route;
  route.name = "campus";
  Pcg32 random(options.seed, 0x63616d70ULL);  // stream "camp"
  const int nx = options.blocks_x + 1;        // intersections per row
  const int ny = options.blocks_y + 1;
  // Visits per street segment: index by intersection and direction (east / north).
  std::vector<int> visits(static_cast<std::size_t>(nx * ny * 2), 0);
  auto segment = [&](int x, int y, int direction) -> int& {
    // A segment is named by its western/southern intersection and its axis.
    int sx = x;
    int sy = y;
    if (direction == 2) {
      sx = x - 1;
    } else if (direction == 3) {
      sy = y - 1;
    }
    return visits[static_cast<std::size_t>((sy * nx + sx) * 2 + (direction % 2))];
  };
  int x = 0;
  int y = 0;
  int heading = 0;
  const double step = options.metres_per_frame;
  const double block = options.block_metres;
  double along = 0.0;  // metres along the current segment
  double heading_angle = 0.0;
  const double kCornerRate = 0.35;  // rad per frame at most while turning: rounded corners
  for (std::size_t frame = 0; frame < options.frames; ++frame) {
    const double px = (x + kDx[heading] * along / block) * block;
    const double py = (y + kDy[heading] * along / block) * block;
    const double target = heading * M_PI / 2.0;
    double delta = SE2::normalize_angle(target - heading_angle);
    if (std::fabs(delta) > kCornerRate) {
      delta = delta > 0 ? kCornerRate : -kCornerRate;
    }
    heading_angle = SE2::normalize_angle(heading_angle + delta);
    route.poses.emplace_back(px, py, heading_angle);
    along += step;
    if (along < block) {
      continue;
    }
    // At the next intersection: choose the least-visited allowed direction (ties at random).
    ++segment(x, y, heading);
    x += kDx[heading];
    y += kDy[heading];
    along -= block;
    int best[3];
    int best_count = 0;
    int best_visits = 1 << 30;
    for (const int turn : {0, 1, 3}) {  // straight, left, right
      const int direction = (heading + turn) % 4;
      const int to_x = x + kDx[direction];
      const int to_y = y + kDy[direction];
      if (to_x < 0 || to_y < 0 || to_x >= nx || to_y >= ny) {
        continue;
      }
      const int count = segment(x, y, direction);
      if (count < best_visits) {
        best_visits = count;
        best_count = 0;
      }
      if (count == best_visits) {
        best[best_count++] = direction;
      }
    }
    if (best_count == 0) {
      heading = (heading + 2) % 4;  // dead end: turn back
    } else if (random.bernoulli(options.explore_probability)) {
      heading = best[random.uniform_below(static_cast<std::uint32_t>(best_count))];
    } else {
      int allowed[3];
      int allowed_count = 0;
      for (const int turn : {0, 1, 3}) {
        const int direction = (heading + turn) % 4;
        const int to_x = x + kDx[direction];
        const int to_y = y + kDy[direction];
        if (to_x >= 0 && to_y >= 0 && to_x < nx && to_y < ny) {
          allowed[allowed_count++] = direction;
        }
      }
      heading = allowed[random.uniform_below(static_cast<std::uint32_t>(allowed_count))];
    }
  }
  return route;
}

}  // namespace lcv

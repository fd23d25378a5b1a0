#include "lcv/map/main_map.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <new>

#include "lcv/pose_graph/residual.hpp"
#include "lcv/pose_graph/robust_kernel.hpp"
#include "lcv/pose_graph/suitesparse_allocator.hpp"

namespace lcv {

Status MainMap::init(const MainMapOptions& options) {
  if (options.window == 0 || options.max_windows < 2 || options.max_loops == 0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "main map: window >= 1, max_windows >= 2 and max_loops >= 1 needed");
  }
  options_ = options;
  pose_graph::use_single_threaded_cholmod();  // one thread, deterministic (MISSION.md)
  frame_capacity_ = options.window * options.max_windows;
  LCV_RETURN_IF_ERROR(
      graph_.init(options.max_windows, options.max_windows - 1 + options.max_loops));
  node_odometry_.reset(new (std::nothrow) SE2[options.max_windows]);
  node_travelled_.reset(new (std::nothrow) double[options.max_windows]());
  loop_edges_.reset(new (std::nothrow) std::size_t[options.max_loops]());
  loop_kept_.reset(new (std::nothrow) bool[options.max_loops]());
  loop_geometry_.reset(new (std::nothrow) LoopGeometry[options.max_loops]);
  frame_odometry_.reset(new (std::nothrow) SE2[frame_capacity_]);
  frame_fallback_.reset(new (std::nothrow) bool[frame_capacity_]());
  node_anchor_.reset(new (std::nothrow) std::uint32_t[options.max_windows]());
  loop_inputs_.reset(new (std::nothrow) LoopInput[options.max_loops]);
  solver_ = std::make_unique<pose_graph::Solver<SE2>>();
  solver_ready_ = false;
  window_fallback_ = false;
  total_iterations_ = 0;
  reanalyses_ = 0;
  if (!node_odometry_ || !node_travelled_ || !loop_edges_ || !loop_kept_ || !loop_geometry_ ||
      !frame_odometry_ || !frame_fallback_ || !node_anchor_ || !loop_inputs_) {
    return Status::error(StatusCode::kCapacityExceeded, "main map: out of memory");
  }
  frames_ = 0;
  windows_ = 0;
  loops_ = 0;
  kept_loops_ = 0;
  dropped_loops_ = 0;
  return Status();
}

std::size_t MainMap::storage_bytes_for(const MainMapOptions& options) noexcept {
  const double windows = static_cast<double>(options.max_windows);
  const double loops = static_cast<double>(options.max_loops);
  const double frames = static_cast<double>(options.window) * windows;
  const double graph =
      static_cast<double>(pose_graph::Graph<SE2>::storage_bytes(1, 1) -
                          pose_graph::Graph<SE2>::storage_bytes(0, 1)) *
          windows +
      static_cast<double>(pose_graph::Graph<SE2>::storage_bytes(0, 1)) * (windows + loops);
  const double bytes =
      graph + windows * (sizeof(SE2) + sizeof(double) + sizeof(std::uint32_t)) +
      loops * (sizeof(std::size_t) + sizeof(bool) + sizeof(LoopGeometry) + sizeof(LoopInput)) +
      frames * (sizeof(SE2) + sizeof(bool));
  return bytes >= 9e18 ? std::size_t{9} * 1000000000000000000U : static_cast<std::size_t>(bytes);
}

bool MainMap::loop_admissible(const MainMapOptions& options, std::uint32_t frames,
                              std::size_t loops, std::uint32_t query,
                              std::uint32_t match) noexcept {
  const std::size_t capacity = options.window * options.max_windows;
  return query < frames && match < frames && query < capacity && match < capacity &&
         loops < options.max_loops && query / options.window != match / options.window;
}

void MainMap::add_frame(const SE2& odometry_pose, double travelled_m,
                        bool odometry_fallback) noexcept {
  if (frames_ >= frame_capacity_) {
    return;  // beyond capacity: frames are not represented (corrected_pose falls back)
  }
  frame_odometry_[frames_] = odometry_pose;
  frame_fallback_[frames_] = odometry_fallback;
  const bool starts_window = frames_ % options_.window == 0;
  if (odometry_fallback && !starts_window) {
    window_fallback_ = true;
  }
  if (starts_window) {
    const std::size_t node = windows_;
    // Warm start: the predecessor's optimised estimate composed with the odometry since.
    const SE2 initial = node == 0 ? odometry_pose
                                  : graph_.estimate(static_cast<pose_graph::NodeIndex>(node - 1))
                                        .compose(node_odometry_[node - 1].between(odometry_pose));
    const Result<pose_graph::NodeIndex> added = graph_.add_node(initial, frames_);
    if (added.ok()) {
      node_odometry_[node] = odometry_pose;
      node_travelled_[node] = travelled_m;
      if (node == 0) {
        graph_.set_fixed(0, true).ignore();  // the gauge: the first node stays
      } else {
        const double metres = travelled_m - node_travelled_[node - 1];
        const OdometryNoise& n = options_.noise;
        // A fallback frame inside the window, or this frame's own motion being one.
        const double scale =
            window_fallback_ || odometry_fallback ? options_.fallback_sigma_scale : 1.0;
        const double sigma_xy =
            scale * std::max(n.minimum_translation_sigma, n.translation_sigma_per_metre * metres);
        const double sigma_angle =
            scale * std::max(n.minimum_rotation_sigma, n.rotation_sigma_per_metre * metres);
        Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
        information(0, 0) = information(1, 1) = 1.0 / (sigma_xy * sigma_xy);
        information(2, 2) = 1.0 / (sigma_angle * sigma_angle);
        graph_
            .add_edge(static_cast<pose_graph::NodeIndex>(node - 1),
                      static_cast<pose_graph::NodeIndex>(node),
                      node_odometry_[node - 1].between(odometry_pose), information,
                      pose_graph::EdgeKind::kOdometry)
            .ignore();  // capacity was sized for every node's odometry edge
      }
      ++windows_;
    }
    window_fallback_ = false;
  }
  ++frames_;
}

bool MainMap::loop_ends(std::uint32_t query, std::uint32_t match, LoopEnds* ends) noexcept {
  if (!loop_admissible(options_, frames_, loops_, query, match)) {
    ++dropped_loops_;
    return false;
  }
  ends->query_node = query / options_.window;
  ends->match_node = match / options_.window;
  ends->query_offset = node_odometry_[ends->query_node].between(frame_odometry_[query]);
  ends->match_offset = node_odometry_[ends->match_node].between(frame_odometry_[match]);
  return true;
}

bool MainMap::add_loop_edge(const LoopEnds& ends, const LoopGeometry& geometry) noexcept {
  const auto a = static_cast<pose_graph::NodeIndex>(ends.query_node);
  const auto b = static_cast<pose_graph::NodeIndex>(ends.match_node);
  const std::size_t edge = graph_.edge_count();
  Status added;
  if (geometry.metric) {
    added = graph_.add_edge(a, b, geometry.measurement, geometry.information,
                            pose_graph::EdgeKind::kLoop);
  } else {
    const double relative_angle = graph_.estimate(b).angle() - graph_.estimate(a).angle();
    const Eigen::Vector2d position =
        geometry.query_offset -
        SE2(0.0, 0.0, relative_angle).rotation_matrix() * geometry.match_offset;
    const Eigen::Matrix2d information =
        Eigen::Matrix2d::Identity() / (geometry.sigma * geometry.sigma);
    added = graph_.add_position_edge(a, b, position, information, pose_graph::EdgeKind::kLoop);
  }
  if (!added.ok()) {
    ++dropped_loops_;
    return false;
  }
  loop_edges_[loops_] = edge;
  loop_kept_[loops_] = true;
  ++node_anchor_[ends.query_node];
  ++node_anchor_[ends.match_node];
  loop_geometry_[loops_] = geometry;
  ++loops_;
  return true;
}

bool MainMap::add_loop(std::uint32_t query, std::uint32_t match) noexcept {
  LoopEnds ends;
  if (!loop_ends(query, match, &ends)) {
    return false;
  }
  loop_inputs_[loops_] = LoopInput{query, match, false, SE2(), 0.0, 0.0};
  LoopGeometry geometry;
  geometry.query_offset = ends.query_offset.translation();
  geometry.match_offset = ends.match_offset.translation();
  geometry.sigma =
      options_.loop_sigma_m + options_.loop_heading_sigma * ends.match_offset.translation().norm();
  return add_loop_edge(ends, geometry);
}

bool MainMap::add_loop_pose(std::uint32_t query, std::uint32_t match, const SE2& match_in_query,
                            double sigma_m, double sigma_rad) noexcept {
  if (!(sigma_m > 0.0) || !(sigma_rad > 0.0)) {
    ++dropped_loops_;
    return false;
  }
  LoopEnds ends;
  if (!loop_ends(query, match, &ends)) {
    return false;
  }
  loop_inputs_[loops_] = LoopInput{query, match, true, match_in_query, sigma_m, sigma_rad};
  LoopGeometry geometry;
  geometry.metric = true;
  geometry.measurement =
      ends.query_offset.compose(match_in_query).compose(ends.match_offset.inverse());
  geometry.information = Eigen::Matrix3d::Zero();
  geometry.information(0, 0) = geometry.information(1, 1) = 1.0 / (sigma_m * sigma_m);
  geometry.information(2, 2) = 1.0 / (sigma_rad * sigma_rad);
  return add_loop_edge(ends, geometry);
}

pose_graph::Options MainMap::solver_options(int max_iterations) const noexcept {
  pose_graph::Options options;
  options.method = pose_graph::Method::kGaussNewton;
  options.max_iterations = max_iterations;
  options.kernel = options_.kernel;
  options.kernel_width = options_.kernel_width;
  return options;
}

Status MainMap::solve(pose_graph::Summary* summary) {
  if (windows_ < 2) {
    return Status();
  }
  pose_graph::Solver<SE2> solver;
  const pose_graph::Options options = solver_options(options_.max_iterations);
  pose_graph::Summary local;
  pose_graph::Summary& result = summary != nullptr ? *summary : local;
  const std::size_t stages = std::max<std::size_t>(1, options_.solve_stages);
  if (stages == 1) {
    LCV_RETURN_IF_ERROR(solver.init(graph_, options));
    LCV_RETURN_IF_ERROR(solver.solve(graph_, &result));
    total_iterations_ += static_cast<std::uint64_t>(result.iterations);
  } else {
    // Stage s enables the first loops_ * s / stages loops (zero information for the others: the
    // pattern stays, so the solver analyses it once).
    for (std::size_t loop = 0; loop < loops_; ++loop) {
      set_loop_measurement(loop, false);
    }
    LCV_RETURN_IF_ERROR(solver.init(graph_, options));
    int iterations = 0;
    for (std::size_t stage = 1; stage <= stages; ++stage) {
      const std::size_t enabled = loops_ * stage / stages;
      for (std::size_t loop = 0; loop < enabled; ++loop) {
        set_loop_measurement(loop, true);
      }
      LCV_RETURN_IF_ERROR(solver.solve(graph_, &result));
      iterations += result.iterations;
    }
    result.iterations = iterations;
    total_iterations_ += static_cast<std::uint64_t>(iterations);
  }
  ++reanalyses_;
  update_kept_loops();
  return Status();
}

Status MainMap::solve_slice(int max_iterations, pose_graph::Summary* summary) {
  pose_graph::Summary local;
  pose_graph::Summary& result = summary != nullptr ? *summary : local;
  result = pose_graph::Summary{};
  if (windows_ < 2) {
    return Status();
  }
  pose_graph::Options options = solver_options(std::max(1, max_iterations));
  // The kept solver re-analyses only when the map outgrows the analysed headroom.
  options.reserve_nodes = options_.reserve_windows;
  options.reserve_loop_band = options_.reserve_loop_band;
  options.reserve_loop_length = options_.reserve_loop_length;
  if (!solver_ready_) {
    LCV_RETURN_IF_ERROR(solver_->init(graph_, options));
    solver_ready_ = true;
    ++reanalyses_;
  }
  const Status solved = solver_->solve(graph_, &result);
  reanalyses_ += result.pattern_rebuilt ? 1U : 0U;
  total_iterations_ += static_cast<std::uint64_t>(result.iterations);
  update_kept_loops();
  return solved;
}

void MainMap::update_kept_loops() noexcept {
  // Which loops does the robust kernel keep (weight >= 0.5)?
  kept_loops_ = 0;
  for (std::size_t node = 0; node < windows_; ++node) {
    node_anchor_[node] = 0;
  }
  for (std::size_t loop = 0; loop < loops_; ++loop) {
    const pose_graph::Edge<SE2>& edge = graph_.edge(loop_edges_[loop]);
    double chi2 = 0.0;
    if (loop_geometry_[loop].metric) {
      SE2::Tangent error;
      pose_graph::relative_pose_error(graph_.estimate(edge.from), graph_.estimate(edge.to),
                                      edge.measurement, &error, nullptr, nullptr);
      chi2 = error.dot(edge.information * error);
    } else {
      Eigen::Vector2d error;
      pose_graph::position_error(graph_.estimate(edge.from), graph_.estimate(edge.to),
                                 edge.position, &error, nullptr, nullptr);
      chi2 = error.dot(edge.information.topLeftCorner<2, 2>() * error);
    }
    const double weight =
        pose_graph::evaluate_kernel(options_.kernel, options_.kernel_width, chi2).weight;
    loop_kept_[loop] = weight >= 0.5;
    if (loop_kept_[loop]) {
      ++kept_loops_;
      ++node_anchor_[static_cast<std::size_t>(edge.from)];
      ++node_anchor_[static_cast<std::size_t>(edge.to)];
    }
  }
}

bool MainMap::newest_node(NewestNode* out) const noexcept {
  if (windows_ == 0) {
    return false;
  }
  const std::size_t node = windows_ - 1;
  out->node = static_cast<std::uint32_t>(node);
  out->frame = static_cast<std::uint32_t>(node * options_.window);
  out->estimate = graph_.estimate(static_cast<pose_graph::NodeIndex>(node));
  out->odometry = node_odometry_[node];
  return true;
}

Eigen::Matrix3d MainMap::newest_covariance() const noexcept {
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  if (windows_ == 0) {
    return covariance;
  }
  std::size_t anchor = 0;  // node 0 is the gauge
  for (std::size_t node = windows_; node-- > 0;) {
    if (node_anchor_[node] > 0) {
      anchor = node;
      break;
    }
  }
  const double metres = node_travelled_[windows_ - 1] - node_travelled_[anchor];
  const OdometryNoise& n = options_.noise;
  const double sigma_xy =
      std::max(n.minimum_translation_sigma, n.translation_sigma_per_metre * metres);
  const double sigma_angle =
      std::max(n.minimum_rotation_sigma, n.rotation_sigma_per_metre * metres);
  covariance(0, 0) = covariance(1, 1) = sigma_xy * sigma_xy;
  covariance(2, 2) = sigma_angle * sigma_angle;
  return covariance;
}

void MainMap::set_loop_measurement(std::size_t loop, bool enabled) noexcept {
  const std::size_t index = loop_edges_[loop];
  const pose_graph::Edge<SE2>& edge = graph_.edge(index);
  const LoopGeometry& geometry = loop_geometry_[loop];
  if (geometry.metric) {
    graph_.set_edge_measurement(
        index, geometry.measurement,
        enabled ? geometry.information : Eigen::Matrix3d(Eigen::Matrix3d::Zero()));
    return;
  }
  const double relative_angle =
      graph_.estimate(edge.to).angle() - graph_.estimate(edge.from).angle();
  const Eigen::Vector2d position =
      geometry.query_offset -
      SE2(0.0, 0.0, relative_angle).rotation_matrix() * geometry.match_offset;
  const Eigen::Matrix2d information =
      enabled ? Eigen::Matrix2d(Eigen::Matrix2d::Identity() / (geometry.sigma * geometry.sigma))
              : Eigen::Matrix2d(Eigen::Matrix2d::Zero());
  graph_.set_position_edge_measurement(index, position, information);
}

SE2 MainMap::corrected_pose(std::uint32_t frame, const SE2& odometry_pose) const noexcept {
  if (frame >= frames_ || frame >= frame_capacity_) {
    return odometry_pose;
  }
  const std::size_t node = std::min<std::size_t>(frame / options_.window, windows_ - 1);
  const auto index = static_cast<pose_graph::NodeIndex>(node);
  return graph_.estimate(index).compose(node_odometry_[node].between(odometry_pose));
}

bool MainMap::loop_kept(std::size_t loop_index) const noexcept {
  return loop_index < loops_ && loop_kept_[loop_index];
}

}  // namespace lcv

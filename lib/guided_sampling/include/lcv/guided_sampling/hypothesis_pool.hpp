// Odometry trajectory and the pool of robot-trajectory hypotheses (K. Tanaka, "Incremental Loop
// Closure Verification by Guided Sampling", sections III-A and III-C).
//
// A hypothesis h is odometry plus one loop (i, j), i > j: only the cycle between the loop's
// endpoints moves; the prefix (frames < j) stays where odometry put it; the suffix (frames > i)
// moves rigidly with frame i. The cycle is solved as a pose graph of `cycle_nodes`
// (C) nodes placed evenly along [j, i] — the same pattern for every hypothesis, so the solver's
// symbolic analysis is done once at init and each hypothesis solve is allocation-free. For cycles
// of more than C windows, C nodes are coarser than one per window; for shorter ones, finer.
//
// What is stored per hypothesis: the loop, its creation frame, and per cycle node the correction
// D_k = X_k(solved) * X_k(odometry)^-1 as (x, y, cos, sin) floats. The position of frame t under h
// is
//   p(t, h) = odometry(t)                  for t < j,
//             D_k * odometry(t)            for f_k <= t < f_{k+1} (node k, rigid from it),
//             D_{C-1} * odometry(t)        for t >= i,
// so evaluating p(t, h) costs O(1), and so does the consistency test ||p(t,h) - p(t',h)|| < T_p of
// a constraint (t, t'). The consistency matrix is never materialised (see docs/guided_sampling.md).
//
// Memory: M hypotheses x (C x 20 + 32) bytes; the trajectory 32 bytes per frame held (rounded up
// to a power of two frames).
// init allocates everything; no later call allocates.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/ring_buffer.hpp"
#include "lcv/core/status.hpp"
#include "lcv/geometry/se2.hpp"

namespace lcv {

/// Odometry poses X_t (X_0 = identity) and travelled distance per frame, for the last
/// `capacity` frames. Storage is rounded up to a power of two so that a look-up is a mask, not a
/// division (the consistency tests make thousands per frame); contains() still holds exactly the
/// last `capacity` frames.
class OdometryTrajectory {
 public:
  Status init(std::size_t capacity);
  /// Appends frame t = frame_count(): X_t = X_{t-1} * motion (the first frame is the identity and
  /// ignores `motion`).
  void append(const SE2& motion) noexcept;

  [[nodiscard]] bool contains(std::uint32_t frame) const noexcept {
    return frame < next_ && next_ - frame <= capacity_;
  }
  /// Precondition: contains(frame).
  [[nodiscard]] const SE2& pose(std::uint32_t frame) const noexcept { return entry(frame).pose; }
  /// Distance travelled from frame 0 to `frame`. Precondition: contains(frame).
  [[nodiscard]] double distance(std::uint32_t frame) const noexcept {
    return entry(frame).distance;
  }
  /// Asks the cache for the entry of `frame` ahead of its use (any frame; no effect otherwise).
  void prefetch(std::uint32_t frame) const noexcept {
    __builtin_prefetch(&entries_[frame & mask_]);
  }
  [[nodiscard]] std::uint32_t frame_count() const noexcept {
    return static_cast<std::uint32_t>(next_);
  }
  [[nodiscard]] std::size_t storage_bytes() const noexcept { return (mask_ + 1) * sizeof(Entry); }

 private:
  struct Entry {
    SE2 pose;
    double distance = 0.0;
  };
  [[nodiscard]] const Entry& entry(std::uint32_t frame) const noexcept {
    return entries_[frame & mask_];
  }
  std::unique_ptr<Entry[]> entries_;
  std::uint64_t mask_ = 0;
  std::uint64_t capacity_ = 0;
  std::uint64_t next_ = 0;
};

/// Solves the cycle of one hypothesis: a chain of `count` SE(2) nodes (node 0 fixed) with odometry
/// edges k -> k+1 and one position-only "same place" edge between node count-1 and node 0.
class CycleSolver {
 public:
  virtual ~CycleSolver() = default;
  /// `odometry[k]`: initial guess of node k; `edge_information[k]`: 3x3 information of the odometry
  /// edge k -> k+1 (tangent order x, y, angle); `loop_information`: 2x2 information of the
  /// position-only loop edge. Writes the solved poses into `solved`. Must not allocate.
  virtual Status solve(const SE2* odometry, const Eigen::Matrix3d* edge_information,
                       const Eigen::Matrix2d& loop_information, std::size_t count,
                       SE2* solved) noexcept = 0;
};

struct HypothesisOptions {
  std::size_t capacity = 2000;                ///< M: hypotheses held
  std::size_t cycle_nodes = 32;               ///< C: nodes of a hypothesis cycle (>= 2)
  double translation_sigma_per_metre = 0.05;  ///< odometry edge: sigma_xy = this x distance
  double rotation_sigma_per_metre = 0.005;    ///< odometry edge: sigma_angle (rad) per metre
  double minimum_translation_sigma = 0.05;    ///< floor of sigma_xy (m) for short edges
  double minimum_rotation_sigma = 0.002;      ///< floor of sigma_angle (rad)
  double loop_sigma = 3.0;                    ///< "same place" edge: loose position sigma (m)
};

struct Hypothesis {
  std::uint32_t query = 0;           ///< i, the later frame of the loop
  std::uint32_t match = 0;           ///< j < i
  std::uint32_t created_frame = 0;   ///< frame at which it was built
  std::uint64_t matched_cursor = 0;  ///< next entry of the matched log its weight has to count
  bool valid = false;
};

class HypothesisPool {
 public:
  Status init(const HypothesisOptions& options);

  /// Builds hypothesis (query, match) from the odometry, solving its cycle with `solver`, into
  /// `slot`. Preconditions: query > match, both frames held by `trajectory`, slot < capacity.
  Status build(std::uint32_t slot, std::uint32_t query, std::uint32_t match,
               std::uint32_t created_frame, const OdometryTrajectory& trajectory,
               CycleSolver& solver) noexcept;
  void invalidate(std::uint32_t slot) noexcept { hypotheses_[slot].valid = false; }

  /// p(frame, h). Returns false when the frame is no longer held by the trajectory.
  [[nodiscard]] bool position(std::uint32_t slot, std::uint32_t frame,
                              const OdometryTrajectory& trajectory,
                              Eigen::Vector2d* position) const noexcept;
  /// ||p(query,h) - p(match,h)|| < threshold; false when a frame is no longer held or the
  /// hypothesis is not valid.
  [[nodiscard]] bool consistent(std::uint32_t slot, std::uint32_t query, std::uint32_t match,
                                const OdometryTrajectory& trajectory,
                                double threshold) const noexcept;
  /// p(frame, h) from the odometry position of `frame` (what position() computes, without the
  /// trajectory look-up). Precondition: the hypothesis in `slot` was built.
  [[nodiscard]] Eigen::Vector2d map_position(std::uint32_t slot, std::uint32_t frame,
                                             const Eigen::Vector2d& odometry) const noexcept {
    const Hypothesis& hypothesis = hypotheses_[slot];
    if (frame < hypothesis.match) {
      return odometry;
    }
    const std::size_t k =
        frame >= hypothesis.query ? options_.cycle_nodes - 1 : node_of(slot, frame);
    const Correction& c = corrections_[static_cast<std::size_t>(slot) * options_.cycle_nodes + k];
    const double cosine = static_cast<double>(c.cosine);
    const double sine = static_cast<double>(c.sine);
    return Eigen::Vector2d(cosine * odometry.x() - sine * odometry.y() + static_cast<double>(c.x),
                           sine * odometry.x() + cosine * odometry.y() + static_cast<double>(c.y));
  }
  [[nodiscard]] bool valid(std::uint32_t slot) const noexcept { return hypotheses_[slot].valid; }

  [[nodiscard]] Hypothesis& at(std::uint32_t slot) noexcept { return hypotheses_[slot]; }
  [[nodiscard]] const Hypothesis& at(std::uint32_t slot) const noexcept {
    return hypotheses_[slot];
  }
  [[nodiscard]] std::size_t capacity() const noexcept { return options_.capacity; }
  [[nodiscard]] std::size_t cycle_nodes() const noexcept { return options_.cycle_nodes; }
  /// Frame of cycle node k of a loop (query, match): match + floor(k (query - match) / (C - 1)).
  [[nodiscard]] std::uint32_t node_frame(std::uint32_t query, std::uint32_t match,
                                         std::size_t k) const noexcept;
  [[nodiscard]] std::size_t storage_bytes() const noexcept;

 private:
  struct Correction {
    float x = 0.0F;
    float y = 0.0F;
    float cosine = 1.0F;
    float sine = 0.0F;
  };
  // Largest k with node_frame(k) <= frame, for match <= frame < query: an estimate from the
  // node spacing, corrected on the node-frame table (no division).
  [[nodiscard]] std::size_t node_of(std::uint32_t slot, std::uint32_t frame) const noexcept {
    const Hypothesis& hypothesis = hypotheses_[slot];
    const std::uint32_t* frames =
        node_frames_.get() + static_cast<std::size_t>(slot) * options_.cycle_nodes;
    const std::size_t last = options_.cycle_nodes - 1;
    auto k =
        static_cast<std::size_t>(static_cast<double>(frame - hypothesis.match) * node_scale_[slot]);
    k = k < last ? k : last;
    while (k < last && frames[k + 1] <= frame) {
      ++k;
    }
    while (k > 0 && frames[k] > frame) {
      --k;
    }
    return k;
  }

  HypothesisOptions options_;
  std::unique_ptr<Hypothesis[]> hypotheses_;
  std::unique_ptr<Correction[]> corrections_;     // capacity x cycle_nodes
  std::unique_ptr<std::uint32_t[]> node_frames_;  // capacity x cycle_nodes: node_frame(k)
  std::unique_ptr<double[]> node_scale_;          // per slot: (C - 1) / (query - match)
  // Solve workspaces, sized once.
  std::unique_ptr<SE2[]> node_odometry_;
  std::unique_ptr<SE2[]> node_solved_;
  std::unique_ptr<Eigen::Matrix3d[]> edge_information_;
};

}  // namespace lcv

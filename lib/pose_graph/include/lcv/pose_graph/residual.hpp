// The edge error functions of the pose graph and their analytic Jacobians.
//
// Contract
// - g2o's error definitions (docs/MISSION.md "Facts about this environment"), so that chi2 values
//   are comparable with g2o's and with the community's published figures:
//     SE2 (EdgeSE2):         E = Z^-1 (X_i^-1 X_j),  e = (t_E, normalize(theta_E))
//     SE3 (EdgeSE3, QUAT):   E = Z^-1 (X_i^-1 X_j),  e = (t_E, vec(q_E)) with q_E.w() >= 0
//     position (SE2 only):   e = R_i^T (t_j - t_i) - z     (the (x, y) of node j in frame i)
//   chi2 of an edge = e^T Omega e.
// - Jacobians are taken with respect to the solver's update (the retraction `retract`):
//     SE2: t <- t + R dt, theta <- theta + dtheta (g2o's SE2 oplus);
//     SE3: t <- t + R drho, q <- q * Exp(dphi).
//   They agree with the right-plus X * Exp(delta) of lcv/geometry to first order at delta = 0.
//   Derivation in docs/pose_graph.md; tests/pose_graph compares them with central differences.
// - Allocates nothing; O(1): about 60 (SE2) / 400 (SE3) flops per call.
#pragma once

#include <Eigen/Core>

#include "lcv/geometry/se2.hpp"
#include "lcv/geometry/se3.hpp"

namespace lcv::pose_graph {

/// The solver's update of a pose by a tangent step (see the contract above).
[[nodiscard]] SE2 retract(const SE2& pose, const SE2::Tangent& delta) noexcept;
[[nodiscard]] SE3 retract(const SE3& pose, const SE3::Tangent& delta) noexcept;

/// Relative-pose error of an edge from -> to with measurement Z; Jacobians with respect to the
/// updates of `from` and `to` (nullptr to skip both).
void relative_pose_error(const SE2& from, const SE2& to, const SE2& measurement,
                         SE2::Tangent* error, SE2::Jacobian* jacobian_from,
                         SE2::Jacobian* jacobian_to) noexcept;
void relative_pose_error(const SE3& from, const SE3& to, const SE3& measurement,
                         SE3::Tangent* error, SE3::Jacobian* jacobian_from,
                         SE3::Jacobian* jacobian_to) noexcept;

/// Position-only error of an edge from -> to with measured position z (x, y of `to` in the frame
/// of `from`); Jacobians 2x3 (nullptr to skip both).
void position_error(const SE2& from, const SE2& to, const Eigen::Vector2d& measurement,
                    Eigen::Vector2d* error, Eigen::Matrix<double, 2, 3>* jacobian_from,
                    Eigen::Matrix<double, 2, 3>* jacobian_to) noexcept;

}  // namespace lcv::pose_graph

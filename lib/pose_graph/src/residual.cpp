#include "lcv/pose_graph/residual.hpp"

#include "lcv/geometry/so3.hpp"

namespace lcv::pose_graph {

SE2 retract(const SE2& pose, const SE2::Tangent& delta) noexcept {
  return SE2(pose.translation() + pose.rotation_matrix() * delta.head<2>(),
             pose.angle() + delta.z());
}

SE3 retract(const SE3& pose, const SE3::Tangent& delta) noexcept {
  const Eigen::Vector3d translation = pose.translation() + pose.rotation() * delta.head<3>();
  return SE3(pose.rotation() * so3_exp(delta.tail<3>()), translation);
}

void relative_pose_error(const SE2& from, const SE2& to, const SE2& measurement,
                         SE2::Tangent* error, SE2::Jacobian* jacobian_from,
                         SE2::Jacobian* jacobian_to) noexcept {
  const Eigen::Matrix2d rotation_from_t = from.rotation_matrix().transpose();
  const Eigen::Matrix2d rotation_measurement_t = measurement.rotation_matrix().transpose();
  // Delta = X_i^-1 X_j.
  const Eigen::Vector2d delta_translation =
      rotation_from_t * (to.translation() - from.translation());
  const double delta_angle = to.angle() - from.angle();
  error->head<2>() = rotation_measurement_t * (delta_translation - measurement.translation());
  (*error)(2) = SE2::normalize_angle(delta_angle - measurement.angle());
  if (jacobian_from == nullptr || jacobian_to == nullptr) {
    return;
  }
  // d t_Delta / d dt_i = -I, d t_Delta / d dtheta_i = (t_Delta.y, -t_Delta.x);
  // d t_Delta / d dt_j = R(theta_Delta), d theta_E / d dtheta_i = -1, / d dtheta_j = +1.
  jacobian_from->topLeftCorner<2, 2>() = -rotation_measurement_t;
  jacobian_from->topRightCorner<2, 1>() =
      rotation_measurement_t * Eigen::Vector2d(delta_translation.y(), -delta_translation.x());
  jacobian_from->bottomRows<1>() << 0.0, 0.0, -1.0;
  jacobian_to->topLeftCorner<2, 2>() =
      rotation_measurement_t * rotation_from_t * to.rotation_matrix();
  jacobian_to->topRightCorner<2, 1>().setZero();
  jacobian_to->bottomRows<1>() << 0.0, 0.0, 1.0;
}

void relative_pose_error(const SE3& from, const SE3& to, const SE3& measurement,
                         SE3::Tangent* error, SE3::Jacobian* jacobian_from,
                         SE3::Jacobian* jacobian_to) noexcept {
  const Eigen::Quaterniond from_inverse = from.rotation().conjugate();
  const Eigen::Quaterniond measurement_inverse = measurement.rotation().conjugate();
  // Delta = X_i^-1 X_j, E = Z^-1 Delta.
  const Eigen::Quaterniond delta_rotation = from_inverse * to.rotation();
  const Eigen::Vector3d delta_translation = from_inverse * (to.translation() - from.translation());
  Eigen::Quaterniond error_rotation = measurement_inverse * delta_rotation;
  if (error_rotation.w() < 0.0) {
    error_rotation.coeffs() = -error_rotation.coeffs();
  }
  const Eigen::Matrix3d measurement_rotation_t = measurement_inverse.toRotationMatrix();
  error->head<3>() = measurement_rotation_t * (delta_translation - measurement.translation());
  error->tail<3>() = error_rotation.vec();
  if (jacobian_from == nullptr || jacobian_to == nullptr) {
    return;
  }
  // With R_E' = R_E Exp(w): d vec(q_E) / d w = 1/2 (w_E I + [v_E]x) =: G.
  // Perturbing i: R_E' = R_E Exp(-R_Delta^T dphi_i), t_Delta' = t_Delta - drho_i + [t_Delta]x
  // dphi_i. Perturbing j: R_E' = R_E Exp(dphi_j), t_E' = t_E + R_E drho_j.
  const Eigen::Matrix3d g =
      0.5 * (error_rotation.w() * Eigen::Matrix3d::Identity() + skew(error_rotation.vec()));
  const Eigen::Matrix3d delta_rotation_t = delta_rotation.conjugate().toRotationMatrix();
  jacobian_from->topLeftCorner<3, 3>() = -measurement_rotation_t;
  jacobian_from->topRightCorner<3, 3>() = measurement_rotation_t * skew(delta_translation);
  jacobian_from->bottomLeftCorner<3, 3>().setZero();
  jacobian_from->bottomRightCorner<3, 3>() = -g * delta_rotation_t;
  jacobian_to->topLeftCorner<3, 3>() = error_rotation.toRotationMatrix();
  jacobian_to->topRightCorner<3, 3>().setZero();
  jacobian_to->bottomLeftCorner<3, 3>().setZero();
  jacobian_to->bottomRightCorner<3, 3>() = g;
}

void position_error(const SE2& from, const SE2& to, const Eigen::Vector2d& measurement,
                    Eigen::Vector2d* error, Eigen::Matrix<double, 2, 3>* jacobian_from,
                    Eigen::Matrix<double, 2, 3>* jacobian_to) noexcept {
  const Eigen::Matrix2d rotation_from_t = from.rotation_matrix().transpose();
  const Eigen::Vector2d delta_translation =
      rotation_from_t * (to.translation() - from.translation());
  *error = delta_translation - measurement;
  if (jacobian_from == nullptr || jacobian_to == nullptr) {
    return;
  }
  jacobian_from->leftCols<2>() = -Eigen::Matrix2d::Identity();
  jacobian_from->col(2) = Eigen::Vector2d(delta_translation.y(), -delta_translation.x());
  jacobian_to->leftCols<2>() = rotation_from_t * to.rotation_matrix();
  jacobian_to->col(2).setZero();
}

}  // namespace lcv::pose_graph

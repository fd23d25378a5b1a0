// SE3: rigid motion of space (rotation as a unit quaternion, translation), over Eigen fixed-size
// types.
//
// Contract
// - A value type of 64 bytes (16-byte aligned); allocates nothing; every operation is O(1).
// - The quaternion is kept unit length (constructors normalise it).
// - Lie-group vocabulary as in Sophus/manif (STYLE item 8): DoF, Tangent, exp, log, inverse,
//   compose, between, adjoint, plus/minus. Tangent = (rho, phi): translation part first (the order
//   of g2o's EDGE_SE3:QUAT error vector), then the rotation vector.
// - Jacobians are optional fixed-size outputs and are *right* Jacobians with respect to the right
//   perturbation X * Exp(tau), as in Sola, Deray, Atchuthan, "A micro Lie theory for state
//   estimation in robotics" (arXiv:1812.01537), appendix D: exp -> Jr (eq. 179-180, with the
//   Q(rho, phi) block of Barfoot, "State Estimation for Robotics", eq. 7.86), log -> Jr^-1,
//   inverse -> -Ad(X), compose(a, b) -> (Ad(b)^-1, I), between(a, b) -> (-Ad(b^-1 a), I).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lcv {

class SE3 {
 public:
  static constexpr int kDoF = 6;
  using Tangent = Eigen::Matrix<double, kDoF, 1>;
  using Jacobian = Eigen::Matrix<double, kDoF, kDoF>;
  using Translation = Eigen::Vector3d;
  using Rotation = Eigen::Quaterniond;
  using RotationMatrix = Eigen::Matrix3d;

  /// The identity.
  SE3() noexcept = default;
  /// Precondition: rotation is not zero (it is normalised here).
  SE3(const Rotation& rotation, const Translation& translation)
  noexcept : rotation_(rotation.normalized()), translation_(translation) {}

  [[nodiscard]] static SE3 identity() noexcept { return SE3(); }

  /// Exp(tau) = (Exp_SO3(phi), V(phi) rho), with optional right Jacobian Jr(tau).
  [[nodiscard]] static SE3 exp(const Tangent& tau, Jacobian* right_jacobian = nullptr) noexcept;
  /// Log(X), inverse of exp (rotation angle in [0, pi]); optional Jr^-1(Log X).
  [[nodiscard]] Tangent log(Jacobian* inverse_right_jacobian = nullptr) const noexcept;

  /// X^-1; optional Jacobian -Ad(X).
  [[nodiscard]] SE3 inverse(Jacobian* jacobian = nullptr) const noexcept;
  /// this * other; optional Jacobians with respect to this and other.
  [[nodiscard]] SE3 compose(const SE3& other, Jacobian* jacobian_this = nullptr,
                            Jacobian* jacobian_other = nullptr) const noexcept;
  /// this^-1 * other (the motion from this to other); optional Jacobians.
  [[nodiscard]] SE3 between(const SE3& other, Jacobian* jacobian_this = nullptr,
                            Jacobian* jacobian_other = nullptr) const noexcept;
  /// Right plus: this * Exp(tau).
  [[nodiscard]] SE3 plus(const Tangent& tau) const noexcept { return compose(exp(tau)); }
  /// Right minus: Log(other^-1 * this).
  [[nodiscard]] Tangent minus(const SE3& other) const noexcept {
    return other.between(*this).log();
  }

  /// The adjoint matrix Ad(X) = [R, [t]x R; 0, R] (tangent order rho, phi).
  [[nodiscard]] Jacobian adjoint() const noexcept;

  [[nodiscard]] SE3 operator*(const SE3& other) const noexcept { return compose(other); }
  /// Transforms a point: R p + t.
  [[nodiscard]] Translation operator*(const Translation& point) const noexcept {
    return rotation_ * point + translation_;
  }

  [[nodiscard]] const Rotation& rotation() const noexcept { return rotation_; }
  [[nodiscard]] RotationMatrix rotation_matrix() const noexcept {
    return rotation_.toRotationMatrix();
  }
  [[nodiscard]] const Translation& translation() const noexcept { return translation_; }

  /// Precondition: rotation is not zero (it is normalised here).
  void set_rotation(const Rotation& rotation) noexcept { rotation_ = rotation.normalized(); }
  void set_translation(const Translation& translation) noexcept { translation_ = translation; }

 private:
  Rotation rotation_ = Rotation::Identity();
  Translation translation_ = Translation::Zero();
};

/// The Q(rho, phi) block of the SE(3) left Jacobian (Barfoot eq. 7.86); the right Jacobian uses
/// Q(-rho, -phi). Exposed for tests.
[[nodiscard]] Eigen::Matrix3d se3_q_block(const Eigen::Vector3d& rho,
                                          const Eigen::Vector3d& phi) noexcept;

}  // namespace lcv

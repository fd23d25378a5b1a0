// SE2: rigid motion of the plane (x, y, yaw), over Eigen fixed-size types.
//
// Contract
// - A value type of 32 bytes (translation and angle, 16-byte aligned); allocates nothing; every
//   operation is O(1).
// - The angle is kept normalised to [-pi, pi).
// - Lie-group vocabulary as in Sophus/manif (STYLE item 8): DoF, Tangent, exp, log, inverse,
//   compose, between, adjoint, plus/minus. Tangent = (rho_x, rho_y, theta): translation part first,
//   the order g2o uses for its SE2 error vector.
// - Jacobians are optional fixed-size outputs (pass nullptr to skip them) and are *right*
//   Jacobians with respect to the right perturbation X * Exp(tau), as in Sola, Deray, Atchuthan,
//   "A micro Lie theory for state estimation in robotics" (arXiv:1812.01537), section VI and
//   appendix A: exp -> Jr (eq. 163), log -> Jr^-1, inverse -> -Ad(X), compose(a, b) -> (Ad(b)^-1,
//   I), between(a, b) = a^-1 b -> (-Ad(b^-1 a), I).
#pragma once

#include <Eigen/Core>

namespace lcv {

class SE2 {
 public:
  static constexpr int kDoF = 3;
  using Tangent = Eigen::Matrix<double, kDoF, 1>;
  using Jacobian = Eigen::Matrix<double, kDoF, kDoF>;
  using Translation = Eigen::Vector2d;
  using RotationMatrix = Eigen::Matrix2d;

  /// The identity.
  SE2() noexcept = default;
  SE2(double x, double y, double angle)
  noexcept : translation_(x, y), angle_(normalize_angle(angle)) {}
  SE2(const Translation& translation, double angle)
  noexcept : translation_(translation), angle_(normalize_angle(angle)) {}

  [[nodiscard]] static SE2 identity() noexcept { return SE2(); }

  /// Exp(tau) = (V(theta) rho, theta), with optional right Jacobian Jr(tau).
  [[nodiscard]] static SE2 exp(const Tangent& tau, Jacobian* right_jacobian = nullptr) noexcept;
  /// Log(X), inverse of exp; optional Jr^-1(Log X).
  [[nodiscard]] Tangent log(Jacobian* inverse_right_jacobian = nullptr) const noexcept;

  /// X^-1; optional Jacobian -Ad(X).
  [[nodiscard]] SE2 inverse(Jacobian* jacobian = nullptr) const noexcept;
  /// this * other; optional Jacobians with respect to this and other.
  [[nodiscard]] SE2 compose(const SE2& other, Jacobian* jacobian_this = nullptr,
                            Jacobian* jacobian_other = nullptr) const noexcept;
  /// this^-1 * other (the motion from this to other); optional Jacobians.
  [[nodiscard]] SE2 between(const SE2& other, Jacobian* jacobian_this = nullptr,
                            Jacobian* jacobian_other = nullptr) const noexcept;
  /// Right plus: this * Exp(tau).
  [[nodiscard]] SE2 plus(const Tangent& tau) const noexcept { return compose(exp(tau)); }
  /// Right minus: Log(other^-1 * this), so that other.plus(this.minus(other)) == this.
  [[nodiscard]] Tangent minus(const SE2& other) const noexcept {
    return other.between(*this).log();
  }

  /// The adjoint matrix Ad(X) with Ad(X) tau = Log(X Exp(tau) X^-1).
  [[nodiscard]] Jacobian adjoint() const noexcept;

  [[nodiscard]] SE2 operator*(const SE2& other) const noexcept { return compose(other); }
  /// Transforms a point: R p + t.
  [[nodiscard]] Translation operator*(const Translation& point) const noexcept {
    return rotation_matrix() * point + translation_;
  }

  [[nodiscard]] const Translation& translation() const noexcept { return translation_; }
  [[nodiscard]] double x() const noexcept { return translation_.x(); }
  [[nodiscard]] double y() const noexcept { return translation_.y(); }
  [[nodiscard]] double angle() const noexcept { return angle_; }
  [[nodiscard]] RotationMatrix rotation_matrix() const noexcept;

  void set_translation(const Translation& translation) noexcept { translation_ = translation; }
  void set_angle(double angle) noexcept { angle_ = normalize_angle(angle); }

  /// Maps an angle to [-pi, pi).
  [[nodiscard]] static double normalize_angle(double angle) noexcept;

 private:
  Translation translation_ = Translation::Zero();
  double angle_ = 0.0;
};

}  // namespace lcv

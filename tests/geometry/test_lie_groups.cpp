// Tests of SE2, SE3 and the SO(3) helpers: exp/log round trips, group identities, and every
// analytic Jacobian against central differences (GTSAM-style numeric checks).
#include <gtest/gtest.h>

#include <cmath>

#include "lcv/geometry/se2.hpp"
#include "lcv/geometry/se3.hpp"
#include "lcv/geometry/so3.hpp"

namespace {

constexpr double kStep = 1e-6;  // central-difference step
constexpr double kJacobianTolerance = 1e-6;
constexpr double kPi = 3.14159265358979323846;

// Numeric right Jacobian of a map Group -> Group at x: d Log(f(x)^-1 f(x Exp(d))) / d d.
template <class Group, class Function>
typename Group::Jacobian numeric_jacobian(const Group& x, Function f) {
  typename Group::Jacobian jacobian;
  const Group f0 = f(x);
  for (int k = 0; k < Group::kDoF; ++k) {
    typename Group::Tangent delta = Group::Tangent::Zero();
    delta(k) = kStep;
    const typename Group::Tangent forward = f(x.plus(delta)).minus(f0);
    const typename Group::Tangent backward = f(x.plus(-delta)).minus(f0);
    jacobian.col(k) = (forward - backward) / (2.0 * kStep);
  }
  return jacobian;
}

// Numeric Jacobian of a map Tangent -> Group at tau: d Log(f(tau)^-1 f(tau + d)) / d d.
template <class Group, class Function>
typename Group::Jacobian numeric_tangent_jacobian(const typename Group::Tangent& tau, Function f) {
  typename Group::Jacobian jacobian;
  const Group f0 = f(tau);
  for (int k = 0; k < Group::kDoF; ++k) {
    typename Group::Tangent delta = Group::Tangent::Zero();
    delta(k) = kStep;
    jacobian.col(k) = (f(tau + delta).minus(f0) - f(tau - delta).minus(f0)) / (2.0 * kStep);
  }
  return jacobian;
}

// Numeric Jacobian of log: d (Log(x Exp(d)) - Log(x)) / d d.
template <class Group>
typename Group::Jacobian numeric_log_jacobian(const Group& x) {
  typename Group::Jacobian jacobian;
  for (int k = 0; k < Group::kDoF; ++k) {
    typename Group::Tangent delta = Group::Tangent::Zero();
    delta(k) = kStep;
    jacobian.col(k) = (x.plus(delta).log() - x.plus(-delta).log()) / (2.0 * kStep);
  }
  return jacobian;
}

lcv::SE2::Tangent se2_tangent(double x, double y, double theta) {
  lcv::SE2::Tangent tau;
  tau << x, y, theta;
  return tau;
}

lcv::SE3::Tangent se3_tangent(double x, double y, double z, double a, double b, double c) {
  lcv::SE3::Tangent tau;
  tau << x, y, z, a, b, c;
  return tau;
}

// Tangents covering a general case, small angles (the Taylor branches), the branch boundaries and
// angles close to pi.
const lcv::SE2::Tangent kSe2Tangents[] = {
    se2_tangent(0.3, -1.2, 0.7),    se2_tangent(2.0, 0.5, -2.9), se2_tangent(-0.4, 0.1, 1e-3),
    se2_tangent(1.0, 2.0, 1e-9),    se2_tangent(0.0, 0.0, 0.0),  se2_tangent(0.5, -0.5, 0.0099),
    se2_tangent(0.5, -0.5, 0.0101), se2_tangent(-3.0, 1.0, 3.1)};

const lcv::SE3::Tangent kSe3Tangents[] = {
    se3_tangent(0.3, -1.2, 0.4, 0.2, -0.5, 0.7),    se3_tangent(2.0, 0.5, -1.0, 1.5, 1.0, -1.2),
    se3_tangent(-0.4, 0.1, 0.2, 1e-3, -2e-3, 5e-4), se3_tangent(1.0, 2.0, 3.0, 1e-9, 0.0, -1e-9),
    se3_tangent(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),      se3_tangent(0.5, -0.5, 0.2, 0.0099, 0.0, 0.0),
    se3_tangent(0.5, -0.5, 0.2, 0.0, 0.0501, 0.0),  se3_tangent(0.5, -0.5, 0.2, 0.0, 0.0499, 0.0),
    se3_tangent(-1.0, 0.3, 0.8, 0.0, 3.0, 0.5)};

void expect_near(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected, double tolerance,
                 const char* what) {
  ASSERT_EQ(actual.rows(), expected.rows());
  ASSERT_EQ(actual.cols(), expected.cols());
  EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), tolerance) << what << "\nactual:\n"
                                                                  << actual << "\nexpected:\n"
                                                                  << expected;
}

}  // namespace

using lcv::SE2;
using lcv::SE3;

TEST(So3, ExpLogRoundTripAndJacobians) {
  const Eigen::Vector3d phis[] = {{0.2, -0.5, 0.7}, {1e-3, 2e-3, -1e-3}, {0.0, 0.0, 0.0},
                                  {1e-8, 0.0, 0.0}, {0.0, 3.1, 0.0},     {0.0099, 0.0, 0.0}};
  for (const Eigen::Vector3d& phi : phis) {
    Eigen::Matrix3d jr;
    const Eigen::Quaterniond q = lcv::so3_exp(phi, &jr);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    Eigen::Matrix3d jr_inverse;
    const Eigen::Vector3d back = lcv::so3_log(q, &jr_inverse);
    expect_near(back, phi, 1e-12, "Log(Exp(phi))");
    expect_near(jr * jr_inverse, Eigen::Matrix3d::Identity(), 1e-9, "Jr Jr^-1");
    // Rodrigues against Eigen's AngleAxis.
    if (phi.norm() > 0.0) {
      const Eigen::Quaterniond reference(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
      EXPECT_NEAR(std::abs(q.dot(reference)), 1.0, 1e-14);
    }
    // Jr numerically: Log(Exp(phi)^-1 Exp(phi + d)) / d.
    Eigen::Matrix3d numeric;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d delta = Eigen::Vector3d::Zero();
      delta(k) = kStep;
      const Eigen::Vector3d forward = lcv::so3_log(q.conjugate() * lcv::so3_exp(phi + delta));
      const Eigen::Vector3d backward = lcv::so3_log(q.conjugate() * lcv::so3_exp(phi - delta));
      numeric.col(k) = (forward - backward) / (2.0 * kStep);
    }
    expect_near(jr, numeric, kJacobianTolerance, "SO3 Jr");
  }
}

TEST(Se2, NormalizeAngle) {
  EXPECT_DOUBLE_EQ(SE2::normalize_angle(0.5), 0.5);
  EXPECT_NEAR(SE2::normalize_angle(2.0 * kPi + 0.5), 0.5, 1e-12);
  EXPECT_NEAR(SE2::normalize_angle(-2.0 * kPi - 0.5), -0.5, 1e-12);
  EXPECT_NEAR(SE2::normalize_angle(kPi), -kPi, 1e-12);
  EXPECT_NEAR(SE2::normalize_angle(-kPi), -kPi, 1e-12);
  EXPECT_NEAR(SE2::normalize_angle(101.0 * kPi + 0.25), -kPi + 0.25, 1e-9);
  for (double angle = -20.0; angle < 20.0; angle += 0.37) {
    const double normalized = SE2::normalize_angle(angle);
    EXPECT_GE(normalized, -kPi);
    EXPECT_LT(normalized, kPi);
    EXPECT_NEAR(std::cos(normalized), std::cos(angle), 1e-12);
    EXPECT_NEAR(std::sin(normalized), std::sin(angle), 1e-12);
  }
}

TEST(Se2, ExpLogAndGroupIdentities) {
  for (const SE2::Tangent& tau : kSe2Tangents) {
    const SE2 x = SE2::exp(tau);
    expect_near(x.log(), tau, 1e-12, "SE2 Log(Exp(tau))");
    const SE2 identity = x.compose(x.inverse());
    EXPECT_NEAR(identity.translation().norm(), 0.0, 1e-12);
    EXPECT_NEAR(identity.angle(), 0.0, 1e-12);
    const SE2 y = SE2::exp(se2_tangent(0.7, -0.2, 0.4));
    const SE2 between = x.between(y);
    const SE2 expected = x.inverse() * y;
    expect_near(between.translation(), expected.translation(), 1e-12, "between translation");
    EXPECT_NEAR(between.angle(), expected.angle(), 1e-12);
    // Adjoint: X Exp(t) X^-1 = Exp(Ad(X) t).
    const SE2::Tangent small = se2_tangent(0.1, -0.2, 0.3);
    const SE2 conjugated = x * SE2::exp(small) * x.inverse();
    expect_near(conjugated.log(), x.adjoint() * small, 1e-12, "SE2 adjoint");
  }
  // Point action.
  const SE2 pose(1.0, 2.0, kPi / 2.0);
  const Eigen::Vector2d moved = pose * Eigen::Vector2d(1.0, 0.0);
  EXPECT_NEAR(moved.x(), 1.0, 1e-15);
  EXPECT_NEAR(moved.y(), 3.0, 1e-15);
}

TEST(Se2, JacobiansMatchNumericDifferentiation) {
  const SE2 other = SE2::exp(se2_tangent(-0.3, 0.8, -1.1));
  for (const SE2::Tangent& tau : kSe2Tangents) {
    const SE2 x = SE2::exp(tau);
    SE2::Jacobian analytic;
    static_cast<void>(SE2::exp(tau, &analytic));
    expect_near(
        analytic,
        numeric_tangent_jacobian<SE2>(tau, [](const SE2::Tangent& t) { return SE2::exp(t); }),
        kJacobianTolerance, "SE2 exp");
    static_cast<void>(x.log(&analytic));
    expect_near(analytic, numeric_log_jacobian(x), kJacobianTolerance, "SE2 log");
    static_cast<void>(x.inverse(&analytic));
    expect_near(analytic, numeric_jacobian(x, [](const SE2& a) { return a.inverse(); }),
                kJacobianTolerance, "SE2 inverse");
    SE2::Jacobian jacobian_other;
    static_cast<void>(x.compose(other, &analytic, &jacobian_other));
    expect_near(analytic, numeric_jacobian(x, [&](const SE2& a) { return a.compose(other); }),
                kJacobianTolerance, "SE2 compose (this)");
    expect_near(jacobian_other, numeric_jacobian(other, [&](const SE2& b) { return x.compose(b); }),
                kJacobianTolerance, "SE2 compose (other)");
    static_cast<void>(x.between(other, &analytic, &jacobian_other));
    expect_near(analytic, numeric_jacobian(x, [&](const SE2& a) { return a.between(other); }),
                kJacobianTolerance, "SE2 between (this)");
    expect_near(jacobian_other, numeric_jacobian(other, [&](const SE2& b) { return x.between(b); }),
                kJacobianTolerance, "SE2 between (other)");
  }
}

TEST(Se3, ExpLogAndGroupIdentities) {
  for (const SE3::Tangent& tau : kSe3Tangents) {
    const SE3 x = SE3::exp(tau);
    EXPECT_NEAR(x.rotation().norm(), 1.0, 1e-15);
    expect_near(x.log(), tau, 1e-10, "SE3 Log(Exp(tau))");
    const SE3 identity = x.compose(x.inverse());
    EXPECT_NEAR(identity.translation().norm(), 0.0, 1e-12);
    EXPECT_NEAR(lcv::so3_log(identity.rotation()).norm(), 0.0, 1e-12);
    const SE3 y = SE3::exp(se3_tangent(0.7, -0.2, 0.4, 0.3, 0.1, -0.2));
    const SE3 between = x.between(y);
    const SE3 expected = x.inverse() * y;
    expect_near(between.translation(), expected.translation(), 1e-12, "between translation");
    EXPECT_NEAR(std::abs(between.rotation().dot(expected.rotation())), 1.0, 1e-14);
    const SE3::Tangent small = se3_tangent(0.1, -0.2, 0.3, 0.05, -0.1, 0.2);
    const SE3 conjugated = x * SE3::exp(small) * x.inverse();
    expect_near(conjugated.log(), x.adjoint() * small, 1e-12, "SE3 adjoint");
  }
  // SE3 exp of a pure translation is a translation; of a pure rotation a rotation about the origin.
  const SE3 translation = SE3::exp(se3_tangent(1.0, 2.0, 3.0, 0.0, 0.0, 0.0));
  expect_near(translation.translation(), Eigen::Vector3d(1.0, 2.0, 3.0), 1e-15, "translation");
  const SE3 pose(Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2.0, Eigen::Vector3d::UnitZ())),
                 Eigen::Vector3d(1.0, 0.0, 0.0));
  expect_near(pose * Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(1.0, 1.0, 0.0), 1e-15,
              "SE3 action");
}

TEST(Se3, JacobiansMatchNumericDifferentiation) {
  const SE3 other = SE3::exp(se3_tangent(-0.3, 0.8, 0.2, -1.1, 0.4, 0.3));
  for (const SE3::Tangent& tau : kSe3Tangents) {
    const SE3 x = SE3::exp(tau);
    SE3::Jacobian analytic;
    static_cast<void>(SE3::exp(tau, &analytic));
    expect_near(
        analytic,
        numeric_tangent_jacobian<SE3>(tau, [](const SE3::Tangent& t) { return SE3::exp(t); }),
        kJacobianTolerance, "SE3 exp");
    static_cast<void>(x.log(&analytic));
    expect_near(analytic, numeric_log_jacobian(x), kJacobianTolerance, "SE3 log");
    static_cast<void>(x.inverse(&analytic));
    expect_near(analytic, numeric_jacobian(x, [](const SE3& a) { return a.inverse(); }),
                kJacobianTolerance, "SE3 inverse");
    SE3::Jacobian jacobian_other;
    static_cast<void>(x.compose(other, &analytic, &jacobian_other));
    expect_near(analytic, numeric_jacobian(x, [&](const SE3& a) { return a.compose(other); }),
                kJacobianTolerance, "SE3 compose (this)");
    expect_near(jacobian_other, numeric_jacobian(other, [&](const SE3& b) { return x.compose(b); }),
                kJacobianTolerance, "SE3 compose (other)");
    static_cast<void>(x.between(other, &analytic, &jacobian_other));
    expect_near(analytic, numeric_jacobian(x, [&](const SE3& a) { return a.between(other); }),
                kJacobianTolerance, "SE3 between (this)");
    expect_near(jacobian_other, numeric_jacobian(other, [&](const SE3& b) { return x.between(b); }),
                kJacobianTolerance, "SE3 between (other)");
  }
}

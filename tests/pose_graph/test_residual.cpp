// g2o's edge errors (residual.hpp): definitions on hand-computed cases, analytic Jacobians against
// central differences of the solver's retraction, and the robust kernels.
#include <gtest/gtest.h>

#include <cmath>

#include "lcv/geometry/so3.hpp"
#include "lcv/pose_graph/residual.hpp"
#include "lcv/pose_graph/robust_kernel.hpp"

namespace {

namespace pg = lcv::pose_graph;
using lcv::SE2;
using lcv::SE3;

constexpr double kStep = 1e-6;
constexpr double kTolerance = 1e-6;

template <class Pose, int kRows, class Error>
Eigen::Matrix<double, kRows, Pose::kDoF> numeric(const Pose& pose, Error error) {
  Eigen::Matrix<double, kRows, Pose::kDoF> jacobian;
  for (int k = 0; k < Pose::kDoF; ++k) {
    typename Pose::Tangent delta = Pose::Tangent::Zero();
    delta(k) = kStep;
    jacobian.col(k) =
        (error(pg::retract(pose, delta)) - error(pg::retract(pose, -delta))) / (2.0 * kStep);
  }
  return jacobian;
}

SE3 se3(double x, double y, double z, double ax, double ay, double az) {
  return SE3(lcv::so3_exp(Eigen::Vector3d(ax, ay, az)), Eigen::Vector3d(x, y, z));
}

}  // namespace

TEST(Residual, Se2MatchesG2oDefinition) {
  // E = Z^-1 (X_i^-1 X_j): with X_i = (1, 2, pi/2), X_j = (1, 3, pi/2) the motion is (1, 0, 0);
  // with Z = (0.5, 0, 0.1) the error is (0.5, 0, -0.1) in Z's frame rotated by -0.1.
  const SE2 from(1.0, 2.0, M_PI / 2.0);
  const SE2 to(1.0, 3.0, M_PI / 2.0);
  const SE2 measurement(0.5, 0.0, 0.1);
  SE2::Tangent error;
  pg::relative_pose_error(from, to, measurement, &error, nullptr, nullptr);
  EXPECT_NEAR(error(0), 0.5 * std::cos(0.1), 1e-12);
  EXPECT_NEAR(error(1), -0.5 * std::sin(0.1), 1e-12);
  EXPECT_NEAR(error(2), -0.1, 1e-12);
  // The angle error is normalised across +-pi.
  pg::relative_pose_error(SE2(0, 0, 3.1), SE2(0, 0, -3.1), SE2(0, 0, 0.0), &error, nullptr,
                          nullptr);
  EXPECT_NEAR(error(2), 2.0 * M_PI - 6.2, 1e-12);
}

TEST(Residual, Se3MatchesG2oDefinition) {
  // Rotation part: vector of the error quaternion with w >= 0 (g2o toVectorMQT).
  const SE3 from = se3(0, 0, 0, 0, 0, 0);
  const SE3 to = se3(1, 0, 0, 0, 0, 0.2);
  const SE3 measurement = se3(1, 0, 0, 0, 0, 0.0);
  SE3::Tangent error;
  pg::relative_pose_error(from, to, measurement, &error, nullptr, nullptr);
  EXPECT_NEAR(error.head<3>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(error(5), std::sin(0.1), 1e-12);
  // Sign: q and -q give the same error.
  const SE3 flipped(Eigen::Quaterniond(-to.rotation().coeffs()), to.translation());
  SE3::Tangent error_flipped;
  pg::relative_pose_error(from, flipped, measurement, &error_flipped, nullptr, nullptr);
  EXPECT_NEAR((error - error_flipped).norm(), 0.0, 1e-12);
}

TEST(Residual, Se2JacobiansMatchNumericDifferentiation) {
  const SE2 cases[][3] = {{SE2(1.0, 2.0, 0.3), SE2(2.5, 1.0, -1.2), SE2(1.0, -0.5, 0.4)},
                          {SE2(-3.0, 0.5, 3.0), SE2(-2.0, 0.7, -3.0), SE2(0.9, 0.1, 0.2)},
                          {SE2(0, 0, 0), SE2(0, 0, 0), SE2(0, 0, 0)}};
  for (const auto& c : cases) {
    SE2::Tangent error;
    SE2::Jacobian j_from;
    SE2::Jacobian j_to;
    pg::relative_pose_error(c[0], c[1], c[2], &error, &j_from, &j_to);
    const auto error_of = [&](const SE2& a, const SE2& b) {
      SE2::Tangent e;
      pg::relative_pose_error(a, b, c[2], &e, nullptr, nullptr);
      return e;
    };
    EXPECT_LE((j_from - numeric<SE2, 3>(c[0], [&](const SE2& a) { return error_of(a, c[1]); }))
                  .cwiseAbs()
                  .maxCoeff(),
              kTolerance);
    EXPECT_LE((j_to - numeric<SE2, 3>(c[1], [&](const SE2& b) { return error_of(c[0], b); }))
                  .cwiseAbs()
                  .maxCoeff(),
              kTolerance);
  }
}

TEST(Residual, Se3JacobiansMatchNumericDifferentiation) {
  const SE3 cases[][3] = {
      {se3(1, 2, 3, 0.1, -0.2, 0.3), se3(2, 1, 2.5, -0.4, 0.2, 0.9),
       se3(0.5, -1, 0.3, 0.2, 0.1, 0.4)},
      {se3(0, 0, 0, 0, 0, 0), se3(0.3, 0, 0, 0, 0, 3.0), se3(0.3, 0, 0, 0, 0, -3.0)},
      {se3(0, 0, 0, 0, 0, 0), se3(0, 0, 0, 0, 0, 0), se3(0, 0, 0, 0, 0, 0)}};
  for (const auto& c : cases) {
    SE3::Tangent error;
    SE3::Jacobian j_from;
    SE3::Jacobian j_to;
    pg::relative_pose_error(c[0], c[1], c[2], &error, &j_from, &j_to);
    const auto error_of = [&](const SE3& a, const SE3& b) {
      SE3::Tangent e;
      pg::relative_pose_error(a, b, c[2], &e, nullptr, nullptr);
      return e;
    };
    EXPECT_LE((j_from - numeric<SE3, 6>(c[0], [&](const SE3& a) { return error_of(a, c[1]); }))
                  .cwiseAbs()
                  .maxCoeff(),
              kTolerance);
    EXPECT_LE((j_to - numeric<SE3, 6>(c[1], [&](const SE3& b) { return error_of(c[0], b); }))
                  .cwiseAbs()
                  .maxCoeff(),
              kTolerance);
  }
}

TEST(Residual, PositionJacobiansMatchNumericDifferentiation) {
  const SE2 from(1.0, 2.0, 0.7);
  const SE2 to(-1.0, 4.0, -2.0);
  const Eigen::Vector2d measurement(0.3, -0.2);
  Eigen::Vector2d error;
  Eigen::Matrix<double, 2, 3> j_from;
  Eigen::Matrix<double, 2, 3> j_to;
  pg::position_error(from, to, measurement, &error, &j_from, &j_to);
  EXPECT_NEAR((error - (from.inverse() * to.translation() - measurement)).norm(), 0.0, 1e-12);
  const auto error_of = [&](const SE2& a, const SE2& b) {
    Eigen::Vector2d e;
    pg::position_error(a, b, measurement, &e, nullptr, nullptr);
    return e;
  };
  EXPECT_LE((j_from - numeric<SE2, 2>(from, [&](const SE2& a) { return error_of(a, to); }))
                .cwiseAbs()
                .maxCoeff(),
            kTolerance);
  EXPECT_LE((j_to - numeric<SE2, 2>(to, [&](const SE2& b) { return error_of(from, b); }))
                .cwiseAbs()
                .maxCoeff(),
            kTolerance);
}

TEST(RobustKernel, ValuesWeightsAndDerivatives) {
  const pg::RobustKernel kernels[] = {pg::RobustKernel::kNone, pg::RobustKernel::kHuber,
                                      pg::RobustKernel::kCauchy, pg::RobustKernel::kDcs};
  for (const pg::RobustKernel kernel : kernels) {
    for (const double chi2 : {0.0, 0.3, 0.99, 1.5, 4.0, 100.0}) {
      const pg::KernelValue value = pg::evaluate_kernel(kernel, 1.0, chi2);
      EXPECT_LE(value.cost, chi2 + 1e-15) << pg::kernel_name(kernel);
      EXPECT_GT(value.weight, 0.0);
      EXPECT_LE(value.weight, 1.0);
      // The IRLS weight is the derivative of the cost (consistent M-estimator).
      if (chi2 > 0.0 && std::abs(chi2 - 1.0) > 1e-3) {
        const double h = 1e-6;
        const double derivative = (pg::evaluate_kernel(kernel, 1.0, chi2 + h).cost -
                                   pg::evaluate_kernel(kernel, 1.0, chi2 - h).cost) /
                                  (2.0 * h);
        EXPECT_NEAR(value.weight, derivative, 1e-6) << pg::kernel_name(kernel) << " " << chi2;
      }
    }
  }
  // Inside the width every kernel is the plain chi2.
  EXPECT_DOUBLE_EQ(pg::evaluate_kernel(pg::RobustKernel::kHuber, 2.0, 3.0).cost, 3.0);
  EXPECT_DOUBLE_EQ(pg::evaluate_kernel(pg::RobustKernel::kDcs, 2.0, 1.5).weight, 1.0);
  // DCS: scale = 2 phi / (phi + chi2), weight = scale^2 (Agarwal et al. eq. 15); bounded cost.
  EXPECT_NEAR(pg::evaluate_kernel(pg::RobustKernel::kDcs, 1.0, 3.0).weight, 0.25, 1e-15);
  EXPECT_LT(pg::evaluate_kernel(pg::RobustKernel::kDcs, 1.0, 1e12).cost, 3.0);
  EXPECT_NEAR(pg::evaluate_kernel(pg::RobustKernel::kCauchy, 1.0, 1.0).weight, 0.5, 1e-15);
  EXPECT_NEAR(pg::evaluate_kernel(pg::RobustKernel::kHuber, 1.0, 4.0).weight, 0.5, 1e-15);
}

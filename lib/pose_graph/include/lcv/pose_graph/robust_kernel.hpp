// Robust kernels for loop-closure edges, applied by iteratively reweighted least squares (IRLS).
//
// Contract
// - A kernel maps an edge's squared Mahalanobis error s = e^T Omega e to a cost rho(s) and an IRLS
//   weight w = rho'(s); each Gauss-Newton iteration assembles the edge with w Omega (g2o's
//   convention, without the second-order term):
//     kNone:   rho = s,                                     w = 1
//     kHuber:  rho = s if s <= d^2 else 2 d sqrt(s) - d^2,   w = min(1, d / sqrt(s))
//     kCauchy: rho = c^2 log(1 + s / c^2),                   w = 1 / (1 + s / c^2)
//     kDcs:    rho = s if s <= phi else 3 phi - 4 phi^2 / (phi + s),
//              w = scale^2 with scale = min(1, 2 phi / (phi + s))
//   kDcs is dynamic covariance scaling, Agarwal, Tipaldi, Spinello, Stachniss, Burgard, "Robust
//   map optimization using dynamic covariance scaling", ICRA 2013, eq. (15): the error is scaled
//   by `scale`, i.e. weighted by scale^2. Its rho is the M-estimator whose derivative is that
//   weight (bounded by 3 phi), so that cost and IRLS weights agree and a damped step can be judged
//   by the cost; g2o reports scale^2 s instead, which is not monotone in s. `width` is d, c or
//   phi.
// - Allocates nothing; O(1).
#pragma once

#include <cstdint>

namespace lcv::pose_graph {

enum class RobustKernel : std::uint8_t { kNone, kHuber, kCauchy, kDcs };

struct KernelValue {
  double cost = 0.0;    ///< rho(s)
  double weight = 1.0;  ///< IRLS weight w(s)
};

/// Precondition: chi2 >= 0 and width > 0.
[[nodiscard]] KernelValue evaluate_kernel(RobustKernel kernel, double width, double chi2) noexcept;

/// "none", "huber", "cauchy", "dcs".
[[nodiscard]] const char* kernel_name(RobustKernel kernel) noexcept;

}  // namespace lcv::pose_graph

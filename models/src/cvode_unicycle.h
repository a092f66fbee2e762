#pragma once
// The right-hand side CvodeIntegrator hands to CVODE, and its Jacobian, as plain functions
// (not installed; tests check the Jacobian against finite differences of the right-hand side).
//
// CVODE integrates the displacement d = q(t) - q(t_k) since the start of the sample, d(0) = 0,
// so that its tolerances apply to the motion within the sample and the accuracy does not
// depend on where the world frame's origin is (the unicycle is translation invariant):
//   d_x' = V cos(theta_k + d_theta),  d_y' = V sin(theta_k + d_theta),  d_theta' = Omega,
// which is paper eq. 11-13 for q = q(t_k) + d.

#include <cmath>

#include "kinetune/models/pose.h"

namespace kinetune::models::internal {

inline void UnicycleDisplacementRhs(double start_theta, const Twist<double>& u, const double* d,
                                    double* f) {
  const double theta = start_theta + d[2];
  f[0] = u.v * std::cos(theta);
  f[1] = u.v * std::sin(theta);
  f[2] = u.omega;
}

/// jac[i][j] = d f_i / d d_j; only the d_theta column is non-zero.
inline void UnicycleDisplacementJacobian(double start_theta, const Twist<double>& u,
                                         const double* d, double (&jac)[3][3]) {
  const double theta = start_theta + d[2];
  for (auto& row : jac) {
    for (double& entry : row) entry = 0.0;
  }
  jac[0][2] = -u.v * std::sin(theta);
  jac[1][2] = u.v * std::cos(theta);
}

}  // namespace kinetune::models::internal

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

/// The parameters of one sample's initial-value problem that the sensitivities are taken
/// with respect to (x_k and y_k enter q[k+1] = q[k] + d only through the sum).
enum StepParameter { kStartHeading = 0, kSpeed = 1, kTurnRate = 2 };
inline constexpr int kNumStepParameters = 3;

/// Right-hand side of the forward sensitivity s_p = d d / d p (CVODES' fS):
///   s_p' = (d f / d d) s_p + d f / d p,
/// with d f / d theta_k = (-V sin, V cos, 0), d f / d V = (cos, sin, 0), d f / d Omega = (0, 0, 1)
/// at theta = theta_k + d_theta.
inline void UnicycleSensitivityRhs(double start_theta, const Twist<double>& u, const double* d,
                                   int parameter, const double* s, double* sdot) {
  const double theta = start_theta + d[2];
  const double c = std::cos(theta);
  const double sn = std::sin(theta);
  // (d f / d d) s: only the d_theta column is non-zero.
  sdot[0] = -u.v * sn * s[2];
  sdot[1] = u.v * c * s[2];
  sdot[2] = 0.0;
  switch (parameter) {
    case kStartHeading:
      sdot[0] += -u.v * sn;
      sdot[1] += u.v * c;
      break;
    case kSpeed:
      sdot[0] += c;
      sdot[1] += sn;
      break;
    case kTurnRate:
      sdot[2] += 1.0;
      break;
    default:
      break;
  }
}

}  // namespace kinetune::models::internal

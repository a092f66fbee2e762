#pragma once
// The paper's discrete model (eq. 17-19, as paper-preset section 1 reads them), forward Euler:
//   x[k+1] = x[k] + V[k] cos(theta[k]) dt
//   y[k+1] = y[k] + V[k] sin(theta[k]) dt
//   theta[k+1] = theta[k] + Omega[k] dt

#include <type_traits>

#include "kinetune/models/integrator.h"
#include "kinetune/models/integrator_derivatives.h"
#include "kinetune/models/loop_step.h"

namespace kinetune::models {

/// The Euler step's derivatives (no tape: the step's point is all they need).
class EulerDerivatives final : public IntegratorDerivatives {
 public:
  int TapeSize() const override { return 0; }

  Pose<double> Forward(const StepPoint& at, bool /*with_derivatives*/,
                       double* /*tape*/) const override {
    return EulerStepOf(at.pose, at.trig.cos, at.trig.sin, at.twist, at.dt_s);
  }

  // q[k+1] = q[k] + dt (V cos, V sin, Omega): the pose's share is the identity.
  void Reverse(const StepPoint& at, const double* /*tape*/, double* pose_bar, double* trig_bar,
               double* twist_bar) const override {
    const double dt = at.dt_s;
    const double step = at.twist.v * dt;
    trig_bar[0] = pose_bar[0] * step;
    trig_bar[1] = pose_bar[1] * step;
    twist_bar[0] = dt * (pose_bar[0] * at.trig.cos + pose_bar[1] * at.trig.sin);
    twist_bar[1] = dt * pose_bar[2];
  }

  void Tangent(const StepPoint& at, const double* /*tape*/, int p, double* const* q,
               const double* v_row, const double* omega_row) const override {
    const double dt = at.dt_s;
    const double c = at.trig.cos;
    const double s = at.trig.sin;
    const double vs = at.twist.v * s;
    const double vc = at.twist.v * c;
    for (int j = 0; j < p; ++j) {
      const double dv = v_row[j];
      const double dth = q[2][j];
      q[0][j] += dt * (c * dv - vs * dth);
      q[1][j] += dt * (s * dv + vc * dth);
      q[2][j] = dth + dt * omega_row[j];
    }
  }
};

template <typename T>
class EulerIntegrator final : public Integrator<T> {
 public:
  static constexpr std::string_view kName = "euler";
  std::string_view Name() const override { return kName; }

  using Integrator<T>::Advance;
  Pose<T> Advance(const Pose<T>& q, const HeadingTrig<T>& trig, const Twist<T>& u,
                  double dt_s) const override {
    // The step's own (loop_step-inl.h), which the SIMD lanes run too.
    return EulerStepOf(q, trig.cos, trig.sin, u, dt_s);
  }

  std::optional<LaneStepper> Lanes() const override { return LaneStepper::kEuler; }

  const IntegratorDerivatives* Derivatives() const override {
    if constexpr (std::is_same_v<T, double>) {
      static const EulerDerivatives kDerivatives;
      return &kDerivatives;
    }
    return nullptr;
  }
};

}  // namespace kinetune::models

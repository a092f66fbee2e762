#pragma once
// The paper's discrete model (eq. 17-19, as paper-preset section 1 reads them), forward Euler:
//   x[k+1] = x[k] + V[k] cos(theta[k]) dt
//   y[k+1] = y[k] + V[k] sin(theta[k]) dt
//   theta[k+1] = theta[k] + Omega[k] dt

#include "kinetune/models/integrator.h"

namespace kinetune::models {

template <typename T>
class EulerIntegrator final : public Integrator<T> {
 public:
  static constexpr std::string_view kName = "euler";
  std::string_view Name() const override { return kName; }

  using Integrator<T>::Advance;
  Pose<T> Advance(const Pose<T>& q, const HeadingTrig<T>& trig, const Twist<T>& u,
                  double dt_s) const override {
    const T step = u.v * dt_s;
    return {q.x + step * trig.cos, q.y + step * trig.sin, q.theta + u.omega * dt_s};
  }
};

}  // namespace kinetune::models

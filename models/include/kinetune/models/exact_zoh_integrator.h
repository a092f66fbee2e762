#pragma once
// Exact solution of the unicycle with the twist held over the sample (a circular arc):
//   theta' = theta + Omega dt
//   x' = x + V dt cos(theta + Omega dt / 2) sinc(Omega dt / 2)
//   y' = y + V dt sin(theta + Omega dt / 2) sinc(Omega dt / 2)
// which equals the textbook x + (V / Omega)(sin theta' - sin theta) but has no 0/0 when
// Omega -> 0: sinc(0) = 1 gives the straight line x + V dt cos(theta).

#include <cmath>

#include "kinetune/models/integrator.h"

namespace kinetune::models {

/// sin(a) / a, with its Taylor series near 0 so that value and derivatives stay exact there.
template <typename T>
T Sinc(const T& a) {
  using std::abs;
  using std::sin;
  // Below 1e-4 the series' first omitted term a^6/5040 is under 1e-27: exact in double.
  if (abs(a) < 1e-4) {
    const T a2 = a * a;
    return 1.0 - a2 * (1.0 / 6.0) + a2 * a2 * (1.0 / 120.0);
  }
  return sin(a) / a;
}

template <typename T>
class ExactZohIntegrator final : public Integrator<T> {
 public:
  static constexpr std::string_view kName = "exact_zoh";
  std::string_view Name() const override { return kName; }

  Pose<T> Advance(const Pose<T>& q, const Twist<T>& u, double dt_s) const override {
    using std::cos;
    using std::sin;
    const T half_turn = u.omega * (0.5 * dt_s);
    const T chord = u.v * dt_s * Sinc(half_turn);
    const T mid_heading = q.theta + half_turn;
    return {q.x + chord * cos(mid_heading), q.y + chord * sin(mid_heading),
            q.theta + u.omega * dt_s};
  }
};

}  // namespace kinetune::models

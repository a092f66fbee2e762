#pragma once
// Exact solution of the unicycle with the twist held over the sample (a circular arc):
//   theta' = theta + Omega dt
//   x' = x + V dt cos(theta + a) sinc(a),  y' = y + V dt sin(theta + a) sinc(a),  a = Omega dt / 2
// which equals the textbook x + (V / Omega)(sin theta' - sin theta) but has no 0/0 when
// Omega -> 0: sinc(0) = 1 gives the straight line x + V dt cos(theta). cos(theta + a) and
// sin(theta + a) come from the angle-sum identities, so a step costs one sincos (of a).

#include <cmath>

#include "kinetune/models/integrator.h"

namespace kinetune::models {

/// sin(a) / a given sin(a), with its Taylor series near 0 so that value and derivatives stay
/// exact there.
template <typename T>
T Sinc(const T& a, const T& sin_a) {
  using std::abs;
  // Below 1e-4 the series' first omitted term a^6/5040 is under 1e-27: exact in double.
  if (abs(a) < 1e-4) {
    const T a2 = a * a;
    return 1.0 - a2 * (1.0 / 6.0) + a2 * a2 * (1.0 / 120.0);
  }
  return sin_a / a;
}

template <typename T>
T Sinc(const T& a) {
  using std::sin;
  return Sinc(a, T(sin(a)));
}

/// d Sinc(a) / da given sin(a) and cos(a), for the hand-written derivative passes, with a
/// series where (a cos a - sin a) / a^2 cancels.
inline double SincSlope(double a, double sin_a, double cos_a) {
  const double aa = std::abs(a);
  if (aa < 1e-4) return a * (-1.0 / 3.0) + a * a * a * (1.0 / 30.0);
  if (aa < 0.1) {
    // sinc'(a) = sum_{n>=1} (-1)^n 2n a^(2n-1) / (2n+1)!; the first omitted term, at |a| = 0.1,
    // is below 1e-18 of the sum.
    const double a2 = a * a;
    return a * (-1.0 / 3.0 +
                a2 * (1.0 / 30.0 +
                      a2 * (-1.0 / 840.0 + a2 * (1.0 / 45360.0 + a2 * (-1.0 / 3991680.0)))));
  }
  return (a * cos_a - sin_a) / (a * a);
}

template <typename T>
class ExactZohIntegrator final : public Integrator<T> {
 public:
  static constexpr std::string_view kName = "exact_zoh";
  std::string_view Name() const override { return kName; }

  using Integrator<T>::Advance;
  Pose<T> Advance(const Pose<T>& q, const HeadingTrig<T>& trig, const Twist<T>& u,
                  double dt_s) const override {
    const T half_turn = u.omega * (0.5 * dt_s);
    const HeadingTrig<T> half = TrigOf(half_turn);
    const T chord = u.v * dt_s * Sinc(half_turn, half.sin);
    const T mid_cos = trig.cos * half.cos - trig.sin * half.sin;
    const T mid_sin = trig.sin * half.cos + trig.cos * half.sin;
    return {q.x + chord * mid_cos, q.y + chord * mid_sin, q.theta + u.omega * dt_s};
  }
};

}  // namespace kinetune::models

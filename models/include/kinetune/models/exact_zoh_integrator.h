#pragma once
// Exact solution of the unicycle with the twist held over the sample (a circular arc):
//   theta' = theta + Omega dt
//   x' = x + V dt cos(theta + a) sinc(a),  y' = y + V dt sin(theta + a) sinc(a),  a = Omega dt / 2
// which equals the textbook x + (V / Omega)(sin theta' - sin theta) but has no 0/0 when
// Omega -> 0: sinc(0) = 1 gives the straight line x + V dt cos(theta). cos(theta + a) and
// sin(theta + a) come from the angle-sum identities, so a step costs one sincos (of a).

#include <cmath>
#include <type_traits>

#include "kinetune/models/integrator.h"
#include "kinetune/models/integrator_derivatives.h"
#include "kinetune/models/loop_step.h"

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

/// The step's own arc (loop_step-inl.h, which the SIMD lanes run too) on plain scalars and Jets.
template <typename T>
ArcStep<T> ArcOf(const Pose<T>& q, const HeadingTrig<T>& trig, const Twist<T>& u, double dt_s) {
  const auto half_trig = [](const T& a) { return TrigOf(a); };
  const auto sinc = [](const T& a, const T& sin_a) { return Sinc(a, sin_a); };
  return ArcStepOf(q, trig.cos, trig.sin, u, dt_s, half_trig, sinc);
}

/// The exact arc's derivatives. The tape holds cos and sin of a = Omega dt / 2, sinc(a) and
/// its slope, the chord and the mid-arc heading's cos and sin. Conventions: below |a| = 1e-4
/// the value is Sinc's series and its slope that series' derivative; above, SincSlope.
class ExactZohDerivatives final : public IntegratorDerivatives {
 public:
  int TapeSize() const override { return kFixed; }

  // ExactZohIntegrator::Advance's operations.
  Pose<double> Forward(const StepPoint& at, bool /*with_derivatives*/,
                       double* t) const override {
    const ArcStep<double> a = ArcOf(at.pose, at.trig, at.twist, at.dt_s);
    t[kHalfCos] = a.half_cos;
    t[kHalfSin] = a.half_sin;
    t[kSinc] = a.sinc;
    t[kSincSlope] = SincSlope(a.half_turn, a.half_sin, a.half_cos);
    t[kChord] = a.chord;
    t[kMidCos] = a.mid_cos;
    t[kMidSin] = a.mid_sin;
    return a.next;
  }

  // The pose's share is the identity; cos and sin of theta enter through the mid-arc heading.
  void Reverse(const StepPoint& at, const double* t, double* pose_bar, double* trig_bar,
               double* twist_bar) const override {
    const double dt = at.dt_s;
    const double c = at.trig.cos;
    const double s = at.trig.sin;
    const double chord_bar = pose_bar[0] * t[kMidCos] + pose_bar[1] * t[kMidSin];
    const double mid_cos_bar = pose_bar[0] * t[kChord];
    const double mid_sin_bar = pose_bar[1] * t[kChord];
    const double hc = t[kHalfCos];
    const double hs = t[kHalfSin];
    trig_bar[0] = mid_cos_bar * hc + mid_sin_bar * hs;
    trig_bar[1] = mid_sin_bar * hc - mid_cos_bar * hs;
    const double hc_bar = mid_cos_bar * c + mid_sin_bar * s;
    const double hs_bar = mid_sin_bar * c - mid_cos_bar * s;
    twist_bar[0] = chord_bar * dt * t[kSinc];
    const double sinc_bar = chord_bar * at.twist.v * dt;
    const double half_bar = sinc_bar * t[kSincSlope] - hc_bar * hs + hs_bar * hc;
    twist_bar[1] = half_bar * (0.5 * dt) + pose_bar[2] * dt;
  }

  void Tangent(const StepPoint& at, const double* t, int p, double* const* q,
               const double* v_row, const double* omega_row) const override {
    const double dt = at.dt_s;
    const double speed = at.twist.v;
    const double sinc = t[kSinc];
    const double sinc_slope = t[kSincSlope];
    const double chord = t[kChord];
    const double mc = t[kMidCos];
    const double ms = t[kMidSin];
    for (int j = 0; j < p; ++j) {
      const double dv = v_row[j];
      const double dw = omega_row[j];
      const double dth = q[2][j];
      const double dhalf = (0.5 * dt) * dw;
      const double dchord = dt * (sinc * dv + speed * sinc_slope * dhalf);
      const double dphi = dth + dhalf;
      q[0][j] += mc * dchord - chord * ms * dphi;
      q[1][j] += ms * dchord + chord * mc * dphi;
      q[2][j] = dth + dt * dw;
    }
  }

 private:
  enum TapeField : int { kHalfCos, kHalfSin, kSinc, kSincSlope, kChord, kMidCos, kMidSin, kFixed };
};

template <typename T>
class ExactZohIntegrator final : public Integrator<T> {
 public:
  static constexpr std::string_view kName = "exact_zoh";
  std::string_view Name() const override { return kName; }

  using Integrator<T>::Advance;
  Pose<T> Advance(const Pose<T>& q, const HeadingTrig<T>& trig, const Twist<T>& u,
                  double dt_s) const override {
    return ArcOf(q, trig, u, dt_s).next;
  }

  std::optional<LaneStepper> Lanes() const override { return LaneStepper::kExactArc; }

  const IntegratorDerivatives* Derivatives() const override {
    if constexpr (std::is_same_v<T, double>) {
      static const ExactZohDerivatives kDerivatives;
      return &kDerivatives;
    }
    return nullptr;
  }
};

}  // namespace kinetune::models

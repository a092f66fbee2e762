#pragma once
// One interface for every way of advancing the unicycle xdot = V cos(theta),
// ydot = V sin(theta), thetadot = Omega (paper eq. 11-13) over one sample with the twist held
// constant (zero-order hold).

#include <cmath>
#include <optional>
#include <string_view>

#include "kinetune/models/pose.h"

namespace kinetune::models {

/// cos and sin of a heading. The closed loop needs them for the robot-frame error anyway, and
/// handing them on saves the integrator a second sincos per step.
template <typename T>
struct HeadingTrig {
  T cos;
  T sin;
};

template <typename T>
HeadingTrig<T> TrigOf(const T& theta) {
  using std::cos;
  using std::sin;
  return {cos(theta), sin(theta)};
}

class IntegratorDerivatives;  // integrator_derivatives.h

/// The steps the batched rollout's SIMD lanes run (loop_step-inl.h: EulerStepOf, ArcStepOf),
/// which an integrator offers through Integrator::Lanes(); the kernel never asks for a name.
enum class LaneStepper { kEuler, kExactArc };

template <typename T>
class Integrator {
 public:
  virtual ~Integrator() = default;

  /// Registry name ("euler", "exact_zoh", ...).
  virtual std::string_view Name() const = 0;

  /// Pose after holding `twist` for `dt_s` seconds, starting from `pose`.
  /// Safe to call concurrently on one object.
  Pose<T> Advance(const Pose<T>& pose, const Twist<T>& twist, double dt_s) const {
    return Advance(pose, TrigOf(pose.theta), twist, dt_s);
  }

  /// The same, given trig = (cos, sin) of pose.theta.
  virtual Pose<T> Advance(const Pose<T>& pose, const HeadingTrig<T>& trig, const Twist<T>& twist,
                          double dt_s) const = 0;

  /// The exact derivatives of one sample (integrator_derivatives.h), for T = double; nullptr
  /// when the integrator has none (then a problem over it has no gradient).
  virtual const IntegratorDerivatives* Derivatives() const { return nullptr; }

  /// The step the batched rollout runs this integrator as, in SIMD lanes with its bits;
  /// nullopt when it has none (its loops in a batch then run one at a time).
  virtual std::optional<LaneStepper> Lanes() const { return std::nullopt; }
};

}  // namespace kinetune::models

#pragma once
// One interface for every way of advancing the unicycle xdot = V cos(theta),
// ydot = V sin(theta), thetadot = Omega (paper eq. 11-13) over one sample with the twist held
// constant (zero-order hold).

#include <memory>
#include <string_view>

#include "kinetune/models/pose.h"

namespace kinetune::models {

template <typename T>
class Integrator {
 public:
  virtual ~Integrator() = default;

  /// Registry name ("euler", "exact_zoh", ...).
  virtual std::string_view Name() const = 0;

  /// Pose after holding `twist` for `dt_s` seconds, starting from `pose`.
  /// Must be safe to call concurrently on one object.
  virtual Pose<T> Advance(const Pose<T>& pose, const Twist<T>& twist, double dt_s) const = 0;
};

}  // namespace kinetune::models

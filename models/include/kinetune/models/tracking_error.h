#pragma once
// Tracking error of paper eq. 21-22 (paper-preset section 3):
//   e = r - q with the heading component wrapped to (-pi, pi],
//   em = Rot(theta) e,  Rot = [[cos, sin, 0], [-sin, cos, 0], [0, 0, 1]].

#include <cmath>
#include <numbers>
#include <type_traits>

#include "kinetune/models/pose.h"

namespace kinetune::models {

/// The value of a scalar without its derivative part (automatic-differentiation types such as
/// ceres::Jet keep it in the member `a`).
template <typename T>
double ScalarPart(const T& value) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(value);
  } else {
    return value.a;
  }
}

/// Wraps an angle to (-pi, pi]. Angles already inside are returned bit for bit (no
/// atan2(sin, cos) round trip), and the shift is a constant, so derivatives pass through
/// with slope 1.
template <typename T>
T WrapAngle(const T& angle) {
  constexpr double kPi = std::numbers::pi;
  constexpr double kTwoPi = 2 * std::numbers::pi;
  const double a = ScalarPart(angle);
  if ((a > -kPi && a <= kPi) || !std::isfinite(a)) return angle;
  const double turns = std::ceil((a - kPi) / kTwoPi);
  T wrapped = angle - kTwoPi * turns;
  // Rounding in the line above may land a hair outside the interval; one turn fixes it.
  if (ScalarPart(wrapped) > kPi) wrapped -= kTwoPi;
  if (ScalarPart(wrapped) <= -kPi) wrapped += kTwoPi;
  return wrapped;
}

/// Global error e = r - q, heading wrapped (eq. 21).
template <typename T>
Pose<T> GlobalError(const Pose<double>& reference, const Pose<T>& pose) {
  return {reference.x - pose.x, reference.y - pose.y, WrapAngle(reference.theta - pose.theta)};
}

/// The global error seen from the robot (eq. 22), given cos and sin of the robot heading.
template <typename T>
Pose<T> ToRobotFrame(const Pose<T>& global_error, const T& cos_theta, const T& sin_theta) {
  return {cos_theta * global_error.x + sin_theta * global_error.y,
          cos_theta * global_error.y - sin_theta * global_error.x, global_error.theta};
}

}  // namespace kinetune::models

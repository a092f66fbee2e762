#pragma once
// Differential-drive kinematics (paper eq. 5-6 and 19, corrected by paper-preset section 1):
//   V = (VR + VL) / 2,   Omega = (VR - VL) / L,
// and the inverse VR = V + Omega L / 2, VL = V - Omega L / 2.

#include <string>

#include "kinetune/models/loop_step.h"
#include "kinetune/models/pose.h"

namespace kinetune::models {

/// Geometry of the differential-drive robot (NI mobile robot of the paper's Table 3).
struct DiffDriveParams {
  double axle_length_m = 0.36;   ///< distance between the wheels, L
  double wheel_radius_m = 0.05;  ///< Ra; only used to report wheel angular speeds

  /// Both lengths finite and > 0; otherwise names the field in `error`.
  bool IsValid(std::string* error) const;
};

template <typename T>
Twist<T> ToTwist(const WheelSpeeds<T>& wheels, const DiffDriveParams& robot) {
  return TwistOf(wheels, robot.axle_length_m);  // the step's (loop_step-inl.h), lanes' too
}

template <typename T>
WheelSpeeds<T> ToWheelSpeeds(const Twist<T>& twist, const DiffDriveParams& robot) {
  const T half_turn = twist.omega * (0.5 * robot.axle_length_m);
  return {twist.v + half_turn, twist.v - half_turn};
}

/// Wheel angular speeds (rad/s) from the wheels' linear speeds: VR / Ra, VL / Ra.
template <typename T>
WheelSpeeds<T> ToWheelAngularSpeeds(const WheelSpeeds<T>& wheels, const DiffDriveParams& robot) {
  return {wheels.right / robot.wheel_radius_m, wheels.left / robot.wheel_radius_m};
}

}  // namespace kinetune::models

#pragma once
// How the real robot differs from the loop's nominal model in one rollout, for robustness
// evaluation (kinetune robustness): wheel-speed gains, pose measurement noise and wheel-speed
// noise. At control step k the loop then computes
//   m[k] = q[k] + n_q[k]                       (the measured pose; the controller sees
//                                               e[k] = r - m[k] in the frame of m[k])
//   u~[k] = g * u[k] + n_u[k]                  (per wheel: the speed the real wheel makes from
//                                               the actuators' u[k]; g = real wheel radius /
//                                               nominal, since the controller converts its
//                                               commanded speeds with the nominal radius)
// and integrates u~[k]; the tracking error (and J) stays that of the true pose q[k]. An axle
// length off nominal is the loop's own DiffDriveParams (the controller keeps its nominal one),
// and an initial pose off the case's is the loop's initial pose: neither needs this struct.
//
// The noise sequences are spans the caller fills before the rollout (drawn from a seed), so
// the rollout stays allocation-free and a seed gives the same bits whatever the thread count.
// Empty spans and unit gains: the perturbed rollout computes the nominal one, bit for bit.

#include <array>
#include <cmath>
#include <span>
#include <string>

#include "kinetune/models/loop_step.h"
#include "kinetune/models/pose.h"

namespace kinetune::models {

struct LoopPerturbation {
  /// Real wheel speed per unit of applied speed, right then left (1: the nominal wheel).
  std::array<double, 2> wheel_speed_gain{1.0, 1.0};
  /// Empty, or 3 numbers per control step: (x, y, theta) added to the measured pose.
  std::span<const double> pose_noise;
  /// Empty, or 2 numbers per control step: (right, left) m/s added to the wheel speeds.
  std::span<const double> wheel_speed_noise;

  /// Spans empty or sized for `horizon` steps, gains finite; otherwise says why in `error`.
  bool IsValid(int horizon, std::string* error) const {
    const auto sized = [horizon](std::span<const double> s, int per_step) {
      return s.empty() || s.size() == static_cast<std::size_t>(per_step) * horizon;
    };
    std::string why;
    if (!sized(pose_noise, 3)) why = "pose_noise must be empty or hold 3 numbers per step";
    if (!sized(wheel_speed_noise, 2)) {
      why = "wheel_speed_noise must be empty or hold 2 numbers per step";
    }
    for (double g : wheel_speed_gain) {
      if (!(g > 0) || !std::isfinite(g)) why = "wheel_speed_gain must be finite and > 0";
    }
    if (!why.empty() && error != nullptr) *error = "LoopPerturbation: " + why;
    return why.empty();
  }
};

/// m[k] = q[k] + n_q[k]: the pose measured at step k (the perturbation has pose noise).
template <typename T>
Pose<T> MeasuredPose(const LoopPerturbation& p, int k, const Pose<T>& q) {
  const double* n = p.pose_noise.data() + 3 * static_cast<std::size_t>(k);
  return {q.x + n[0], q.y + n[1], q.theta + n[2]};
}

/// u~[k] = g u[k] + n_u[k]: what the real wheels make of the actuators' u at step k.
template <typename T>
WheelSpeeds<T> RealWheelSpeeds(const LoopPerturbation& p, int k, const WheelSpeeds<T>& u) {
  // The step's own real wheels (loop_step-inl.h), which the SIMD lanes run too.
  const bool noisy = !p.wheel_speed_noise.empty();
  const double* n = noisy ? p.wheel_speed_noise.data() + 2 * static_cast<std::size_t>(k) : nullptr;
  return RealWheelsOf(u, p.wheel_speed_gain[0], p.wheel_speed_gain[1], noisy,
                      noisy ? n[0] : 0.0, noisy ? n[1] : 0.0);
}

}  // namespace kinetune::models

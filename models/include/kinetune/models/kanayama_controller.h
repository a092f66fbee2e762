#pragma once
// Kanayama's tracking law (Kanayama, Kimura, Miyazaki, Noguchi, "A stable tracking control
// method for an autonomous mobile robot", ICRA 1990), the classical baseline:
//   V = vr cos(ethm) + kx exm,   Omega = wr + vr (ky eym + kth sin(ethm)),
// with the robot-frame error em of eq. 22. Its three gains (kx, ky, kth) are its decision
// vector, so every solver can tune it exactly as it tunes the network's weights.

#include <cmath>
#include <stdexcept>

#include "kinetune/models/controller.h"
#include "kinetune/models/diff_drive.h"

namespace kinetune::models {

template <typename T>
class KanayamaController final : public Controller<T> {
 public:
  static constexpr int kNumGains = 3;

  /// Gains are searched in [0, gain_bound]; Kanayama's law is stable for all positive gains.
  explicit KanayamaController(DiffDriveParams robot, double gain_bound = 10.0)
      : robot_(robot), gain_bound_(gain_bound) {
    std::string error;
    if (!robot_.IsValid(&error)) throw std::invalid_argument(error);
    if (!(gain_bound_ > 0) || !std::isfinite(gain_bound_)) {
      throw std::invalid_argument("controller.gain_bound must be a finite number > 0");
    }
  }

  std::string_view Name() const override { return "kanayama"; }
  int NumParameters() const override { return kNumGains; }
  ParameterBox DefaultBox() const override {
    return {std::vector<double>(kNumGains, 0.0), std::vector<double>(kNumGains, gain_bound_)};
  }

  WheelSpeeds<T> Compute(std::span<const T> gains, std::span<const T> /*workspace*/,
                         const ControllerInput<T>& in) const override {
    using std::cos;
    using std::sin;
    const T& kx = gains[0];
    const T& ky = gains[1];
    const T& kth = gains[2];
    const double vr = in.reference_twist.v;
    const double wr = in.reference_twist.omega;
    const Twist<T> twist{vr * cos(in.error.theta) + kx * in.error.x,
                         wr + vr * (ky * in.error.y + kth * sin(in.error.theta))};
    return ToWheelSpeeds(twist, robot_);
  }

 private:
  const DiffDriveParams robot_;
  const double gain_bound_;
};

}  // namespace kinetune::models

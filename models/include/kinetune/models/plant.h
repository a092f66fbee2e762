#pragma once
// The robot as a physics plant in the closed loop: what replaces the kinematic model's
// "twist + integrator" when the controller runs on a simulated (or real) robot. At control step
// k the loop hands the plant the wheel speeds its software commands, u[k] (after the case's
// actuators, the robot's software limits); the plant runs its physics over [t_k, t_k+1) and
// returns
//   q[k+1]      the pose measured at the next control instant,
//   u~[k]       the wheel speeds the wheels actually made over the period, as their mean:
//               (phi[k+1] - phi[k]) Ra / dt per wheel (phi the wheel's angle, Ra the nominal
//               radius), so that the exact arc of u~[k] is the pose the wheels rolled to when
//               they neither slip nor change speed within the period,
// and what the plant measured on the way (torques, saturation, slip), for the reports.
//
// A session is the mutable state of one rollout (Drake's Context): the plant's parameters live
// elsewhere and are shared; a session is reused across rollouts by Reset, and neither Reset nor
// Step allocates. Models know nothing of any physics engine: toolbox/plant adapts MuJoCo to it.

#include <array>

#include "kinetune/models/pose.h"

namespace kinetune::models {

/// What the plant did over one control period.
struct PlantStep {
  Pose<double> pose;            ///< q[k+1], measured at t_k+1
  WheelSpeeds<double> wheels;   ///< u~[k], mean wheel speeds over the period (m/s, nominal Ra)
  /// mean motor torque over the period, right then left (N m)
  std::array<double, 2> mean_torque_nm{0.0, 0.0};
  /// share of the period's physics steps (both wheels counted) with a motor at its torque limit
  double torque_saturated_fraction = 0.0;
  /// max over the period's physics steps and both wheels of the speed of the wheel's material
  /// point at the floor contact (m/s): 0 when the wheels roll without slipping
  double max_slip_mps = 0.0;
  /// false once the physics failed (the engine's instability warning); the pose is then NaN
  bool ok = true;
};

/// One rollout's plant (see above). Not thread-safe: one session per thread. The loop calls
/// Step; its visitor reads the extras of the step it is shown from Last().
class PlantSession {
 public:
  virtual ~PlantSession() = default;
  /// The robot at rest at `start` (x, y, heading), its wheels not turning.
  void Reset(const Pose<double>& start) {
    last_ = PlantStep{};
    last_.pose = start;
    DoReset(start);
  }
  /// Physics over one control period of `dt_s` with the wheel-speed servo targets `command`.
  const PlantStep& Step(const WheelSpeeds<double>& command, double dt_s) {
    last_ = DoStep(command, dt_s);
    return last_;
  }
  /// The last step's record (after Reset: the start pose, nothing measured).
  const PlantStep& Last() const { return last_; }

 protected:
  virtual void DoReset(const Pose<double>& start) = 0;
  virtual PlantStep DoStep(const WheelSpeeds<double>& command, double dt_s) = 0;

 private:
  PlantStep last_;
};

}  // namespace kinetune::models

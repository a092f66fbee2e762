#pragma once
// The differential-drive robot as MJCF (MuJoCo's model format), generated from the case's
// geometry and a PlantConfig's dynamics. Built so that the pitfalls measured while building such
// a plant cannot happen:
//   - each wheel touches the floor through a sphere of the wheel's radius: one contact point
//     under the axle, where a cylinder touches at its two rim edges, which scrub in a turn;
//   - elliptic friction cones (pyramidal ones let a wheel sink and roll short at high friction),
//     and stiff contacts (contact_time_constant_s), so the rolling radius is the wheel's;
//   - the wheels have the gearmotor's rotor inertia (joint armature);
//   - the casters are frictionless, compliant spheres a gap above the floor: they catch a
//     pitch, they do not carry the robot's weight;
//   - the servos are integrated implicitly (a 1 ms servo on a 1 ms step stays stable).
// The chassis body "chassis" carries a free joint, its frame at the axle's midpoint, x forward;
// the wheels are hinge joints "right_wheel" and "left_wheel" (axis +y: a positive speed drives
// forward) with velocity actuators of the same names, ctrl in rad/s.

#include <array>
#include <string>

#include "kinetune/models/diff_drive.h"
#include "kinetune/toolbox/plant/plant_config.h"

namespace kinetune::toolbox {

/// The servo's velocity gain kv (N m s / rad) of `config` on `robot` (plant_config.h).
double ServoGain(const models::DiffDriveParams& robot, const PlantConfig& config);

/// The MJCF text of the robot. `config` must be valid and have no mjcf_file.
std::string RobotMjcf(const models::DiffDriveParams& robot, const PlantConfig& config);

/// The same robot with wheels of radii `wheel_radius_m` (right, left), a real robot's that may
/// differ from robot.wheel_radius_m, the nominal one the servo gain is tuned for; the chassis
/// rides at their mean height.
std::string RobotMjcf(const models::DiffDriveParams& robot, const PlantConfig& config,
                      const std::array<double, 2>& wheel_radius_m);

}  // namespace kinetune::toolbox

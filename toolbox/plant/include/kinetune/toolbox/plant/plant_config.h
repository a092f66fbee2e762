#pragma once
// The physics plant's parameters, as users write them: a "plant" JSON file read
// strictly (unknown keys, wrong types and impossible values are ConfigErrors naming the field
// and the rule), the presets "mujoco" (the realistic robot) and "mujoco-stiff" (the limit in
// which the plant is the exact arc), or a user's own MJCF file.
//
// The generated robot (robot_mjcf.h) takes its geometry (axle length, wheel radius) from the
// case and its dynamics from here. Defaults: the paper's robot as built, 4.6 kg chassis with its
// centre of mass near the floor, 0.2 kg wheels with a gearmotor's rotor inertia, velocity servos
// with a 50 ms time constant limited to 1 N m, tyre friction 1, 1 ms physics step. Some values
// that make a plant wrong are refused by construction (see the rules): a wheel with no rotor
// inertia (it spins up in one physics step and kicks the robot off the floor), casters at floor
// height (they carry the load and the wheels lose traction).

#include <array>
#include <string>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

struct PlantConfig {
  double physics_step_s = 0.001;
  double chassis_mass_kg = 4.6;
  /// principal moments about the centre of mass: roll (x, forward), pitch (y), yaw (z)
  std::array<double, 3> chassis_inertia_kgm2{0.038, 0.065, 0.096};
  /// centre of mass above the floor; below the axle (< wheel radius) it hangs like a pendulum
  double com_height_m = 0.02;
  double com_forward_m = 0.0;  ///< ahead of the axle (the casters catch a pitch)
  double wheel_mass_kg = 0.2;
  double wheel_inertia_kgm2 = 0.00025;  ///< about the wheel's spin axis (a disc: m R^2 / 2)
  double wheel_armature_kgm2 = 0.0005;  ///< gearmotor rotor inertia seen at the wheel; > 0
  /// the servo's first-order time constant with the robot's share of mass on the wheel:
  /// gain kv = (I + armature + (m_total / 2) R^2) / time_constant. 0: use servo_gain_nms.
  double servo_time_constant_s = 0.05;
  double servo_gain_nms = 0.0;  ///< kv (N m s / rad) directly, when servo_time_constant_s = 0
  double torque_limit_nm = 1.0;
  double tyre_friction = 1.0;   ///< tyre-floor coefficient (elliptic cone)
  int caster_count = 2;         ///< 0, 1 (front) or 2 (front and back); frictionless spheres
  double caster_offset_m = 0.15;  ///< from the axle, along the robot's x
  double caster_gap_m = 0.0005;   ///< above the floor at rest; > 0 so the wheels carry the load
  /// time constant of the contacts' soft constraint (MuJoCo solref); >= 2 physics steps
  double contact_time_constant_s = 0.002;

  /// The user's own MJCF instead of the generated robot: a chassis body with a free joint and
  /// two velocity actuators on hinge joints (ctrl: the wheel's angular speed, rad/s).
  std::string mjcf_file;
  std::string right_actuator = "right_wheel";
  std::string left_actuator = "left_wheel";
  std::string chassis_body = "chassis";

  /// Name for reports: the preset or file it came from.
  std::string name = "mujoco";

  /// Every value possible, else false with "PlantConfig::field = value; must be rule".
  bool IsValid(std::string* error) const;
  /// The config as JSON, in the form ParsePlantConfig reads (round trip exact).
  nlohmann::json ToJson() const;
};

/// The realistic robot above ("mujoco") or its stiff limit ("mujoco-stiff": 1 ms servo, torque
/// limit 100 N m, friction 10, centre of mass at floor height).
PlantConfig PresetPlant(const std::string& name);

/// A plant from JSON; "extends": "mujoco" | "mujoco-stiff" starts from a preset. `source` names
/// the input in messages, `base_dir` resolves a relative mjcf_file. Throws ConfigError.
PlantConfig ParsePlantConfig(const nlohmann::json& json, const std::string& source,
                             const std::string& base_dir = ".");

/// --plant's value: a preset name, a plant JSON file or an MJCF file (.xml, with the default
/// names). Throws ConfigError.
PlantConfig LoadPlantConfig(const std::string& preset_or_path);

}  // namespace kinetune::toolbox

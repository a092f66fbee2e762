#pragma once
// A design moved onto a user's robot and control rate without editing its config:
// `kinetune design CONFIG --robot ROBOT.json --rate HZ`. Both act on every case the design
// names (its case or cases, its training and validation suites), so that a design trains and
// is validated on the robot it will run on.

#include <string>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/design_config.h"

namespace kinetune::toolbox {

/// `robot` holds fields of a case's "robot" object (axle_length_m, wheel_radius_m,
/// max_wheel_speed_mps, max_wheel_acceleration_mps2, actuation_delay_steps,
/// servo_time_constant_s); those given replace every case's. A robot wheel-speed limit also
/// becomes the limit of a controller that has one, so that the controller never commands what
/// the wheels cannot make. `source` names the robot in messages. Throws ConfigError naming the
/// field.
DesignConfig WithRobot(const DesignConfig& design, const nlohmann::json& robot,
                       const std::string& source);

/// Every case at the control rate `hz` (dt = 1/hz): horizons given in steps keep their
/// duration (a suite's are drawn in seconds already), and so do a controller's preview and a
/// receding horizon's steps (at least 1 each). Throws ConfigError unless 0 < hz <= 1000.
DesignConfig WithControlRate(const DesignConfig& design, double hz);

}  // namespace kinetune::toolbox

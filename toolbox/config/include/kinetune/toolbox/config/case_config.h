#pragma once
// A tracking case as users write it: robot, sampling, reference path, initial pose, horizon,
// controller structure and objective options. Read from JSON (strictly: unknown keys, wrong
// types and impossible values are errors naming the field) or taken from a built-in preset.

#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/models/closed_loop.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/receding_horizon.h"
#include "kinetune/models/reference_series.h"
#include "kinetune/toolbox/config/controllers/controller_kinds.h"
#include "kinetune/toolbox/config/trajectory_config.h"
#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

struct ControllerConfig {
  /// The controller's kind and its own fields (controllers/controller_kinds.h); the paper's
  /// network by default.
  ControllerKind kind{};
  /// "receding_horizon": an optimiser over the next commands, started from the controller's
  /// (receding_horizon.h); off by default. A design trains the controller without it.
  models::RecedingHorizonParams receding_horizon{};

  /// The kind's name, as "type" gives it: "mlp", "linear", "kanayama", ...
  std::string_view type() const { return NameOf(kind); }
  /// The fields of kind K; std::bad_variant_access when the controller is of another kind.
  template <typename K>
  K& Get() {
    return std::get<K>(kind);
  }
  template <typename K>
  const K& Get() const {
    return std::get<K>(kind);
  }
  /// The saturation of the controller's outputs (m/s); 0: none.
  double WheelSpeedLimit() const {
    return std::visit([](const auto& k) { return k.WheelSpeedLimit(); }, kind);
  }
  /// Samples beyond the chased one the controller reads; 0 when it reads no preview.
  int PreviewSteps() const {
    return std::visit([](const auto& k) { return k.PreviewSteps(); }, kind);
  }
};

/// What the objective adds to J (eq. 38), each a mean over the horizon like J, so that a
/// weight compares with J directly:
///   objective = J + control_effort_weight * 1/(2N) sum_k (VR[k]^2 + VL[k]^2)
///                 + wheel_rate_weight * 1/(2N) sum_k ((VR[k] - VR[k-1])^2 + (VL[k] - VL[k-1])^2)
/// over the wheel speeds the robot applies (after its actuators), with (VR, VL)[-1] = 0: the
/// robot starts at rest. Zero weights (the preset): the objective is J, bit for bit.
struct ObjectiveTerms {
  double control_effort_weight = 0.0;  ///< on the mean of the squared wheel speeds (m/s)^2
  double wheel_rate_weight = 0.0;      ///< on the mean of the squared step changes (m/s)^2

  bool Any() const { return control_effort_weight != 0.0 || wheel_rate_weight != 0.0; }
};

struct CaseConfig {
  std::string name = "paper-circle";
  models::DiffDriveParams robot;
  models::ActuatorParams actuators;  ///< the robot's wheel-speed and acceleration limits, delay
  models::LoopTiming timing;
  std::string integrator = "euler";
  TrajectoryConfig trajectory;
  models::Pose<double> initial_pose{1.1, -0.5, 1.5707963267948966};
  ControllerConfig controller;
  models::HeadingMode heading = models::HeadingMode::kAnalytic;
  ObjectiveTerms objective_terms;

  /// The config as JSON, in the form ParseCaseConfig reads (round trip exact).
  nlohmann::json ToJson() const;
};

/// Names of the built-in cases: "paper-circle", "paper-lemniscate".
std::vector<std::string> PresetCaseNames();
/// A built-in case; ConfigError listing the valid names otherwise.
CaseConfig PresetCase(const std::string& name);

/// Reads a case from JSON. An optional "extends": "<preset>" key starts from that preset and
/// overrides the fields given. `source` names the input in messages; `base_dir` resolves
/// relative CSV paths. Throws ConfigError.
CaseConfig ParseCaseConfig(const nlohmann::json& json, const std::string& source,
                           const std::string& base_dir = ".");

/// A preset name or the path of a JSON case file. Throws ConfigError.
CaseConfig LoadCaseConfig(const std::string& name_or_path);

}  // namespace kinetune::toolbox

namespace kinetune::toolbox {

/// A case as a config field names it: a preset name, the path of a case file (relative to
/// `base_dir`) or a case object. `field` is the field path for messages. Throws ConfigError.
CaseConfig ResolveCaseValue(const nlohmann::json& value, const std::string& source,
                            const std::string& field, const std::string& base_dir);

}  // namespace kinetune::toolbox

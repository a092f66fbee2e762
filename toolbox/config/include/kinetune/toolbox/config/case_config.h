#pragma once
// A tracking case as users write it: robot, sampling, reference path, initial pose, horizon,
// controller structure and objective options. Read from JSON (strictly: unknown keys, wrong
// types and impossible values are errors naming the field) or taken from a built-in preset.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/models/circle_trajectory.h"
#include "kinetune/models/closed_loop.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/lemniscate_trajectory.h"
#include "kinetune/models/linear_controller.h"
#include "kinetune/models/mlp_structure.h"
#include "kinetune/models/reference_series.h"
#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

struct TrajectoryConfig {
  std::string type = "circle";  ///< "circle", "lemniscate" or "csv"
  models::CircleParams circle;
  models::LemniscateParams lemniscate;
  std::string csv_file;  ///< for "csv"; relative paths are relative to the config file
};

struct ControllerConfig {
  std::string type = "mlp";  ///< "mlp", "linear" or "kanayama"
  models::MlpStructure mlp;
  models::LinearStructure linear;
  double gain_bound = 10.0;  ///< Kanayama: gains searched in [0, gain_bound]
};

struct CaseConfig {
  std::string name = "paper-circle";
  models::DiffDriveParams robot;
  models::LoopTiming timing;
  std::string integrator = "euler";
  TrajectoryConfig trajectory;
  models::Pose<double> initial_pose{1.1, -0.5, 1.5707963267948966};
  ControllerConfig controller;
  models::HeadingMode heading = models::HeadingMode::kAnalytic;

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

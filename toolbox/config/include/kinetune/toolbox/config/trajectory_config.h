#pragma once
// The reference path of a case as users write it ("trajectory": {...} in a case config):
// a circle, a lemniscate, a twist profile (a path given by its feedforward speed and turn
// rate over time) or a CSV file of samples.

#include <string>

#include <nlohmann/json.hpp>

#include "kinetune/models/circle_trajectory.h"
#include "kinetune/models/lemniscate_trajectory.h"
#include "kinetune/models/twist_profile_trajectory.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

struct TrajectoryConfig {
  std::string type = "circle";  ///< "circle", "lemniscate", "twist_profile" or "csv"
  models::CircleParams circle;
  models::LemniscateParams lemniscate;
  models::TwistProfileParams twist_profile;
  std::string csv_file;  ///< for "csv"; relative paths are relative to the config file

  /// The fields of `type` only, in the form ReadTrajectoryConfig reads (round trip exact).
  nlohmann::json ToJson() const;
};

/// Reads "trajectory": {...} over `t` (a changed "type" starts from that type's defaults).
/// `base_dir` resolves a relative CSV path. Throws ConfigError naming the field.
void ReadTrajectoryConfig(JsonReader in, TrajectoryConfig& t, const std::string& source,
                          const std::string& base_dir);

}  // namespace kinetune::toolbox

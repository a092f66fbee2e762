#pragma once
// `kinetune evaluate|simulate ... --plant mujoco|mujoco-stiff|FILE.json|FILE.xml`: the loaded
// cases' closed loops run on the MuJoCo physics plant (toolbox/plant) instead of their model.
// Without MuJoCo in the build, --plant is a bad-input error.

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/models/closed_loop.h"
#include "kinetune/toolbox/config/design_config.h"

namespace kinetune::cli {

struct PlantRun {
  std::string plant;  ///< --plant's value
  std::vector<toolbox::WeightedCase> cases;
  std::vector<std::shared_ptr<const models::ClosedLoop<double>>> loops;
  std::vector<double> weights;
};

/// Builds every case's plant before any rollout (bad input first, exit 2) and returns
/// evaluate's JSON fields of the plant: J, objective, finite, the side metrics and the plant's
/// own (torque saturation, slip) for one case, or per case. Throws ConfigError.
nlohmann::json EvaluateOnPlant(const PlantRun& run);

/// simulate's CSV on the plant (one case). Throws ConfigError.
std::string SimulateOnPlantCsv(const PlantRun& run);

}  // namespace kinetune::cli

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
#include "kinetune/toolbox/design/design.h"
#include "kinetune/toolbox/robustness/robustness_evaluation.h"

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

/// `design --plant`'s judge of the designed controller: every case's plant (training, then
/// validation cases) built now (a bad plant is bad input before the design runs), each case's
/// rollout on it after the run.
std::unique_ptr<toolbox::DesignPlant> MakeDesignPlant(
    const std::string& plant, const std::vector<toolbox::WeightedCase>& cases,
    const std::vector<toolbox::CaseConfig>& validation_cases);

/// `robustness --plant`'s plant: `plant` loaded, each case's nominal plant built now (bad
/// input before any run), and each sample's plant generated from the config with the
/// sample's axle, wheel radii and the plant's own parameters off by `spreads`. ConfigError
/// when a spread would take a parameter out of its range (at either end) or the plant is bad.
std::unique_ptr<toolbox::RobustnessPlant> MakeRobustnessPlant(
    const std::string& plant, const std::vector<toolbox::CaseConfig>& cases,
    const toolbox::PlantSpreads& spreads);

}  // namespace kinetune::cli

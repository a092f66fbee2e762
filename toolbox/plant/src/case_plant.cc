#include "kinetune/toolbox/plant/case_plant.h"

namespace kinetune::toolbox {

MujocoPlant MakeCasePlant(const CaseConfig& config, const PlantConfig& plant) {
  MujocoPlant made(config.robot, plant);
  try {
    made.StepsPerPeriod(config.timing.dt_s);
  } catch (const ConfigError& e) {
    throw ConfigError("case '" + config.name + "' on " + e.what());
  }
  return made;
}

}  // namespace kinetune::toolbox

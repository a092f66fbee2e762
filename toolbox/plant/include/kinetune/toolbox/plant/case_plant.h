#pragma once
// A case's robot as a physics plant: the case gives the geometry (axle length, wheel radius)
// and the control period, the PlantConfig the dynamics. The case's loop is unchanged
// (loop_builder.h's BuildClosedLoop): its reference, controller, receding horizon and actuators
// (the robot's software limits, before the servos) all run on the plant.

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/plant/mujoco_plant.h"
#include "kinetune/toolbox/plant/plant_config.h"

namespace kinetune::toolbox {

/// The plant of case `config`. Throws ConfigError naming the case when its control period is not
/// a whole number of physics steps, or when the plant itself is wrong (mujoco_plant.h).
MujocoPlant MakeCasePlant(const CaseConfig& config, const PlantConfig& plant);

}  // namespace kinetune::toolbox

#pragma once
// A case's robot as a physics plant: the case gives the geometry (axle length, wheel radius)
// and the control period, the PlantConfig the dynamics. The case's loop is unchanged
// (loop_builder.h's BuildClosedLoop): its reference, controller, receding horizon and actuators
// (the robot's software limits, before the servos) all run on the plant.

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/plant/mujoco_plant.h"
#include "kinetune/toolbox/plant/plant_config.h"

namespace kinetune::toolbox {

/// How far the plant's wheel radii and axle length may be from the case's robot when the
/// case's controller runs under a receding horizon (relative): the horizon predicts with the
/// case's robot, so on a plant of another geometry it plans for a robot that is not there.
inline constexpr double kHorizonGeometryTolerance = 1e-3;

/// The plant of case `config`. Throws ConfigError naming the case when its control period is not
/// a whole number of physics steps, when the case has a receding horizon and the plant's
/// geometry (MujocoPlant::geometry, read from the MJCF) is not the case's robot's to within
/// kHorizonGeometryTolerance, or when the plant itself is wrong (mujoco_plant.h).
MujocoPlant MakeCasePlant(const CaseConfig& config, const PlantConfig& plant);

/// The plant of a real robot off case `config`'s (robustness: the sample's axle and wheel radii,
/// mujoco_plant.h), checked as above except for the geometry: a perturbed robot is what the
/// horizon is meant to meet.
MujocoPlant MakeCasePlant(const CaseConfig& config, const PlantConfig& plant,
                          const PlantGeometry& real);

}  // namespace kinetune::toolbox

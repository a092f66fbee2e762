#include "kinetune/toolbox/plant/case_plant.h"

#include <cmath>
#include <cstdio>

namespace kinetune::toolbox {

namespace {

std::string Shown(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

bool Close(double plant, double model) {
  return std::abs(plant - model) <= kHorizonGeometryTolerance * model;
}

// A receding horizon predicts the robot with the case's geometry (the Euler model of its axle
// and wheel radius) from the measured pose: on a plant whose robot is another one it plans for
// a robot that is not there.
void CheckHorizonCanModel(const CaseConfig& config, const MujocoPlant& plant) {
  if (!config.controller.receding_horizon.Enabled()) return;
  const PlantGeometry& g = plant.geometry();
  const models::DiffDriveParams& robot = config.robot;
  const char* names[2] = {"right", "left"};
  for (int w = 0; w < 2; ++w) {
    if (!Close(g.wheel_radius_m[w], robot.wheel_radius_m)) {
      throw ConfigError(
          "case '" + config.name + "' on plant '" + plant.config().name + "': receding_horizon " +
          "predicts with the case's wheel_radius_m = " + Shown(robot.wheel_radius_m) +
          "; the plant's " + names[w] + " wheel has radius " + Shown(g.wheel_radius_m[w]) +
          " (must be within 0.1 %, or the case without a receding horizon)");
    }
  }
  if (!Close(g.axle_length_m, robot.axle_length_m)) {
    throw ConfigError(
        "case '" + config.name + "' on plant '" + plant.config().name + "': receding_horizon " +
        "predicts with the case's axle_length_m = " + Shown(robot.axle_length_m) +
        "; the plant's wheels are " + Shown(g.axle_length_m) + " m apart (must be within " +
        "0.1 %, or the case without a receding horizon)");
  }
}

}  // namespace

MujocoPlant MakeCasePlant(const CaseConfig& config, const PlantConfig& plant) {
  MujocoPlant made(config.robot, plant);
  try {
    made.StepsPerPeriod(config.timing.dt_s);
  } catch (const ConfigError& e) {
    throw ConfigError("case '" + config.name + "' on " + e.what());
  }
  CheckHorizonCanModel(config, made);
  return made;
}

MujocoPlant MakeCasePlant(const CaseConfig& config, const PlantConfig& plant,
                          const PlantGeometry& real) {
  MujocoPlant made(config.robot, plant, real);
  try {
    made.StepsPerPeriod(config.timing.dt_s);
  } catch (const ConfigError& e) {
    throw ConfigError("case '" + config.name + "' on " + e.what());
  }
  return made;
}

}  // namespace kinetune::toolbox

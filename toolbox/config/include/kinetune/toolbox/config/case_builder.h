#pragma once
// From a CaseConfig to the objects that run it: trajectory, reference samples, controller,
// integrator and closed loop. Templated on the scalar so that the same case can be rolled out
// with derivative-carrying scalars.

#include <memory>
#include <vector>

#include "kinetune/models/closed_loop.h"
#include "kinetune/models/integrator_registry.h"
#include "kinetune/models/kanayama_controller.h"
#include "kinetune/models/linear_controller.h"
#include "kinetune/models/mlp_controller.h"
#include "kinetune/toolbox/config/case_config.h"

namespace kinetune::toolbox {

/// The reference path of a case. Throws ConfigError (e.g. an unreadable CSV file).
std::unique_ptr<models::Trajectory> MakeTrajectory(const TrajectoryConfig& config);

/// Reference samples r[0 .. horizon + lead - 1], computed once per case.
/// Throws ConfigError when the path does not cover the horizon.
std::shared_ptr<const std::vector<models::ReferenceSample>> SampleCaseReference(
    const CaseConfig& config);

template <typename T>
std::shared_ptr<const models::Controller<T>> MakeController(const CaseConfig& config) {
  if (config.controller.type == "linear") {
    return std::make_shared<models::LinearController<T>>(config.controller.linear, config.robot);
  }
  if (config.controller.type == "kanayama") {
    return std::make_shared<models::KanayamaController<T>>(config.robot,
                                                           config.controller.gain_bound);
  }
  return std::make_shared<models::MlpController<T>>(config.controller.mlp, config.robot);
}

/// The closed loop of `config`; `reference` may be shared between loops of the same case
/// (it is computed by SampleCaseReference when null).
template <typename T>
std::shared_ptr<const models::ClosedLoop<T>> BuildClosedLoop(
    const CaseConfig& config,
    std::shared_ptr<const std::vector<models::ReferenceSample>> reference = nullptr) {
  if (!reference) reference = SampleCaseReference(config);
  return std::make_shared<models::ClosedLoop<T>>(
      config.robot, MakeController<T>(config), models::MakeIntegrator<T>(config.integrator),
      std::move(reference), config.initial_pose, config.timing, config.actuators,
      config.controller.receding_horizon);
}

}  // namespace kinetune::toolbox

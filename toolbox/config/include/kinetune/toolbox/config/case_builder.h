#pragma once
// From a CaseConfig to the objects that run it: trajectory, reference samples and controller
// (loop_builder.h assembles them into a closed loop). Templated on the scalar so that the same
// case can be rolled out with derivative-carrying scalars.

#include <memory>
#include <variant>
#include <vector>

#include "kinetune/models/controller.h"
#include "kinetune/models/reference_series.h"
#include "kinetune/models/trajectory.h"
#include "kinetune/toolbox/config/case_config.h"

namespace kinetune::toolbox {

/// The reference path of a case. Throws ConfigError (e.g. an unreadable CSV file).
std::unique_ptr<models::Trajectory> MakeTrajectory(const TrajectoryConfig& config);

/// Reference samples r[0 .. horizon + lead - 1], computed once per case.
/// Throws ConfigError when the path does not cover the horizon.
std::shared_ptr<const std::vector<models::ReferenceSample>> SampleCaseReference(
    const CaseConfig& config);

/// The controller of the case's kind, built for the case's robot.
template <typename T>
std::shared_ptr<const models::Controller<T>> MakeController(const CaseConfig& config) {
  return std::visit([&](const auto& kind) { return kind.template Make<T>(config.robot); },
                    config.controller.kind);
}

}  // namespace kinetune::toolbox

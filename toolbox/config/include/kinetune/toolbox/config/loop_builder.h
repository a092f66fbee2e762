#pragma once
// The one place that makes a closed loop from a case. Every loop of the toolbox, its
// benchmarks, validation programs and tests is built here, so that no call site can drop a
// part of the case (the actuators, the receding horizon): what a loop runs differently from
// its case is said by name, in LoopOverrides.

#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "kinetune/models/closed_loop.h"
#include "kinetune/models/integrator_registry.h"
#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/config/case_config.h"

namespace kinetune::toolbox {

/// What one loop of a case runs differently from the case itself; every unset field is the
/// case's own.
template <typename T>
struct LoopOverrides {
  /// The real robot the loop drives (its kinematics); the controller and its receding horizon
  /// keep the case's robot, which they were designed for.
  std::optional<models::DiffDriveParams> real_robot{};
  std::optional<models::Pose<double>> initial_pose{};
  /// Another integrator than the case's registry name makes (e.g. CVODE with other options).
  std::shared_ptr<const models::Integrator<T>> integrator{};
  /// Another controller than the case's (a test's own controller kind).
  std::shared_ptr<const models::Controller<T>> controller{};
  /// The controller alone, without the case's receding horizon (a design trains it so).
  bool without_receding_horizon = false;
};

/// The shared, immutable parts of a case's loops (controller, integrator, reference samples),
/// made once; Build makes a loop of them with overrides without allocating, so that a
/// robustness run can make a loop per sample.
template <typename T>
class LoopBuilder {
 public:
  /// `reference` may be shared between builders of the same case (it is sampled when null);
  /// the integrator and controller of `shared` replace the case's in every loop (the case's
  /// are then never made). Throws ConfigError as SampleCaseReference does.
  explicit LoopBuilder(CaseConfig config,
                       std::shared_ptr<const std::vector<models::ReferenceSample>> reference =
                           nullptr,
                       const LoopOverrides<T>& shared = {})
      : config_(std::move(config)),
        controller_(shared.controller ? shared.controller : MakeController<T>(config_)),
        integrator_(shared.integrator ? shared.integrator
                                      : models::MakeIntegrator<T>(config_.integrator)),
        reference_(reference ? std::move(reference) : SampleCaseReference(config_)) {}

  const CaseConfig& config() const { return config_; }
  const std::shared_ptr<const std::vector<models::ReferenceSample>>& reference() const {
    return reference_;
  }

  /// The parts of the loop: the case's, with `overrides` applied.
  models::LoopParts<T> Parts(const LoopOverrides<T>& overrides = {}) const {
    models::LoopParts<T> parts;
    parts.robot = overrides.real_robot.value_or(config_.robot);
    parts.controller = overrides.controller ? overrides.controller : controller_;
    parts.integrator = overrides.integrator ? overrides.integrator : integrator_;
    parts.reference = reference_;
    parts.initial_pose = overrides.initial_pose.value_or(config_.initial_pose);
    parts.timing = config_.timing;
    parts.actuators = config_.actuators;
    if (!overrides.without_receding_horizon) {
      parts.receding_horizon = config_.controller.receding_horizon;
    }
    parts.design_robot = config_.robot;
    return parts;
  }

  models::ClosedLoop<T> Build(const LoopOverrides<T>& overrides = {}) const {
    return models::ClosedLoop<T>(Parts(overrides));
  }

  std::shared_ptr<const models::ClosedLoop<T>> Share(const LoopOverrides<T>& overrides = {}) const {
    return std::make_shared<const models::ClosedLoop<T>>(Parts(overrides));
  }

 private:
  CaseConfig config_;
  std::shared_ptr<const models::Controller<T>> controller_;
  std::shared_ptr<const models::Integrator<T>> integrator_;
  std::shared_ptr<const std::vector<models::ReferenceSample>> reference_;
};

/// The closed loop of `config`, with `overrides`; `reference` may be shared between loops of
/// the same case (it is computed by SampleCaseReference when null).
template <typename T>
std::shared_ptr<const models::ClosedLoop<T>> BuildClosedLoop(
    const CaseConfig& config,
    std::shared_ptr<const std::vector<models::ReferenceSample>> reference = nullptr,
    const LoopOverrides<T>& overrides = {}) {
  return LoopBuilder<T>(config, std::move(reference), overrides).Share(overrides);
}

}  // namespace kinetune::toolbox

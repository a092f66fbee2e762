#pragma once
// One perturbed copy of a case, for robust design (a suite's "perturbations",
// suite_config.h): the case run on a real robot that differs from its model. The copy's loop
// has the real robot's axle length and start, its controller keeps the case's nominal robot
// (as a designed controller does on the real robot), and the perturbation below (the real
// wheels' gains, the pose and wheel-speed noise of every step) belongs to the copy. Its
// objective is ClosedLoop::Run's perturbed rollout's (models/perturbation.h), and
// RolloutDerivatives differentiates that rollout exactly.

#include <cstdint>
#include <memory>
#include <vector>

#include "kinetune/models/closed_loop.h"
#include "kinetune/models/perturbation.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/suite_config.h"

namespace kinetune::toolbox {

/// The noise sequences a copy owns and the perturbation that reads them. Not copyable: `loop`
/// points into this object's vectors.
struct CasePerturbation {
  CasePerturbation() = default;
  CasePerturbation(const CasePerturbation&) = delete;
  CasePerturbation& operator=(const CasePerturbation&) = delete;

  std::vector<double> pose_noise;   ///< 3 numbers per step, or empty
  std::vector<double> wheel_noise;  ///< 2 numbers per step, or empty
  models::LoopPerturbation loop;    ///< wheel gains; spans over the vectors above
};

/// A perturbed copy: its loop and its perturbation.
struct PerturbedLoop {
  std::shared_ptr<const models::ClosedLoop<double>> loop;
  std::shared_ptr<const CasePerturbation> perturbation;
};

/// The seed of copy `sample` of the suite's case `case_index` (perturbations.seed, the case
/// and the sample alone).
std::uint64_t PerturbedCopySeed(const SuitePerturbations& perturbations, int case_index,
                                int sample);

/// Copy `sample` of case `case_index` of a suite: the real robot and noise drawn from
/// PerturbedCopySeed within perturbations.sizes (perturbation_sampler.h). `reference`: the
/// case's reference samples, shared by its copies (computed when null).
PerturbedLoop MakePerturbedLoop(
    const CaseConfig& config, const SuitePerturbations& perturbations, int case_index,
    int sample, std::shared_ptr<const std::vector<models::ReferenceSample>> reference = nullptr);

}  // namespace kinetune::toolbox

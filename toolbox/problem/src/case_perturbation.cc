#include "kinetune/toolbox/problem/case_perturbation.h"

#include "kinetune/solvers/random.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/perturbation_sampler.h"

namespace kinetune::toolbox {

std::uint64_t PerturbedCopySeed(const SuitePerturbations& perturbations, int case_index,
                                int sample) {
  // Mixed twice, so that neighbouring cases' copies do not share draws.
  return SampleSeed(solvers::MixSeed(perturbations.seed) ^
                        solvers::MixSeed(static_cast<std::uint64_t>(case_index)),
                    sample);
}

PerturbedLoop MakePerturbedLoop(
    const CaseConfig& config, const SuitePerturbations& perturbations, int case_index,
    int sample, std::shared_ptr<const std::vector<models::ReferenceSample>> reference) {
  const std::uint64_t seed = PerturbedCopySeed(perturbations, case_index, sample);
  const RealRobotSample real =
      DrawRealRobot(perturbations.sizes, seed, config.robot, config.initial_pose);
  const int horizon = config.timing.horizon;
  auto perturbation = std::make_shared<CasePerturbation>();
  perturbation->pose_noise.resize(3 * static_cast<std::size_t>(horizon));
  perturbation->wheel_noise.resize(2 * static_cast<std::size_t>(horizon));
  perturbation->loop = DrawNoise(perturbations.sizes, seed, horizon, real,
                                 perturbation->pose_noise, perturbation->wheel_noise);
  // Noise of size zero reads nothing: drop its buffer (the spans are then empty already).
  if (perturbation->loop.pose_noise.empty()) perturbation->pose_noise.clear();
  if (perturbation->loop.wheel_speed_noise.empty()) perturbation->wheel_noise.clear();
  PerturbedLoop out;
  // The controller is built from the case's own (nominal) robot; the kinematics are the real
  // robot's.
  out.loop = BuildClosedLoop<double>(
      config, std::move(reference),
      {.real_robot = real.robot, .initial_pose = real.initial_pose});
  out.perturbation = std::move(perturbation);
  return out;
}

}  // namespace kinetune::toolbox

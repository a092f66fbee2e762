#pragma once
// One sample of a perturbed real robot (robustness evaluation's Monte Carlo, robust design's
// perturbed cases): the real robot (axle length, wheel radii), its start and its noise
// sequences, drawn from a seed and the sample index alone. Sample i of a robustness evaluation
// is therefore the same real robot on every path, whatever the thread that runs it. Three
// independent streams (robot, pose noise, wheel noise) keep one kind of perturbation unchanged
// when another's size is changed or set to zero.

#include <array>
#include <cstdint>
#include <span>

#include "kinetune/models/diff_drive.h"
#include "kinetune/models/perturbation.h"
#include "kinetune/models/pose.h"
#include "kinetune/solvers/random.h"
#include "kinetune/toolbox/config/perturbation_sizes.h"

namespace kinetune::toolbox {

/// A standard normal deviate pair by Box-Muller on solvers::Uniform01: portable bits for a
/// given engine state (std::normal_distribution is not specified bit for bit).
void StandardNormalPair(solvers::Rng& rng, double* z0, double* z1);

/// Fills `out` with independent N(0, sigma^2) deviates, in order.
void FillNormal(solvers::Rng& rng, double sigma, std::span<double> out);

/// The seed of sample `index` of an evaluation seeded `seed`.
std::uint64_t SampleSeed(std::uint64_t seed, int index);

/// The real robot and start of one sample, for a case with nominal `robot` and `start`.
struct RealRobotSample {
  models::DiffDriveParams robot;          ///< what the kinematics use
  models::Pose<double> initial_pose;      ///< where the real robot starts
  std::array<double, 2> wheel_speed_gain; ///< real / nominal wheel radius, right and left
};

RealRobotSample DrawRealRobot(const PerturbationSizes& sizes, std::uint64_t sample_seed,
                              const models::DiffDriveParams& robot,
                              const models::Pose<double>& start);

/// Four unit draws U[-1, 1] of sample `sample_seed` for a physics plant's own parameters
/// (chassis mass, tyre friction, servo time constant, torque limit; robustness_options.h's
/// PlantSpreads scale them), from a fourth stream: the robot, its start and its noise are the
/// same samples on the plant as on the model.
std::array<double, 4> DrawPlantUnits(std::uint64_t sample_seed);

/// Fills the noise buffers (3 and 2 numbers per step for `horizon` steps; they must hold
/// that many) and returns the perturbation that reads them: empty spans where sigma is 0.
/// Allocates nothing.
models::LoopPerturbation DrawNoise(const PerturbationSizes& sizes, std::uint64_t sample_seed,
                                   int horizon, const RealRobotSample& real,
                                   std::span<double> pose_noise,
                                   std::span<double> wheel_noise);

}  // namespace kinetune::toolbox

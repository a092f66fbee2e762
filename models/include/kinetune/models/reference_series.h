#pragma once
// The reference sampled once per problem at t_k = k dt, so that a rollout never
// re-evaluates trigonometric path formulas.

#include <string>
#include <vector>

#include "kinetune/models/trajectory.h"

namespace kinetune::models {

/// How the reference heading is obtained (paper-preset section 2). kAnalytic uses the path's
/// own heading; the finite-difference modes use atan2 of the position difference between the
/// path at t and t -/+ dt, as the paper's half-angle formula does.
enum class HeadingMode { kAnalytic, kFdBackward, kFdForward, kFdCentral };

/// "analytic", "fd_backward", "fd_forward", "fd_central".
std::string ToString(HeadingMode mode);
/// Inverse of ToString; std::invalid_argument listing the valid names.
HeadingMode HeadingModeFromString(const std::string& name);

/// Samples k = 0..count-1 of `trajectory` at t_k = k dt_s. Throws std::invalid_argument when
/// the trajectory does not cover the times needed.
std::vector<ReferenceSample> SampleReference(const Trajectory& trajectory, double dt_s, int count,
                                             HeadingMode heading = HeadingMode::kAnalytic);

}  // namespace kinetune::models

#pragma once
// Monte Carlo robustness of a designed controller: every path (case) is run `samples` times
// on a real robot that differs from the design's model (robustness_options.h,
// perturbation_sampler.h). The controller keeps the case's nominal robot (its twist-to-wheel
// conversion, its limits); the kinematics use the sample's. Runs go to threads in blocks, in
// any order, and a block's runs go side by side in SIMD lanes (models/batch_rollout.h, each
// lane with the bits of its run alone), but every run depends on (path, sample index, seed)
// alone and lands in its own slot: the numbers are the same bits whatever the thread count
// and the machine's vector width.

#include <iosfwd>
#include <string>
#include <vector>

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/robustness/robustness_options.h"
#include "kinetune/toolbox/robustness/robustness_statistics.h"

namespace kinetune::toolbox {

struct PathRobustness {
  CaseConfig config;
  double nominal_J = 0;          ///< the case itself, unperturbed (as `evaluate` reports it)
  RunOutcome nominal;            ///< the unperturbed run's outcome (does it keep the tube?)
  std::vector<RunOutcome> runs;  ///< one per sample, in sample order
  RunStatistics stats;
};

struct RobustnessResult {
  RobustnessOptions options;
  std::vector<PathRobustness> paths;
  RunStatistics overall;  ///< over every run of every path
  double wall_time_s = 0;
};

/// Runs the evaluation of `weights` on `cases` (all of the same controller structure).
/// `progress`: a line on it now and then (null: quiet). ConfigError for bad options or weights
/// that do not fit a case's controller.
RobustnessResult EvaluateRobustness(const std::vector<CaseConfig>& cases,
                                    const std::vector<double>& weights,
                                    const RobustnessOptions& options,
                                    std::ostream* progress = nullptr);

}  // namespace kinetune::toolbox

#pragma once
// How fast this machine rolls out a case's controller, one candidate at a time
// (TrackingProblem::Evaluate) and in batches (EvaluateBatch: candidates in SIMD lanes), so
// that a user can size a study (`kinetune bench`, kinetune.bench in Python). Every figure is
// the median over the rounds; each round times every configuration in turn, so that a machine
// whose speed drifts slows all of them alike.

#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/case_config.h"

namespace kinetune::toolbox {

struct RolloutSpeedOptions {
  std::vector<int> batch_sizes = {8, 16, 32};  ///< each in [1, 4096]
  int repetitions = 7;                         ///< rounds, in [1, 1000]
  double round_seconds = 0.05;  ///< wall time of one configuration's block in a round
};

/// {"case", "integrator", "horizon", "dimension", "single": {"ns_per_step"},
///  "batch": [{"size", "ns_per_step_per_candidate", "speedup"}, ...], "isa", "lanes",
///  "repetitions", "threads": 1, "hardware_threads", "version"}. Candidates are seeded points a
/// tenth of the way into the controller's box (rollouts that stay finite). Throws ConfigError
/// for options out of range.
nlohmann::json MeasureRolloutSpeed(const CaseConfig& config, const RolloutSpeedOptions& options);

}  // namespace kinetune::toolbox

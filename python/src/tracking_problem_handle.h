#pragma once
// What kinetune.TrackingProblem holds: the toolbox's TrackingProblem and the cases it was built
// from (for metrics and for handing the problem to solvers without a Python round trip).

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::python {

/// One case's rollout on a physics plant: its objective, and its metrics as `kinetune evaluate
/// --plant` reports them.
struct PlantCaseRun {
  double J = 0;
  double objective = 0;
  nlohmann::json metrics;
};

struct TrackingProblemHandle {
  std::vector<toolbox::WeightedCase> cases;
  std::shared_ptr<const toolbox::TrackingProblem> problem;
  /// With plant=...: its name, and case i's rollout on it (evaluate and metrics only; the
  /// problem above is the model's, for names, dimension and bounds).
  std::string plant;
  std::function<PlantCaseRun(std::size_t, std::span<const double>)> on_plant;

  /// ValueError naming `method` when the problem runs on a plant (it has no derivatives,
  /// residuals or batches, and a solver would optimise the model instead).
  void RequireModel(const char* method) const;
};

}  // namespace kinetune::python

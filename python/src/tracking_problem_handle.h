#pragma once
// What kinetune.TrackingProblem holds: the toolbox's TrackingProblem and the cases it was built
// from (for metrics and for handing the problem to solvers without a Python round trip).

#include <memory>
#include <vector>

#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::python {

struct TrackingProblemHandle {
  std::vector<toolbox::WeightedCase> cases;
  std::shared_ptr<const toolbox::TrackingProblem> problem;
};

}  // namespace kinetune::python

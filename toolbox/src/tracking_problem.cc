#include "kinetune/toolbox/tracking_problem.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "kinetune/toolbox/case_builder.h"
#include "kinetune/toolbox/tracking_metrics.h"

namespace kinetune::toolbox {

TrackingProblem::TrackingProblem(std::vector<TrackingCase> cases) : cases_(std::move(cases)) {
  if (cases_.empty()) throw std::invalid_argument("TrackingProblem: needs at least one case");
  dimension_ = cases_.front().loop->NumParameters();
  for (const auto& c : cases_) {
    if (!c.loop) throw std::invalid_argument("TrackingProblem: case '" + c.name + "' has no loop");
    if (c.loop->NumParameters() != dimension_) {
      throw std::invalid_argument("TrackingProblem: case '" + c.name + "' has " +
                                  std::to_string(c.loop->NumParameters()) +
                                  " controller parameters; the first case has " +
                                  std::to_string(dimension_));
    }
    if (!(c.weight > 0) || !std::isfinite(c.weight)) {
      throw std::invalid_argument("TrackingProblem: case '" + c.name +
                                  "' weight must be a finite number > 0");
    }
    total_weight_ += c.weight;
  }
}

TrackingProblem::TrackingProblem(const CaseConfig& config)
    : TrackingProblem(std::vector<TrackingCase>{
          {config.name, BuildClosedLoop<double>(config), 1.0}}) {}

std::string TrackingProblem::Name() const {
  std::string name;
  for (const auto& c : cases_) name += (name.empty() ? "" : "+") + c.name;
  return name;
}

solvers::Bounds TrackingProblem::GetBounds() const {
  const models::ParameterBox box = cases_.front().loop->controller().DefaultBox();
  return {box.lower, box.upper};
}

double TrackingProblem::Evaluate(std::span<const double> x) const {
  if (static_cast<int>(x.size()) != dimension_) {
    throw std::invalid_argument("TrackingProblem::Evaluate: x has " + std::to_string(x.size()) +
                                " entries; the problem has " + std::to_string(dimension_));
  }
  // IEEE arithmetic lets an infinite weight through a saturating sigmoid as a finite
  // output; the documented contract is simpler: any non-finite weight scores +infinity.
  for (double v : x) {
    if (!std::isfinite(v)) return std::numeric_limits<double>::infinity();
  }
  double j = 0;
  for (const auto& c : cases_) j += c.weight * TrackingCost(*c.loop, x);
  j /= total_weight_;
  // NaN weights and overflowing rollouts both end here: +inf keeps every solver's ordering
  // well defined.
  return std::isfinite(j) ? j : std::numeric_limits<double>::infinity();
}

}  // namespace kinetune::toolbox

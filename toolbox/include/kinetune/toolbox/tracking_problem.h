#pragma once
// A closed-loop rollout seen as a decision-vector problem: x is the controller's parameter
// vector, Evaluate(x) the tracking objective J (eq. 38). With several cases (paths, initial
// poses) sharing one controller, J is their weighted mean: designing over a set is how a
// controller that generalises beyond the paper's single circle is obtained.

#include <memory>
#include <string>
#include <vector>

#include "kinetune/models/closed_loop.h"
#include "kinetune/solvers/problem.h"
#include "kinetune/toolbox/case_config.h"

namespace kinetune::toolbox {

struct TrackingCase {
  std::string name;
  std::shared_ptr<const models::ClosedLoop<double>> loop;
  double weight = 1.0;
};

class TrackingProblem final : public solvers::Problem {
 public:
  /// All cases must share one controller dimension; weights finite and > 0.
  /// Throws std::invalid_argument otherwise.
  explicit TrackingProblem(std::vector<TrackingCase> cases);
  /// One case, built from its config.
  explicit TrackingProblem(const CaseConfig& config);

  std::string Name() const override;
  int Dimension() const override { return dimension_; }
  solvers::Bounds GetBounds() const override;

  /// Weighted mean of the cases' J. Thread-safe, allocation-free. A non-finite x, or a
  /// rollout that overflows, gives +infinity, never NaN. Throws std::invalid_argument when
  /// x.size() != Dimension().
  double Evaluate(std::span<const double> x) const override;

  const std::vector<TrackingCase>& cases() const { return cases_; }

 private:
  std::vector<TrackingCase> cases_;
  int dimension_ = 0;
  double total_weight_ = 0;
};

}  // namespace kinetune::toolbox

// The linear state-feedback controller (models/linear_controller.h) is tunable by every solver
// the registry knows (the native metaheuristics, their composites, Ceres, Ipopt and pagmo's
// algorithms when built): each run stays in the box, reports a best point whose J is what
// Evaluate gives, and improves on the start.

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {
namespace {

CaseConfig LinearCircle() {
  CaseConfig c = PresetCase("paper-circle");
  c.name = "linear-circle";
  c.controller.kind = LinearKind{};
  c.controller.Get<LinearKind>().inputs = {models::MlpInput::kErrorX, models::MlpInput::kErrorY,
                                models::MlpInput::kErrorTheta, models::MlpInput::kReferenceSpeed,
                                models::MlpInput::kReferenceTurnRate};
  c.controller.Get<LinearKind>().output = models::MlpOutput::kTwist;
  return c;
}

TEST(LinearControllerTuning, EverySolverImprovesOnTheStart) {
  const TrackingProblem problem(LinearCircle());
  ASSERT_TRUE(problem.HasGradient()) << problem.GradientUnsupportedReason();
  ASSERT_EQ(problem.Dimension(), 12);
  const std::vector<double> start(problem.Dimension(), 0.0);  // the robot stands still
  const double start_j = problem.Evaluate(start);
  const solvers::Bounds box = problem.GetBounds();
  int tuned = 0;
  for (const std::string& name : solvers::SolverNames()) {
    solvers::OptionMap options = {{"seed", 1.0}, {"max_evaluations", 3000.0}};
    std::string error;
    auto solver = solvers::MakeSolver(name, options, &error);
    ASSERT_NE(solver, nullptr) << name << ": " << error;
    const solvers::Summary s = solver->Minimize(problem, solvers::Start::Point(start));
    ASSERT_EQ(s.best_x.size(), start.size()) << name << ": " << s.message;
    for (int i = 0; i < problem.Dimension(); ++i) {
      EXPECT_GE(s.best_x[i], box.lower[i]) << name;
      EXPECT_LE(s.best_x[i], box.upper[i]) << name;
    }
    EXPECT_EQ(s.best_f, problem.Evaluate(s.best_x)) << name;
    EXPECT_LT(s.best_f, 0.5 * start_j) << name << ": " << s.message;
    std::cout << "[linear] " << name << ": J " << s.best_f << " from " << start_j << " in "
              << s.evaluations << " evaluations\n";
    ++tuned;
  }
  EXPECT_GE(tuned, 4);  // at least the paper's four
}

}  // namespace
}  // namespace kinetune::toolbox

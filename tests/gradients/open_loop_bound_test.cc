// The open-loop problem (toolbox/open_loop_bound.h): its J is the closed loop's for the same
// wheel speeds, its derivatives match central differences, and a short bound run is below
// what a controller reaches.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kinetune/solvers/gradient_check.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/open_loop_bound.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"

namespace kinetune::toolbox {
namespace {

TEST(OpenLoopProblem, ScoresAWheelSequenceAsTheClosedLoopDoes) {
  for (const char* preset : {"paper-circle", "paper-lemniscate"}) {
    for (const char* integrator : {"euler", "exact_zoh"}) {
      CaseConfig c = PresetCase(preset);
      c.integrator = integrator;
      // The wheel speeds a controller produces, replayed open loop, give its J.
      const auto loop = BuildClosedLoop<double>(c);
      std::vector<double> w(189);
      for (int i = 0; i < 189; ++i) w[i] = 0.1 * std::sin(0.37 * i + 0.1);
      std::vector<double> u;
      loop->Run(std::span<const double>(w), [&](const models::StepRecord<double>& s) {
        u.push_back(s.wheels.right);
        u.push_back(s.wheels.left);
      });
      const OpenLoopProblem problem(c);
      EXPECT_EQ(problem.Dimension(), 2 * c.timing.horizon);
      const double closed = TrackingCost<double>(*loop, w);
      EXPECT_NEAR(problem.Evaluate(u), closed, 1e-13 * closed) << preset << "/" << integrator;
      std::vector<double> g(u.size());
      EXPECT_EQ(problem.EvaluateWithGradient(u, g), problem.Evaluate(u));
    }
  }
}

TEST(OpenLoopProblem, DerivativesMatchCentralDifferences) {
  for (const char* preset : {"paper-circle", "paper-lemniscate"}) {
    for (const char* integrator : {"euler", "exact_zoh"}) {
      CaseConfig c = PresetCase(preset);
      c.integrator = integrator;
      const OpenLoopProblem problem(c);
      std::vector<double> u = problem.FeedforwardWheels();
      std::mt19937_64 rng(3);
      std::uniform_real_distribution<double> noise(-0.05, 0.05);
      for (double& v : u) v += noise(rng);
      const auto jac = solvers::CheckResidualJacobian(problem, u);
      const auto grad = solvers::CheckGradient(problem, u);
      EXPECT_LT(jac.relative_error, 1e-6) << preset << "/" << integrator;
      EXPECT_LT(grad.relative_error, 1e-6) << preset << "/" << integrator;
      std::cout << "[open loop] " << preset << "/" << integrator << ": jacobian "
                << jac.relative_error << ", gradient " << grad.relative_error << "\n";
    }
  }
}

TEST(OpenLoopProblem, SaturationLimitIsTheBox) {
  CaseConfig c = PresetCase("paper-circle");
  c.controller.Get<MlpKind>().wheel_speed_limit_mps = 0.3;
  const OpenLoopProblem problem(c);
  EXPECT_EQ(problem.GetBounds().upper, std::vector<double>(252, 0.3));
  CaseConfig cvode = c;
  cvode.integrator = "cvode";
  EXPECT_THROW(OpenLoopProblem{cvode}, std::invalid_argument);
}

#ifdef KINETUNE_TEST_WITH_CERES
TEST(OpenLoopBound, IsBelowWhatAControllerReaches) {
  OpenLoopBoundOptions o;
  o.starts = 2;
  o.max_iterations = 100;
  const OpenLoopBound b = ComputeOpenLoopBound(PresetCase("paper-circle"), o);
  EXPECT_EQ(b.start_J.size(), 2u);
  EXPECT_FALSE(b.bound_active);
  EXPECT_LT(b.J, 0.0063);  // the paper's controller
  EXPECT_GT(b.J, 0.0);
  std::cout << "[open loop] paper-circle bound (2 starts, 100 iterations): " << b.J << "\n";
}

// One start is a plain run, not a multi-start with stages: its J is still its one start's.
TEST(OpenLoopBound, OneStartCountsAsOneStart) {
  OpenLoopBoundOptions o;
  o.starts = 1;
  o.max_iterations = 100;
  const OpenLoopBound b = ComputeOpenLoopBound(PresetCase("paper-circle"), o);
  ASSERT_EQ(b.start_J.size(), 1u);
  EXPECT_EQ(b.start_J[0], b.J);
  EXPECT_EQ(b.starts_within_1_percent, 1);
}
#endif

}  // namespace
}  // namespace kinetune::toolbox

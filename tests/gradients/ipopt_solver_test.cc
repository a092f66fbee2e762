// The "ipopt" adapter: general constraints (and the wheel-speed limits of a paper case), an
// infeasible problem, the derivative checker, the registry.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "kinetune/solvers/ipopt_solver.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/case_builder.h"
#include "kinetune/toolbox/tracking_problem.h"
#include "least_squares_problems.h"

namespace kinetune::solvers {
namespace {

using testing::ConstrainedQuadratic;

TEST(IpoptSolver, SolvesAConstrainedQuadratic) {
  const ConstrainedQuadratic problem(5);
  const Summary s = IpoptSolver().Minimize(problem, Start::Point({-1, 2, 0.5, 3, -4}));
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.counters.at("converged"), 1) << s.message;
  EXPECT_EQ(s.counters.at("best_is_feasible"), 1);
  EXPECT_NEAR(s.best_f, problem.Solution(), 1e-6);
  for (double v : s.best_x) EXPECT_NEAR(v, 0.2, 1e-6);
  std::vector<double> c(2);
  problem.EvaluateConstraints(s.best_x, c, {});
  EXPECT_LE(c[0], 1.0 + 1e-6);
  EXPECT_NEAR(c[1], 0.0, 1e-6);
  // The start (infeasible: sum = 0.5 but x_0 != x_1) is not the best point: history[0] is +inf.
  EXPECT_EQ(s.initial_f, std::numeric_limits<double>::infinity());
  EXPECT_GT(s.counters.at("constraint_jacobian_evaluations"), 0);
}

// sum x <= -100 on [-5, 5]^3 cannot be met.
class Infeasible final : public testing::ConstrainedQuadratic {
 public:
  Infeasible() : ConstrainedQuadratic(3) {}
  ConstraintBounds GetConstraintBounds() const override {
    return {{-std::numeric_limits<double>::infinity(), 0.0}, {-100.0, 0.0}};
  }
};

TEST(IpoptSolver, InfeasibleConstraintsGiveAClearFailure) {
  const Infeasible problem;
  const Summary s = IpoptSolver().Minimize(problem, Start::Point({0.0, 0.0, 0.0}));
  EXPECT_EQ(s.termination, TerminationReason::kProblemError) << s.message;
  EXPECT_NE(s.message.find("ipopt"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("no point satisfying the constraints"), std::string::npos) << s.message;
  EXPECT_TRUE(s.best_x.empty());
  std::cout << "[ipopt] infeasible: " << s.message << "\n";
}

TEST(IpoptSolver, WheelSpeedConstraintsHoldAtTheSolution) {
  for (const char* preset : {"paper-circle", "paper-lemniscate"}) {
    const toolbox::CaseConfig c = toolbox::PresetCase(preset);
    const double vmax = 0.25;
    const toolbox::TrackingProblem problem(c, {.wheel_speed_constraint_mps = vmax});
    const toolbox::TrackingProblem free_problem(c);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    std::vector<double> w(189);
    for (double& v : w) v = u(rng);
    IpoptOptions o;
    o.stop.max_iterations = 150;
    const Summary s = IpoptSolver(o).Minimize(problem, Start::Point(w));
    ASSERT_FALSE(s.best_x.empty()) << s.message;
    EXPECT_EQ(s.counters.at("best_is_feasible"), 1) << s.message;
    EXPECT_LT(s.best_f, 0.5 * free_problem.Evaluate(w)) << s.message;
    double max_speed = 0;
    toolbox::BuildClosedLoop<double>(c)->Run(
        std::span<const double>(s.best_x), [&](const models::StepRecord<double>& r) {
          max_speed = std::max({max_speed, std::abs(r.wheels.right), std::abs(r.wheels.left)});
        });
    EXPECT_LE(max_speed, vmax + o.constraint_tolerance) << preset;
    // Unconstrained from the same start the wheels exceed the limit: the constraints bind.
    IpoptOptions free_options = o;
    const Summary f = IpoptSolver(free_options).Minimize(free_problem, Start::Point(w));
    double free_speed = 0;
    toolbox::BuildClosedLoop<double>(c)->Run(
        std::span<const double>(f.best_x), [&](const models::StepRecord<double>& r) {
          free_speed = std::max({free_speed, std::abs(r.wheels.right), std::abs(r.wheels.left)});
        });
    std::cout << "[ipopt] " << preset << ": constrained (vmax " << vmax << ") J " << s.best_f
              << ", max |wheel| " << max_speed << "; unconstrained J " << f.best_f
              << ", max |wheel| " << free_speed << "\n  " << s.message << "\n";
    EXPECT_GT(free_speed, vmax) << preset;
  }
}

TEST(IpoptSolver, DerivativeTestOnRequest) {
  const toolbox::TrackingProblem problem(toolbox::PresetCase("paper-lemniscate"));
  IpoptOptions o;
  o.derivative_test = true;
  o.print_level = 4;
  o.stop.max_iterations = 1;
  // A generic small start (a symmetric one such as all weights equal is degenerate).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<double> w(189);
  for (double& v : w) v = u(rng);
  ::testing::internal::CaptureStdout();
  const Summary s = IpoptSolver(o).Minimize(problem, Start::Point(w));
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("derivative checker"), std::string::npos) << out.substr(0, 2000);
  EXPECT_NE(out.find("No errors detected by derivative checker"), std::string::npos)
      << out.substr(0, 4000);
  EXPECT_TRUE(s.Ok()) << s.message;
}

TEST(IpoptSolver, IsRegisteredWithItsOptions) {
  const std::vector<std::string> names = SolverNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "ipopt"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "cfa_abc_then_ipopt"), names.end());
  std::string error;
  auto solver = MakeSolver("ipopt", {{"tolerance", 1e-6}, {"mu_strategy", std::string("adaptive")}},
                           &error);
  ASSERT_NE(solver, nullptr) << error;
  auto again = MakeSolver("ipopt", solver->GetOptions(), &error);
  ASSERT_NE(again, nullptr) << error;
  EXPECT_EQ(again->GetOptions(), solver->GetOptions());
  EXPECT_EQ(MakeSolver("ipopt", {{"print_level", 13.0}}, &error), nullptr);
  EXPECT_NE(error.find("IpoptOptions::print_level"), std::string::npos) << error;
}

}  // namespace
}  // namespace kinetune::solvers

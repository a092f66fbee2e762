// The "ceres" adapter: trust-region strategies and linear solvers, the registry, constraints,
// invalid steps, and fits of the paper's cases.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "kinetune/solvers/ceres_solver.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "least_squares_problems.h"

namespace kinetune::solvers {
namespace {

using testing::ChainedRosenbrock;
using testing::PartlyNaN;

std::vector<double> SmallWeights(int n, std::uint64_t seed, double scale) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> w(n);
  for (double& v : w) v = u(rng);
  return w;
}

TEST(CeresSolver, EveryStrategyAndLinearSolverConvergesOnRosenbrock10) {
  const ChainedRosenbrock problem(10);
  std::vector<double> x0(10);
  for (int i = 0; i < 10; ++i) x0[i] = i % 2 == 0 ? -1.2 : 1.0;
  for (CeresTrustRegion tr : {CeresTrustRegion::kLevenbergMarquardt, CeresTrustRegion::kDogleg}) {
    for (CeresLinearSolver ls : {CeresLinearSolver::kDenseQr,
                                 CeresLinearSolver::kDenseNormalCholesky,
                                 CeresLinearSolver::kCgnr}) {
      CeresOptions o;
      o.trust_region = tr;
      o.linear_solver = ls;
      o.stop.max_iterations = 500;
      if (tr == CeresTrustRegion::kDogleg && ls == CeresLinearSolver::kCgnr) {
        std::string why;
        EXPECT_FALSE(o.IsValid(&why));
        EXPECT_NE(why.find("CeresOptions::linear_solver"), std::string::npos) << why;
        continue;
      }
      const Summary s = CeresSolver(o).Minimize(problem, Start::Point(x0));
      ASSERT_TRUE(s.Ok()) << s.message;
      EXPECT_LT(s.best_f, 1e-10) << static_cast<int>(tr) << "/" << static_cast<int>(ls) << ": "
                                 << s.message;
      EXPECT_EQ(s.counters.at("converged"), 1) << s.message;
      EXPECT_EQ(s.counters.at("ceres.jacobian_evaluations"), s.counters.at("jacobian_evaluations"));
      EXPECT_EQ(s.counters.at("ceres.residual_evaluations"), s.counters.at("residual_evaluations"));
    }
  }
  CeresOptions subspace;
  subspace.trust_region = CeresTrustRegion::kDogleg;
  subspace.dogleg_type = CeresDoglegType::kSubspace;
  EXPECT_LT(CeresSolver(subspace).Minimize(problem, Start::Point(x0)).best_f, 1e-10);
}

TEST(CeresSolver, IsRegisteredWithItsOptions) {
  const std::vector<std::string> names = SolverNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "ceres"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "cfa_abc_then_ceres"), names.end());
  std::string error;
  auto solver = MakeSolver("ceres", {{"trust_region", std::string("dogleg")},
                                     {"max_iterations", 7.0}},
                           &error);
  ASSERT_NE(solver, nullptr) << error;
  EXPECT_EQ(solver->Name(), "ceres");
  const OptionMap echoed = solver->GetOptions();
  EXPECT_EQ(std::get<std::string>(echoed.at("trust_region")), "dogleg");
  EXPECT_EQ(std::get<double>(echoed.at("max_iterations")), 7.0);
  auto again = MakeSolver("ceres", echoed, &error);
  ASSERT_NE(again, nullptr) << error;
  EXPECT_EQ(again->GetOptions(), echoed);
  EXPECT_EQ(MakeSolver("ceres", {{"no_such_option", 1.0}}, &error), nullptr);
  EXPECT_NE(error.find("unknown option 'no_such_option'"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("ceres", {{"linear_solver", std::string("magic")}}, &error), nullptr);
  EXPECT_NE(error.find("dense_qr"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("ceres", {{"function_tolerance", -1.0}}, &error), nullptr);
  EXPECT_NE(error.find("CeresOptions::function_tolerance"), std::string::npos) << error;
  EXPECT_FALSE(SolverOptionDocs("ceres").empty());
  EXPECT_FALSE(RegisterSolver("ceres", [](const OptionMap&, std::string*) {
    return std::unique_ptr<Solver>();
  }));
}

TEST(CeresSolver, RefusesConstraintsItCannotEnforce) {
  const toolbox::TrackingProblem problem(toolbox::PresetCase("paper-circle"),
                                         {.wheel_speed_constraint_mps = 0.3});
  const Summary s = CeresSolver().Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kInvalidProblem);
  EXPECT_NE(s.message.find("cannot enforce the 252 constraints"), std::string::npos) << s.message;
  CeresOptions o;
  o.ignore_constraints = true;
  o.stop.max_iterations = 2;
  o.start_scale = 0.05;
  EXPECT_TRUE(CeresSolver(o).Minimize(problem).Ok());
}

TEST(CeresSolver, NonFiniteTrialPointsAreRejectedAndReported) {
  // The minimum (1, ..., 1) lies where the residuals are NaN (x_0 > -0.9): steps towards it are
  // invalid, the run stalls on the edge with a clear message.
  const PartlyNaN problem(4, -0.9);
  const Summary s = CeresSolver().Minimize(problem, Start::Point({-1.0, 1.0, 1.0, 1.0}));
  EXPECT_TRUE(std::isfinite(s.best_f)) << s.message;
  EXPECT_LE(s.best_x[0], 0.5);
  // With bounds Ceres backtracks from such trial points in its projected line search.
  EXPECT_GT(s.counters.at("non_finite_evaluations"), 0) << s.message;
  EXPECT_LT(s.best_f, s.initial_f);
  std::cout << "[ceres] invalid steps: " << s.BriefReport() << "\n  " << s.message << "\n";
}

TEST(CeresSolver, PaperCasesImproveWithinTheBox) {
  for (const char* preset : {"paper-circle", "paper-lemniscate"}) {
    for (const char* integrator : {"euler", "exact_zoh"}) {
      toolbox::CaseConfig c = toolbox::PresetCase(preset);
      c.integrator = integrator;
      const toolbox::TrackingProblem problem(c);
      CeresOptions o;
      o.stop.max_iterations = 15;
      const Summary s = CeresSolver(o).Minimize(
          problem, Start::Point(SmallWeights(189, 5, 0.05)));
      ASSERT_TRUE(s.Ok()) << s.message;
      EXPECT_LT(s.best_f, 0.5 * s.initial_f) << preset << "/" << integrator;
      EXPECT_EQ(problem.Evaluate(s.best_x), s.best_f);
      for (double v : s.best_x) {
        EXPECT_GE(v, -1.0);
        EXPECT_LE(v, 1.0);
      }
      std::cout << "[ceres] " << preset << "/" << integrator << ": J " << s.initial_f << " -> "
                << s.best_f << " in " << s.iterations << " iterations (" << s.evaluations
                << " evaluations, " << s.wall_time_s << " s)\n";
    }
  }
}

}  // namespace
}  // namespace kinetune::solvers

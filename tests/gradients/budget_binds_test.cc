// A budget binds for the local solvers and the hybrids: with only a budget, Ceres and
// Ipopt run until they converge (a reason they state) instead of stopping at their default
// iteration caps; "restarts": "fill_budget" spends the rest in restarts from new seeded points;
// the hybrids spend their first stage's share of the budget.

#include <gtest/gtest.h>

#include <iostream>

#include "kinetune/solvers/registry.h"
#include "least_squares_problems.h"

namespace kinetune::solvers {
namespace {

using testing::ChainedRosenbrock;

std::vector<std::string> LocalNames() {
  std::vector<std::string> names;
#ifdef KINETUNE_TEST_WITH_CERES
  names.push_back("ceres");
#endif
#ifdef KINETUNE_TEST_WITH_IPOPT
  names.push_back("ipopt");
#endif
  return names;
}

TEST(BudgetBindsLocal, ABudgetLiftsTheIterationCapAndConvergenceIsTheStatedReason) {
  const ChainedRosenbrock problem(6);
  for (const std::string& name : LocalNames()) {
    SCOPED_TRACE(name);
    std::string error;
    auto solver = MakeSolver(name, {{"max_evaluations", 3000.0}, {"start_scale", 1.0}}, &error);
    ASSERT_NE(solver, nullptr) << error;
    EXPECT_EQ(std::get<double>(solver->GetOptions().at("max_iterations")), 0.0);
    const Summary s = solver->Minimize(problem);
    EXPECT_EQ(s.termination, TerminationReason::kConverged) << s.message;
    EXPECT_LT(s.evaluations, 3000);
    EXPECT_NE(s.message.find("converged"), std::string::npos) << s.message;
  }
}

TEST(BudgetBindsLocal, FillBudgetRestartsUntilTheBudgetIsSpent) {
  const ChainedRosenbrock problem(6);
  for (const std::string& name : LocalNames()) {
    SCOPED_TRACE(name);
    const OptionMap options = {{"max_evaluations", 800.0},
                               {"restarts", std::string("fill_budget")},
                               {"start_scale", 1.0},
                               {"seed", 4.0}};
    std::string error;
    auto solver = MakeSolver(name, options, &error);
    ASSERT_NE(solver, nullptr) << error;
    const Summary s = solver->Minimize(problem);
    EXPECT_EQ(s.termination, TerminationReason::kBudgetExhausted) << s.message;
    EXPECT_EQ(s.evaluations, 800);  // a ceiling, spent
    EXPECT_GE(s.counters.at("restarts"), 1);
    std::cout << "[" << name << "] fill_budget: " << s.evaluations << " evaluations, "
              << s.counters.at("restarts") << " restarts, " << s.wall_time_s << " s\n";
    EXPECT_EQ(static_cast<std::int64_t>(s.stages.size()), 1 + s.counters.at("restarts"));
    EXPECT_LT(s.best_f, 1e-8) << s.message;
    EXPECT_EQ(problem.Evaluate(s.best_x), s.best_f);
    // The restarts' points come from the seed: the same seed gives the same run.
    const Summary again = MakeSolver(name, options)->Minimize(problem);
    EXPECT_EQ(again.evaluations, s.evaluations);
    EXPECT_EQ(again.best_x, s.best_x);
    EXPECT_EQ(again.counters.at("restarts"), s.counters.at("restarts"));
  }
}

TEST(BudgetBindsLocal, FillBudgetNeedsABudget) {
  for (const std::string& name : LocalNames()) {
    std::string error;
    EXPECT_EQ(MakeSolver(name, {{"restarts", std::string("fill_budget")}}, &error), nullptr);
    EXPECT_NE(error.find("restarts = fill_budget; needs a budget"), std::string::npos) << error;
  }
}

TEST(BudgetBindsLocal, TheHybridsSpendTheirFirstStagesShare) {
  const ChainedRosenbrock problem(6);
  for (const std::string& local : LocalNames()) {
    const std::string name = "cfa_abc_then_" + local;
    SCOPED_TRACE(name);
    std::string error;
    auto solver = MakeSolver(name, {{"max_evaluations", 40000.0}, {"seed", 2.0}}, &error);
    ASSERT_NE(solver, nullptr) << error;
    const Summary s = solver->Minimize(problem);
    ASSERT_EQ(s.stages.size(), 2u) << s.message;
    // The paper's CFA-ABC alone stops after 100 CFA iterations and 100 ABC cycles (~23,000
    // evaluations on S = 20); under the budget its ABC runs on to the first stage's 90%.
    const Summary& hybrid = s.stages[0];
    EXPECT_EQ(hybrid.evaluations, 36000);
    EXPECT_EQ(hybrid.termination, TerminationReason::kBudgetExhausted) << hybrid.message;
    ASSERT_EQ(hybrid.stages.size(), 2u);
    EXPECT_EQ(hybrid.stages[0].iterations, 100);
    EXPECT_GT(hybrid.stages[1].iterations, 100);
    EXPECT_TRUE(s.termination == TerminationReason::kConverged ||
                s.termination == TerminationReason::kBudgetExhausted)
        << s.message;
  }
}

}  // namespace
}  // namespace kinetune::solvers

// A budget binds: a solver configured through the registry with only a budget
// spends it, whatever its default iteration cap; a cap the caller sets is kept; without a
// budget the defaults (the paper's 100 iterations) stand. Native solvers and CFA-ABC here; the
// pagmo, Ceres, Ipopt and hybrid solvers in their own test folders.

#include <gtest/gtest.h>

#include "kinetune/solvers/registry.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

using testing::ShiftedSphere;

constexpr std::int64_t kBudget = 6000;

TEST(BudgetBinds, OnlyABudgetIsSpentByEveryNativeSolverAndPreset) {
  const ShiftedSphere problem(4, 0.3, -1.0, 1.0);
  for (const char* preset : {"paper", "kinetune"}) {
    for (const char* name : {"firefly", "cfa", "abc", "cfa_abc"}) {
      SCOPED_TRACE(std::string(name) + " " + preset);
      std::string error;
      auto solver = MakeSolver(name,
                               {{"preset", std::string(preset)},
                                {"max_evaluations", static_cast<double>(kBudget)},
                                {"seed", 3.0}},
                               &error);
      ASSERT_NE(solver, nullptr) << error;
      const Summary s = solver->Minimize(problem);
      EXPECT_EQ(s.termination, TerminationReason::kBudgetExhausted) << s.message;
      EXPECT_EQ(s.evaluations, kBudget);
    }
  }
}

TEST(BudgetBinds, ATimeLimitIsABudgetToo) {
  const ShiftedSphere problem(4, 0.3, -1.0, 1.0);
  auto solver = MakeSolver("abc", {{"time_limit_s", 0.05}});
  ASSERT_NE(solver, nullptr);
  const Summary s = solver->Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kTimeLimit) << s.message;
  // The paper's 100 cycles of 20 food sources would have stopped at about 4,000 evaluations.
  EXPECT_GT(s.iterations, 100);
}

TEST(BudgetBinds, AnExplicitIterationCapWins) {
  const ShiftedSphere problem(4, 0.3, -1.0, 1.0);
  auto abc = MakeSolver(
      "abc", {{"max_evaluations", static_cast<double>(kBudget)}, {"max_iterations", 100.0}});
  ASSERT_NE(abc, nullptr);
  const Summary s = abc->Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kMaxIterations);
  EXPECT_EQ(s.iterations, 100);
  EXPECT_LT(s.evaluations, kBudget);
  EXPECT_EQ(std::get<double>(abc->GetOptions().at("max_iterations")), 100.0);

  // CFA-ABC's ABC cap set by hand stops the hybrid short of the budget, and says so.
  auto hybrid = MakeSolver("cfa_abc", {{"max_evaluations", 40000.0}, {"abc.max_iterations", 5.0}});
  ASSERT_NE(hybrid, nullptr);
  const Summary h = hybrid->Minimize(problem);
  EXPECT_EQ(h.termination, TerminationReason::kMaxIterations) << h.message;
  EXPECT_LT(h.evaluations, 40000);
}

TEST(BudgetBinds, WithoutABudgetThePaperIterationsStand) {
  const ShiftedSphere problem(4, 0.3, -1.0, 1.0);
  auto abc = MakeSolver("abc", {});
  ASSERT_NE(abc, nullptr);
  const Summary s = abc->Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kMaxIterations);
  EXPECT_EQ(s.iterations, 100);
  // The paper's CFA-ABC: 100 CFA iterations, then 100 ABC cycles.
  auto hybrid = MakeSolver("cfa_abc", {});
  ASSERT_NE(hybrid, nullptr);
  const Summary h = hybrid->Minimize(problem);
  ASSERT_EQ(h.stages.size(), 2u);
  EXPECT_EQ(h.stages[0].iterations, 100);
  EXPECT_EQ(h.stages[1].iterations, 100);
}

TEST(BudgetBinds, TheHandOverOfThePaperHybridIsKeptUnderABudget) {
  // CFA's 100 iterations are where the paper hands over; only ABC's cap is lifted.
  const ShiftedSphere problem(4, 0.3, -1.0, 1.0);
  auto hybrid = MakeSolver("cfa_abc", {{"max_evaluations", 40000.0}});
  ASSERT_NE(hybrid, nullptr);
  const Summary h = hybrid->Minimize(problem);
  ASSERT_EQ(h.stages.size(), 2u);
  EXPECT_EQ(h.stages[0].iterations, 100);
  EXPECT_GT(h.stages[1].iterations, 100);
  EXPECT_EQ(h.evaluations, 40000);
}

TEST(BudgetBinds, LiftDefaultIterationCapsOnlyWithABudgetAndOnlyUnsetKeys) {
  EXPECT_FALSE(HasBudget({}));
  EXPECT_FALSE(HasBudget({{"max_evaluations", 0.0}, {"time_limit_s", 0.0}}));
  EXPECT_TRUE(HasBudget({{"max_evaluations", 10.0}}));
  EXPECT_TRUE(HasBudget({{"time_limit_s", 0.5}}));
  EXPECT_EQ(LiftDefaultIterationCaps("abc", {}), OptionMap{});
  const OptionMap lifted = LiftDefaultIterationCaps("abc", {{"max_evaluations", 10.0}});
  EXPECT_EQ(std::get<double>(lifted.at("max_iterations")), 0.0);
  const OptionMap kept =
      LiftDefaultIterationCaps("abc", {{"max_evaluations", 10.0}, {"max_iterations", 7.0}});
  EXPECT_EQ(std::get<double>(kept.at("max_iterations")), 7.0);
  const OptionMap hybrid = LiftDefaultIterationCaps("cfa_abc", {{"max_evaluations", 10.0}});
  EXPECT_EQ(hybrid.count("cfa.max_iterations"), 0u);
  EXPECT_EQ(std::get<double>(hybrid.at("abc.max_iterations")), 0.0);
  EXPECT_TRUE(BudgetBoundCaps("no_such_solver").empty());
}

}  // namespace
}  // namespace kinetune::solvers

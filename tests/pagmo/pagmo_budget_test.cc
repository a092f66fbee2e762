// A budget binds for the pagmo adapters: named with only a budget, every pagmo_*
// solver spends it (their default of 100 generations used to stop pagmo_de, pagmo_pso and
// pagmo_sga after 2,020 of 12,000 evaluations); a generation cap set by hand still wins.

#include <gtest/gtest.h>

#include <string>

#include "kinetune/solvers/registry.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

TEST(PagmoBudget, OnlyABudgetIsSpentByEveryPagmoSolver) {
  const testing::ShiftedSphere problem(4, 0.3, -1.0, 1.0);
  int adapters = 0;
  for (const std::string& name : SolverNames()) {
    if (name.rfind("pagmo_", 0) != 0) continue;
    ++adapters;
    SCOPED_TRACE(name);
    std::string error;
    auto solver = MakeSolver(name, {{"max_evaluations", 6000.0}, {"seed", 5.0}}, &error);
    ASSERT_NE(solver, nullptr) << error;
    const Summary s = solver->Minimize(problem);
    EXPECT_EQ(s.termination, TerminationReason::kBudgetExhausted) << s.message;
    EXPECT_EQ(s.evaluations, 6000);
  }
  EXPECT_EQ(adapters, 7);
}

TEST(PagmoBudget, AGenerationCapSetByHandWins) {
  const testing::ShiftedSphere problem(4, 0.3, -1.0, 1.0);
  auto solver = MakeSolver("pagmo_de", {{"max_evaluations", 6000.0}, {"max_iterations", 100.0}});
  ASSERT_NE(solver, nullptr);
  const Summary s = solver->Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kMaxIterations);
  EXPECT_EQ(s.evaluations, 2020);  // 20 initial + 100 generations of 20
}

}  // namespace
}  // namespace kinetune::solvers

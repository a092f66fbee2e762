// A budget is a ceiling: every registered solver and composite, named with a budget, makes at
// most max_evaluations evaluations of the problem and reports exactly the ones it made. The
// local solvers run their own loops (an iteration of Ceres costs up to three evaluations, one
// of Ipopt as many as its line search takes); their adapters refuse the evaluation the budget
// has no room for rather than checking it after the iteration, so neither they, their
// multi-starts and restarts, nor the hybrids that hand the rest of a budget over to them
// overshoot. (Once the check came after the iteration: a study of cfa_abc_then_ceres at
// "budget": 6000 reported 6001 evaluations.) Only finish_iteration = true, which asks for it,
// completes the iteration in which the budget runs out (conformance_test.cc).

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "kinetune/solvers/registry.h"
#include "least_squares_problems.h"

namespace kinetune::solvers {
namespace {

using testing::ChainedRosenbrock;
using testing::Spy;

bool IsLocal(const std::string& name) { return name == "ceres" || name == "ipopt"; }

// Budgets that leave a local solver a few evaluations in the middle of an iteration: 2 to 3
// evaluations per Ceres iteration, more per Ipopt iteration; 6000 is the study's.
constexpr std::int64_t kBudgets[] = {1, 2, 7, 23, 61, 600, 6000};

void ExpectCeiling(const std::string& name, const OptionMap& extra, std::int64_t budget) {
  const ChainedRosenbrock inner(6);
  const Spy problem(inner);
  OptionMap options = extra;
  options["max_evaluations"] = static_cast<double>(budget);
  options["seed"] = 3.0;
  std::string error;
  auto solver = MakeSolver(name, options, &error);
  ASSERT_NE(solver, nullptr) << error;
  const Summary s = solver->Minimize(problem);
  EXPECT_LE(s.evaluations, budget) << s.message;
  EXPECT_EQ(s.evaluations, problem.Total()) << s.message;
  EXPECT_EQ(s.evaluation_overshoot, 0) << s.message;
  // A run the budget ended used all of it (a refused evaluation is not one).
  if (s.termination == TerminationReason::kBudgetExhausted) {
    EXPECT_EQ(s.evaluations, budget) << s.message;
  }
  if (!s.best_x.empty()) {
    EXPECT_EQ(inner.Evaluate(s.best_x), s.best_f) << s.message;
  }
}

TEST(BudgetCeiling, NoSolverOrCompositeEvaluatesMoreThanItsBudget) {
  const std::vector<std::string> names = SolverNames();
  int locals = 0;
  for (const std::string& name : names) {
    std::vector<OptionMap> variants = {{}};
    if (IsLocal(name)) {
      ++locals;
      // A multi-start whose starts outnumber what the budget leaves them, and restarts.
      variants.push_back({{"starts", 4.0}});
      variants.push_back({{"restarts", std::string("fill_budget")}, {"start_scale", 1.0}});
    }
    for (const OptionMap& variant : variants) {
      for (std::int64_t budget : kBudgets) {
        std::string keys;
        for (const auto& [key, value] : variant) keys += " " + key;
        SCOPED_TRACE(name + keys + ", budget " + std::to_string(budget));
        ExpectCeiling(name, variant, budget);
      }
    }
  }
  int expected_locals = 0;
#ifdef KINETUNE_TEST_WITH_CERES
  ++expected_locals;
  EXPECT_NE(std::find(names.begin(), names.end(), "cfa_abc_then_ceres"), names.end());
#endif
#ifdef KINETUNE_TEST_WITH_IPOPT
  ++expected_locals;
  EXPECT_NE(std::find(names.begin(), names.end(), "cfa_abc_then_ipopt"), names.end());
#endif
  EXPECT_EQ(locals, expected_locals);
}

}  // namespace
}  // namespace kinetune::solvers

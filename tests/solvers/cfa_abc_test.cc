// The hybrid as a composition: hand-over, budget split, stage bookkeeping, Sphere quality.

#include <gtest/gtest.h>

#include <cmath>

#include "kinetune/solvers/benchmarks.h"
#include "kinetune/solvers/cfa_abc.h"
#include "kinetune/solvers/observers.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

TEST(CfaAbc, PaperDesignHandsCfaPopulationToAbc) {
  const Sphere problem(10);
  RecordingObserver observer;
  std::vector<Observer*> observers{&observer};
  const Summary s = CfaAbcSolver(CfaAbcOptions::Paper()).Minimize(problem, {}, observers);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.termination, TerminationReason::kMaxIterations);
  ASSERT_EQ(s.stages.size(), 2u);
  const Summary& cfa = s.stages[0];
  const Summary& abc = s.stages[1];
  EXPECT_EQ(cfa.solver, "cfa");
  EXPECT_EQ(abc.solver, "abc");
  EXPECT_EQ(cfa.iterations, 100);
  EXPECT_EQ(abc.iterations, 100);
  EXPECT_EQ(s.iterations, 200);
  // ABC starts from CFA's best, whose value is reused: no evaluation is spent on the 20
  // handed-over food sources, so ABC costs exactly 100 cycles * (20 employed + 20 onlookers)
  // (the paper's limit, 40 * 10 / 2 = 200, is never reached in 100 cycles).
  EXPECT_EQ(abc.initial_f, cfa.best_f);
  EXPECT_EQ(abc.evaluations, 100 * 40);
  EXPECT_EQ(s.evaluations, cfa.evaluations + abc.evaluations);
  // About 23,000 evaluations in all (measured 23,122 on this problem).
  EXPECT_GT(s.evaluations, 20000);
  EXPECT_LT(s.evaluations, 23300);
  EXPECT_LE(s.best_f, abc.initial_f);
  // Iterations are numbered over the whole run, and the stage is named in each record.
  ASSERT_EQ(observer.entries.size(), 200u);
  EXPECT_EQ(observer.entries[99].solver, "cfa");
  EXPECT_EQ(observer.entries[100].solver, "abc");
  EXPECT_EQ(observer.entries[100].iteration, 101);
  EXPECT_EQ(observer.entries.back().evaluations, s.evaluations);
  ASSERT_EQ(s.history.size(), 201u);
  for (std::size_t i = 0; i < s.history.size(); ++i) {
    EXPECT_EQ(s.history[i].iteration, static_cast<int>(i));
  }
  // Stage seeds derive from the composite's.
  EXPECT_EQ(cfa.seed, s.seed);
  EXPECT_EQ(abc.seed, MixSeed(s.seed));
  EXPECT_EQ(s.population.size(), 20u);
  EXPECT_EQ(s.population_f.front(), s.best_f);
}

TEST(CfaAbc, TotalBudgetIsSplitAndExact) {
  const Sphere problem(6);
  CfaAbcOptions o = CfaAbcOptions::Paper();
  o.stop.max_evaluations = 5000;
  o.cfa.stop.max_iterations = 10;  // ~1,930 evaluations
  o.abc.stop.max_iterations = 0;   // ABC runs on what CFA leaves
  const Summary s = CfaAbcSolver(o).Minimize(problem);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.evaluations, 5000);
  EXPECT_EQ(s.evaluation_overshoot, 0);
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[0].evaluations + s.stages[1].evaluations, 5000);
  EXPECT_EQ(s.stages[1].max_evaluations, 5000 - s.stages[0].evaluations);
  EXPECT_EQ(s.termination, TerminationReason::kBudgetExhausted);
}

TEST(CfaAbc, HandoverOfOnlyTheBestSamplesTheRest) {
  const Sphere problem(6);
  CfaAbcOptions o = CfaAbcOptions::Paper();
  o.handover = 1;
  o.abc.stop.max_iterations = 10;
  const Summary s = CfaAbcSolver(o).Minimize(problem);
  ASSERT_EQ(s.stages.size(), 2u);
  // 19 fresh food sources are evaluated, then 10 cycles of 40.
  EXPECT_EQ(s.stages[1].evaluations, 19 + 10 * 40);
  EXPECT_EQ(s.stages[1].initial_f, s.stages[0].best_f);
}

TEST(CfaAbc, CfaShareSplitsTheEvaluationBudget) {
  const Sphere problem(6);
  CfaAbcOptions o = CfaAbcOptions::Paper();  // the paper's 100 + 100 iterations are lifted
  o.stop.max_evaluations = 4000;
  o.cfa_share = 0.25;
  const Summary s = CfaAbcSolver(o).Minimize(problem);
  ASSERT_TRUE(s.Ok()) << s.message;
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[0].evaluations, 1000);
  EXPECT_EQ(s.stages[1].evaluations, 3000);
  EXPECT_EQ(s.evaluations, 4000);
  EXPECT_EQ(s.termination, TerminationReason::kBudgetExhausted);

  o.stop.max_evaluations = 0;  // a share of no budget
  o.stop.max_iterations = 50;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("cfa_share"), std::string::npos) << why;
}

TEST(CfaAbc, HandoverFillAroundBestConcentratesTheColony) {
  const Sphere inner(5);  // box +-100
  const testing::RecordingProblem problem(inner);
  CfaAbcOptions o = CfaAbcOptions::Paper();
  o.parallel = false;
  o.cfa.stop.max_iterations = 5;
  o.abc.stop.max_iterations = 1;
  o.handover = 1;
  o.handover_fill = HandoverFill::kAroundBest;
  o.handover_radius = 0.01;  // 2 units on a box of width 200
  const Summary s = CfaAbcSolver(o).Minimize(problem);
  ASSERT_TRUE(s.Ok()) << s.message;
  const auto points = problem.points();
  const std::int64_t first_abc = s.stages[0].evaluations;
  // The centre is CFA's best individual (the paper's CFA moves its best firefly by
  // a x + (1 - a) x, which can shift it by an ulp from the best point evaluated).
  const std::vector<double>& centre = s.stages[0].population.front();
  // ABC's initial colony: that individual (re-evaluated: a Start has values for all or none)
  // and 19 points within the radius of it.
  ASSERT_GE(static_cast<std::int64_t>(points.size()), first_abc + 20);
  EXPECT_EQ(points[first_abc], centre);
  for (std::int64_t p = first_abc; p < first_abc + 20; ++p) {
    for (int m = 0; m < 5; ++m) EXPECT_LE(std::abs(points[p][m] - centre[m]), 2.0 + 1e-12);
  }
  EXPECT_EQ(s.stages[1].evaluations, 20 + 40);
}

TEST(CfaAbc, SphereN10ReachesItsThreshold) {
  const Sphere problem(10);
  // 15 seeds: paper (~23,100 evaluations) median 6.3e-4, worst 9.5e-3; kinetune (23,000)
  // median 1.1e-18, worst 2.6e-18 (explore --problems sphere-10 --variant "k preset=kinetune").
  for (bool kinetune : {false, true}) {
    for (std::uint64_t seed : {1, 2, 3}) {
      CfaAbcOptions o = kinetune ? CfaAbcOptions::Kinetune() : CfaAbcOptions::Paper();
      o.seed = seed;
      const Summary s = CfaAbcSolver(o).Minimize(problem);
      ASSERT_TRUE(s.Ok()) << s.message;
      EXPECT_LT(s.best_f, kinetune ? 1e-4 : 0.1) << (kinetune ? "kinetune" : "paper") << seed;
    }
  }
}

}  // namespace
}  // namespace kinetune::solvers

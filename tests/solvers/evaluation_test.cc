// The framework layer: thread pool, bound handling, evaluation counting, built-in observers.

#include <gtest/gtest.h>

#include <atomic>
#include <sstream>
#include <stdexcept>

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/benchmarks.h"
#include "kinetune/solvers/bound_handling.h"
#include "kinetune/solvers/observers.h"
#include "kinetune/solvers/solver_context.h"
#include "kinetune/solvers/thread_pool.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

TEST(ThreadPool, RunsEveryIndexOnceAndPropagatesExceptions) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.num_threads(), 3);
  for (int round = 0; round < 50; ++round) {
    std::vector<std::atomic<int>> hits(101);
    pool.ParallelFor(101, [&](int i) { hits[i].fetch_add(1); });
    for (const auto& h : hits) ASSERT_EQ(h.load(), 1);
  }
  EXPECT_THROW(pool.ParallelFor(10,
                                [](int i) {
                                  if (i == 7) throw std::runtime_error("seven");
                                }),
               std::runtime_error);
  // Still usable after an exception.
  std::atomic<int> sum{0};
  pool.ParallelFor(10, [&](int i) { sum += i; });
  EXPECT_EQ(sum.load(), 45);
}

TEST(BoundHandling, ClipReflectReinit) {
  const Bounds b{{0.0, -1.0, 2.0}, {1.0, 1.0, 2.0}};
  Rng rng(1);
  std::vector<double> x = {1.5, -3.5, 7.0};
  ApplyBoundHandling(BoundHandling::kClip, b, x, rng);
  EXPECT_EQ(x, (std::vector<double>{1.0, -1.0, 2.0}));

  x = {1.25, -3.5, 7.0};
  ApplyBoundHandling(BoundHandling::kReflect, b, x, rng);
  EXPECT_DOUBLE_EQ(x[0], 0.75);  // 1 - 0.25
  EXPECT_DOUBLE_EQ(x[1], 0.5);   // -1 - 2.5 folds: -1 + 2.5 = 1.5 > 1 -> 1 - 0.5 = 0.5
  EXPECT_EQ(x[2], 2.0);          // zero-width coordinate

  x = {0.5, 5.0, 2.0};
  ApplyBoundHandling(BoundHandling::kRandomReinit, b, x, rng);
  EXPECT_EQ(x[0], 0.5);  // inside: untouched
  EXPECT_GE(x[1], -1.0);
  EXPECT_LE(x[1], 1.0);
  EXPECT_NE(x[1], 1.0);
}

TEST(SolverContext, CountsEnforcesBudgetAndMapsNaN) {
  const testing::HalfNaNProblem problem(2);
  SolverOptions options;
  options.stop.max_evaluations = 5;
  options.threads = 2;
  const Start start;
  SolverContext context(problem, problem.GetBounds(), start, options, "test", {});
  double f = 0.0;
  EXPECT_TRUE(context.Evaluate(std::vector<double>{0.5, 0.0}, &f));
  EXPECT_TRUE(std::isinf(f) && f > 0) << "NaN must become +inf";
  EXPECT_EQ(context.best_x().size(), 2u) << "the first evaluated point is the best so far";
  EXPECT_TRUE(context.Evaluate(std::vector<double>{-0.5, 0.0}, &f));
  EXPECT_DOUBLE_EQ(f, 0.25);
  EXPECT_EQ(context.best_f(), 0.25);
  std::vector<std::vector<double>> xs = {{-0.1, 0}, {-0.2, 0}, {-0.3, 0}, {-0.4, 0}, {-0.5, 0}};
  std::vector<double> fs(xs.size(), -1.0);
  EXPECT_EQ(context.EvaluateBatch(xs, fs), 3) << "only 3 evaluations left";
  EXPECT_EQ(fs[3], -1.0);
  EXPECT_EQ(context.evaluations(), 5);
  EXPECT_FALSE(context.Evaluate(xs[0], &f));
  EXPECT_EQ(context.evaluations(), 5);
  EXPECT_DOUBLE_EQ(context.best_f(), 0.01);
  EXPECT_THROW(context.Evaluate(std::vector<double>{1.0}, &f), std::logic_error);
}

TEST(Observers, ProgressAndCsvWriteWhatTheyShould) {
  const Sphere problem(3);
  AbcOptions o;
  o.stop.max_iterations = 5;
  std::ostringstream progress;
  std::ostringstream csv;
  ProgressObserver p(progress, 0.0);
  CsvHistoryObserver c(csv);
  std::vector<Observer*> observers{&p, &c};
  const Summary s = AbcSolver(o).Minimize(problem, {}, observers);
  ASSERT_TRUE(s.Ok());
  EXPECT_NE(progress.str().find("abc on sphere"), std::string::npos) << progress.str();
  EXPECT_NE(progress.str().find("it 5"), std::string::npos) << progress.str();
  std::istringstream lines(csv.str());
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "solver,iteration,evaluations,best_f,elapsed_s");
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 5);
}

TEST(Observers, StopAtTargetAndTimeLimit) {
  const Sphere problem(3);
  AbcOptions o;
  o.stop.max_iterations = 100000;
  StopAtTargetObserver target(1e3);
  std::vector<Observer*> observers{&target};
  Summary s = AbcSolver(o).Minimize(problem, {}, observers);
  EXPECT_EQ(s.termination, TerminationReason::kUserStop);
  EXPECT_LE(s.best_f, 1e3);

  TimeLimitObserver time(0.02);
  observers = {&time};
  s = AbcSolver(o).Minimize(problem, {}, observers);
  EXPECT_EQ(s.termination, TerminationReason::kUserStop);
  EXPECT_GE(s.wall_time_s, 0.02);
  EXPECT_LT(s.wall_time_s, 2.0);
}

TEST(Summary, ReasonNamesAndFailures) {
  EXPECT_EQ(TerminationReasonName(TerminationReason::kBudgetExhausted), "budget_exhausted");
  EXPECT_EQ(TerminationReasonName(TerminationReason::kInvalidOptions), "invalid_options");
  EXPECT_TRUE(IsFailure(TerminationReason::kInvalidProblem));
  EXPECT_FALSE(IsFailure(TerminationReason::kMaxIterations));
  Summary s;
  s.termination = TerminationReason::kInvalidOptions;
  s.message = "AbcOptions::limit = -1; must be >= 0";
  EXPECT_NE(s.BriefReport().find("AbcOptions::limit"), std::string::npos);
}

}  // namespace
}  // namespace kinetune::solvers

// Composites: "cfa_abc then ceres/ipopt" (PolishSolver) and the generic MultiStartSolver.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/composite.h"
#include "kinetune/solvers/local_solver.h"
#include "kinetune/solvers/observers.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "least_squares_problems.h"

namespace kinetune::solvers {
namespace {

using testing::ChainedRosenbrock;
using testing::Spy;

// A stage of ABC with 5 food sources and `max_iterations` cycles (0: the stage limits only).
StageFactory SmallAbcStage(int max_iterations) {
  AbcOptions abc = AbcOptions::Paper();
  abc.food_sources = 5;
  abc.stop.max_iterations = max_iterations;
  return [abc](const StageLimits& limits) {
    AbcOptions a = abc;
    ApplyStageLimits(limits, &a);
    return std::make_unique<AbcSolver>(a);
  };
}

std::vector<std::string> HybridNames() {
  std::vector<std::string> names;
#ifdef KINETUNE_TEST_WITH_CERES
  names.push_back("cfa_abc_then_ceres");
#endif
#ifdef KINETUNE_TEST_WITH_IPOPT
  names.push_back("cfa_abc_then_ipopt");
#endif
  return names;
}

TEST(Polish, HybridsSplitTheBudgetAndPolishTheMetaheuristicsBest) {
  const ChainedRosenbrock inner(6);
  for (const std::string& name : HybridNames()) {
    const Spy problem(inner);
    std::string error;
    auto solver = MakeSolver(name, {{"max_evaluations", 4000.0}, {"first_share", 0.5},
                                    {"seed", 5.0}},
                             &error);
    ASSERT_NE(solver, nullptr) << error;
    RecordingObserver observer;
    std::vector<Observer*> observers{&observer};
    const Summary s = solver->Minimize(problem, {}, observers);
    ASSERT_TRUE(s.Ok()) << s.message;
    ASSERT_EQ(s.stages.size(), 2u) << s.message;
    const Summary& first = s.stages[0];
    const Summary& second = s.stages[1];
    EXPECT_EQ(first.solver, "cfa_abc");
    EXPECT_LE(first.evaluations, 2000);  // its share of the budget
    EXPECT_LT(s.best_f, 1e-8) << s.message;  // polished to the minimum
    EXPECT_LT(s.best_f, first.best_f);
    EXPECT_EQ(s.evaluations, first.evaluations + second.evaluations);
    EXPECT_EQ(s.evaluations, problem.Total());
    EXPECT_EQ(problem.Evaluate(s.best_x), s.best_f);
    EXPECT_NE(s.message.find("budget split: cfa_abc " + std::to_string(first.evaluations)),
              std::string::npos)
        << s.message;
    EXPECT_EQ(static_cast<int>(observer.entries.size()), s.iterations);
    EXPECT_EQ(observer.entries.back().evaluations, s.evaluations);
    EXPECT_EQ(s.initial_f, first.initial_f);
    // The second stage started from the first's best, without re-evaluating it.
    EXPECT_EQ(second.initial_f, first.best_f);
    std::cout << "[" << name << "] rosenbrock n=6: " << s.message << "\n";

    // Same seed, same result.
    auto again = MakeSolver(name, solver->GetOptions(), &error);
    ASSERT_NE(again, nullptr) << error;
    const Summary t = again->Minimize(inner);
    EXPECT_EQ(t.best_x, s.best_x);
    EXPECT_EQ(t.evaluations, s.evaluations);
  }
}

TEST(Polish, OptionsAreNestedByStageAndValidated) {
  for (const std::string& name : HybridNames()) {
    std::string error;
    const std::string local = name.substr(std::string("cfa_abc_then_").size());
    auto solver = MakeSolver(name, {{"cfa_abc.cfa.gamma", 2.0}, {local + ".max_iterations", 9.0}},
                             &error);
    ASSERT_NE(solver, nullptr) << error;
    const OptionMap echoed = solver->GetOptions();
    EXPECT_EQ(std::get<double>(echoed.at("cfa_abc.cfa.gamma")), 2.0);
    EXPECT_EQ(std::get<double>(echoed.at(local + ".max_iterations")), 9.0);
    EXPECT_EQ(MakeSolver(name, {{"cfa_abc.cfa.gamma", -1.0}}, &error), nullptr);
    EXPECT_NE(error.find("gamma"), std::string::npos) << error;
    EXPECT_EQ(MakeSolver(name, {{"first_share", 0.0}}, &error), nullptr);
    EXPECT_NE(error.find("PolishOptions::first_share"), std::string::npos) << error;
    EXPECT_FALSE(SolverOptionDocs(name).empty());
  }
}

TEST(Polish, ASecondStageThatCannotRunSaysWhy) {
#ifdef KINETUNE_TEST_WITH_CERES
  const ChainedRosenbrock no_residuals(4, -2, 2, false, true);
  std::string error;
  auto solver = MakeSolver("cfa_abc_then_ceres", {{"max_evaluations", 500.0}}, &error);
  ASSERT_NE(solver, nullptr) << error;
  const Summary s = solver->Minimize(no_residuals);
  EXPECT_EQ(s.termination, TerminationReason::kInvalidProblem) << s.message;
  EXPECT_NE(s.message.find("ceres needs residuals"), std::string::npos) << s.message;
  EXPECT_FALSE(s.best_x.empty());  // the first stage's best is kept
#endif
}

// A local stage that gives up at once without improving (as Ipopt does when its line search
// fails at a kink of J): LocalOutcome::kStalled, which a lone local run reports as
// kProblemError.
class StallingStage final : public Solver {
 public:
  std::string Name() const override { return "stall"; }
  bool IsValid(std::string*) const override { return true; }
  OptionMap GetOptions() const override { return {}; }
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override { return std::make_unique<StallingStage>(); }

 protected:
  void Run(SolverContext& context) const override {
    LocalSolverRun run(context);
    std::vector<double> x0;
    double f0 = 0;
    if (!run.Begin(&x0, &f0)) return;
    run.Finish(LocalOutcome::kStalled, "no acceptable step");
  }

 private:
  SolverOptions options_;
};

TEST(Polish, AStallingPolishKeepsTheFirstStagesEnding) {
  const ChainedRosenbrock problem(4);
  const StageFactory first = SmallAbcStage(20);
  StageFactory second = [](const StageLimits&) { return std::make_unique<StallingStage>(); };
  const Summary alone = StallingStage().Minimize(problem);
  ASSERT_EQ(alone.termination, TerminationReason::kProblemError) << alone.message;
  const Summary s =
      PolishSolver("abc_then_stall", "abc", first, "stall", second, PolishOptions{})
          .Minimize(problem);
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[1].termination, TerminationReason::kProblemError);
  EXPECT_EQ(s.termination, s.stages[0].termination) << s.message;
  EXPECT_EQ(s.termination, TerminationReason::kMaxIterations) << s.message;
  EXPECT_NE(s.message.find("could not improve on the abc stage's best"), std::string::npos)
      << s.message;
  EXPECT_EQ(s.best_f, s.stages[0].best_f);
}

TEST(Polish, PaperCircleCfaAbcThenGradient) {
  const toolbox::TrackingProblem problem(toolbox::PresetCase("paper-circle"));
  for (const std::string& name : HybridNames()) {
    std::string error;
    const std::string local = name.substr(std::string("cfa_abc_then_").size());
    // A short metaheuristic run (10 + 10 iterations), then 30 local iterations.
    auto solver = MakeSolver(name,
                             {{"cfa_abc.cfa.max_iterations", 10.0},
                              {"cfa_abc.abc.max_iterations", 10.0},
                              {local + ".max_iterations", 30.0},
                              {"seed", 2.0}},
                             &error);
    ASSERT_NE(solver, nullptr) << error;
    const Summary s = solver->Minimize(problem);
    ASSERT_TRUE(s.Ok()) << s.message;
    ASSERT_EQ(s.stages.size(), 2u);
    EXPECT_LT(s.best_f, 0.5 * s.stages[0].best_f) << s.message;
    std::cout << "[" << name << "] paper-circle: cfa_abc J " << s.stages[0].best_f << " ("
              << s.stages[0].evaluations << " evaluations), then " << local << " J " << s.best_f
              << " (" << s.stages[1].evaluations << " evaluations, " << s.wall_time_s << " s)\n";
  }
}

TEST(MultiStart, WrapsAnyStageSolverDeterministically) {
  const ChainedRosenbrock problem(4);
  MultiStartOptions o;
  o.starts = 6;
  o.seed = 9;
  o.stop.max_evaluations = 6 + 6 * 300;
  const StageFactory stage = SmallAbcStage(0);
  o.parallel = false;
  const Summary serial = MultiStartSolver("multi_abc", stage, o).Minimize(problem);
  ASSERT_TRUE(serial.Ok()) << serial.message;
  EXPECT_EQ(serial.solver, "multi_abc");
  EXPECT_EQ(serial.stages.size(), 6u);
  for (const Summary& st : serial.stages) EXPECT_LE(st.evaluations, 300);
  EXPECT_LE(serial.evaluations, o.stop.max_evaluations);
  o.parallel = true;
  o.threads = 3;
  const Summary parallel = MultiStartSolver("multi_abc", stage, o).Minimize(problem);
  EXPECT_EQ(parallel.best_x, serial.best_x);
  EXPECT_EQ(parallel.evaluations, serial.evaluations);
  EXPECT_EQ(parallel.population, serial.population);
  // Each run has its own seed: the stages differ.
  EXPECT_NE(serial.stages[0].best_x, serial.stages[1].best_x);

  RecordingObserver stopper(2);
  std::vector<Observer*> observers{&stopper};
  const Summary stopped = MultiStartSolver("multi_abc", stage, o).Minimize(problem, {}, observers);
  EXPECT_EQ(stopped.termination, TerminationReason::kUserStop);
  EXPECT_EQ(stopped.stages.size(), 2u);
  EXPECT_EQ(stopped.counters.at("discarded_runs"), 1);  // the third run of the batch of three
}

#ifdef KINETUNE_TEST_WITH_CERES
// A multi-start ends "converged" only when every start did.
TEST(MultiStart, ConvergedWhenEveryStartConverged) {
  const ChainedRosenbrock problem(10);
  std::string error;
  auto all = MakeSolver("ceres", {{"starts", 3.0}, {"start_scale", 1.0}, {"seed", 2.0}}, &error);
  ASSERT_NE(all, nullptr) << error;
  const Summary s = all->Minimize(problem);
  ASSERT_EQ(s.stages.size(), 3u);
  for (const Summary& st : s.stages) {
    ASSERT_EQ(st.termination, TerminationReason::kConverged) << st.message;
  }
  EXPECT_EQ(s.termination, TerminationReason::kConverged) << s.message;
  EXPECT_EQ(s.counters.at("converged_runs"), 3);
  EXPECT_NE(s.message.find("3 converged"), std::string::npos) << s.message;

  auto capped = MakeSolver(
      "ceres", {{"starts", 3.0}, {"start_scale", 1.0}, {"seed", 2.0}, {"max_iterations", 2.0}},
      &error);
  ASSERT_NE(capped, nullptr) << error;
  const Summary c = capped->Minimize(problem);
  EXPECT_EQ(c.termination, TerminationReason::kMaxIterations) << c.message;
  EXPECT_LT(c.counters.at("converged_runs"), 3);
}
#endif

}  // namespace
}  // namespace kinetune::solvers

// The conformance suite of the gradient-based ("local") solvers: the framework's promises
// (bounds, budget, exact best point, counted evaluations, observers, stop rules, determinism,
// failure Summaries) for each adapter that was built.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <memory>

#include "kinetune/solvers/observers.h"
#include "kinetune/solvers/registry.h"
#include "least_squares_problems.h"
#ifdef KINETUNE_TEST_WITH_CERES
#include "kinetune/solvers/ceres_solver.h"
#endif
#ifdef KINETUNE_TEST_WITH_IPOPT
#include "kinetune/solvers/ipopt_solver.h"
#endif

namespace kinetune::solvers {
namespace {

using testing::ChainedRosenbrock;
using testing::PartlyNaN;
using testing::Spy;
using testing::ThrowsLater;

#ifdef KINETUNE_TEST_WITH_CERES
struct CeresTraits {
  using Options = CeresOptions;
  static Options Defaults() { return CeresOptions{}; }
  static std::unique_ptr<Solver> Make(const Options& o) { return std::make_unique<CeresSolver>(o); }
  static void SetStarts(Options& o, int n) { o.starts = n; }
  static void Invalidate(Options& o) { o.function_tolerance = -1.0; }
  static constexpr const char* kBadField = "function_tolerance";
  static constexpr const char* kRegistryName = "ceres";
  static constexpr const char* kCapability = "residuals";
  // Without residuals Ceres cannot run.
  static ChainedRosenbrock WithoutCapability(int n) {
    return ChainedRosenbrock(n, -2, 2, false, true);
  }
};
#endif

#ifdef KINETUNE_TEST_WITH_IPOPT
struct IpoptTraits {
  using Options = IpoptOptions;
  static Options Defaults() { return IpoptOptions{}; }
  static std::unique_ptr<Solver> Make(const Options& o) { return std::make_unique<IpoptSolver>(o); }
  static void SetStarts(Options& o, int n) { o.starts = n; }
  static void Invalidate(Options& o) { o.tolerance = -1.0; }
  static constexpr const char* kBadField = "tolerance";
  static constexpr const char* kRegistryName = "ipopt";
  static constexpr const char* kCapability = "gradient";
  static ChainedRosenbrock WithoutCapability(int n) {
    return ChainedRosenbrock(n, -2, 2, true, false);
  }
};
#endif

template <class Traits>
class LocalSolverConformance : public ::testing::Test {};

using LocalSolverTypes = ::testing::Types<
#if defined(KINETUNE_TEST_WITH_CERES) && defined(KINETUNE_TEST_WITH_IPOPT)
    CeresTraits, IpoptTraits
#elif defined(KINETUNE_TEST_WITH_CERES)
    CeresTraits
#elif defined(KINETUNE_TEST_WITH_IPOPT)
    IpoptTraits
#endif
    >;

class LocalNames {
 public:
  template <class T>
  static std::string GetName(int) {
#ifdef KINETUNE_TEST_WITH_CERES
    if (std::is_same_v<T, CeresTraits>) return "Ceres";
#endif
    return "Ipopt";
  }
};

#if defined(KINETUNE_TEST_WITH_CERES) || defined(KINETUNE_TEST_WITH_IPOPT)
TYPED_TEST_SUITE(LocalSolverConformance, LocalSolverTypes, LocalNames);

std::vector<double> RosenbrockStart(int n) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = i % 2 == 0 ? -1.2 : 1.0;
  return x;
}

TYPED_TEST(LocalSolverConformance, ConvergesOnRosenbrock10FromAFixedStart) {
  const ChainedRosenbrock problem(10);
  const Summary s =
      TypeParam::Make(TypeParam::Defaults())->Minimize(problem, Start::Point(RosenbrockStart(10)));
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_LT(s.best_f, 1e-12) << s.message;
  for (double v : s.best_x) EXPECT_NEAR(v, 1.0, 1e-5);
  // Converged by the library's own tolerances: kConverged, a natural end, not a failure.
  EXPECT_EQ(s.termination, TerminationReason::kConverged) << s.message;
  EXPECT_EQ(TerminationReasonName(s.termination), "converged");
  EXPECT_FALSE(IsFailure(s.termination));
  EXPECT_NE(s.message.find("converged"), std::string::npos) << s.message;
  EXPECT_EQ(s.counters.at("converged"), 1);
  EXPECT_EQ(s.initial_f, problem.Evaluate(RosenbrockStart(10)));
  std::cout << "[" << s.solver << "] rosenbrock n=10: f " << s.initial_f << " -> " << s.best_f
            << " in " << s.iterations << " iterations, " << s.evaluations << " evaluations\n";
}

TYPED_TEST(LocalSolverConformance, EveryEvaluatedPointStaysInTheBox) {
  // On [-2, 0.5]^6 the unconstrained minimum (1, ..., 1) is outside: the bounds are active.
  const ChainedRosenbrock inner(6, -2.0, 0.5);
  const Spy problem(inner);
  std::vector<double> x0 = RosenbrockStart(6);
  for (double& v : x0) v = std::min(v, 0.4);
  const Summary s = TypeParam::Make(TypeParam::Defaults())->Minimize(problem, Start::Point(x0));
  ASSERT_TRUE(s.Ok()) << s.message;
  for (const auto& x : problem.points()) {
    for (double v : x) {
      ASSERT_GE(v, -2.0);
      ASSERT_LE(v, 0.5);
    }
  }
  EXPECT_LT(s.best_f, s.initial_f);
  // The minimiser's first coordinates want 1: they end on the upper bound.
  EXPECT_NEAR(s.best_x[0], 0.5, 1e-6);
}

TYPED_TEST(LocalSolverConformance, BestPointIsExactAndEveryEvaluationIsCounted) {
  const ChainedRosenbrock inner(8);
  const Spy problem(inner);
  RecordingObserver first;
  RecordingObserver second;
  std::vector<Observer*> observers{&first, &second};
  const Summary s = TypeParam::Make(TypeParam::Defaults())->Minimize(
      problem, Start::Point(RosenbrockStart(8)), observers);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(problem.Evaluate(s.best_x), s.best_f);
  EXPECT_EQ(s.evaluations, problem.Total() - 1);  // minus the Evaluate just above
  const std::int64_t by_kind = s.counters.at("objective_evaluations") +
                               s.counters.at("gradient_evaluations") +
                               s.counters.at("residual_evaluations") +
                               s.counters.at("jacobian_evaluations");
  EXPECT_EQ(by_kind + 1, s.evaluations);  // + the start, evaluated by the framework
  for (const RecordingObserver* r : {&first, &second}) {
    EXPECT_EQ(r->begin_calls, 1);
    EXPECT_EQ(r->end_calls, 1);
    ASSERT_EQ(static_cast<int>(r->entries.size()), s.iterations);
    ASSERT_GT(s.iterations, 0);
    for (std::size_t i = 0; i < r->entries.size(); ++i) {
      EXPECT_EQ(r->entries[i].iteration, static_cast<int>(i) + 1);
      if (i > 0) {
        EXPECT_GE(r->entries[i].evaluations, r->entries[i - 1].evaluations);
        EXPECT_LE(r->entries[i].best_f, r->entries[i - 1].best_f);
      }
      EXPECT_LE(r->entries[i].best_f, r->entries[i].population_best_f);
    }
    EXPECT_EQ(r->entries.back().best_f, s.best_f);
    EXPECT_EQ(r->entries.back().best_x, s.best_x);
    EXPECT_EQ(r->entries.back().evaluations, s.evaluations);
  }
  ASSERT_EQ(static_cast<int>(s.history.size()), s.iterations + 1);
  EXPECT_EQ(s.history.front().iteration, 0);
  EXPECT_EQ(s.history.front().best_f, s.initial_f);
  EXPECT_EQ(s.history.back().best_f, s.best_f);
}

TYPED_TEST(LocalSolverConformance, ObserverStopIsHonoured) {
  const ChainedRosenbrock problem(10);
  RecordingObserver stopper(3);
  RecordingObserver watcher;
  std::vector<Observer*> observers{&stopper, &watcher};
  const Summary s = TypeParam::Make(TypeParam::Defaults())->Minimize(
      problem, Start::Point(RosenbrockStart(10)), observers);
  EXPECT_EQ(s.termination, TerminationReason::kUserStop) << s.message;
  EXPECT_EQ(s.iterations, 3);
  EXPECT_EQ(watcher.entries.size(), 3u);
  EXPECT_EQ(watcher.end_calls, 1);
  EXPECT_TRUE(s.Ok());

  std::atomic<bool> flag{true};
  UserStopObserver user(&flag);
  std::vector<Observer*> user_observers{&user};
  const Summary u = TypeParam::Make(TypeParam::Defaults())->Minimize(
      problem, Start::Point(RosenbrockStart(10)), user_observers);
  EXPECT_EQ(u.termination, TerminationReason::kUserStop);
  EXPECT_EQ(u.iterations, 1);
}

// A Ceres iteration costs up to three evaluations (a trial, a Jacobian, the exact objective of
// an accepted iterate), an Ipopt iteration as many as its line search tries: the budget is a
// ceiling all the same, the evaluation it has no room for refused inside the iteration.
TYPED_TEST(LocalSolverConformance, EvaluationBudgetIsACeiling) {
  const ChainedRosenbrock inner(10);
  for (std::int64_t budget : {5, 20, 60}) {
    const Spy problem(inner);
    auto o = TypeParam::Defaults();
    o.stop.max_evaluations = budget;
    const Summary s = TypeParam::Make(o)->Minimize(problem, Start::Point(RosenbrockStart(10)));
    ASSERT_TRUE(s.Ok()) << s.message;
    EXPECT_EQ(s.termination, TerminationReason::kBudgetExhausted) << s.message;
    EXPECT_EQ(s.evaluations, problem.Total());
    EXPECT_EQ(s.evaluations, budget);
    EXPECT_EQ(s.evaluation_overshoot, 0) << budget;
  }
}

TYPED_TEST(LocalSolverConformance, StopsAtTheTargetAndAtMaxIterations) {
  const ChainedRosenbrock problem(10);
  auto o = TypeParam::Defaults();
  o.stop.target_f = 1.0;
  const Summary s = TypeParam::Make(o)->Minimize(problem, Start::Point(RosenbrockStart(10)));
  ASSERT_EQ(s.termination, TerminationReason::kTargetReached) << s.message;
  EXPECT_LE(s.best_f, 1.0);
  ASSERT_GE(s.history.size(), 2u);
  EXPECT_GT(s.history[s.history.size() - 2].best_f, 1.0);

  auto capped = TypeParam::Defaults();
  capped.stop.max_iterations = 4;
  const Summary c = TypeParam::Make(capped)->Minimize(problem, Start::Point(RosenbrockStart(10)));
  EXPECT_EQ(c.termination, TerminationReason::kMaxIterations) << c.message;
  EXPECT_EQ(c.counters.at("converged"), 0) << c.message;
  EXPECT_LE(c.iterations, 5);  // 4, plus a record of evaluations after the last one
}

TYPED_TEST(LocalSolverConformance, InvalidOptionsGiveAFailureSummaryNamingTheField) {
  const ChainedRosenbrock inner(3);
  const Spy problem(inner);
  auto o = TypeParam::Defaults();
  TypeParam::Invalidate(o);
  const Summary s = TypeParam::Make(o)->Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kInvalidOptions);
  EXPECT_NE(s.message.find(TypeParam::kBadField), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("Options::"), std::string::npos) << s.message;
  EXPECT_EQ(problem.Total(), 0);
}

TYPED_TEST(LocalSolverConformance, RegistryOptionErrorsNameTheFieldAndNothingRuns) {
  std::string error;
  EXPECT_EQ(MakeSolver(TypeParam::kRegistryName, {{"no_such_option", 1.0}}, &error), nullptr);
  EXPECT_NE(error.find("no_such_option"), std::string::npos) << error;
  error.clear();
  EXPECT_EQ(MakeSolver(TypeParam::kRegistryName, {{TypeParam::kBadField, -1.0}}, &error),
            nullptr);
  EXPECT_NE(error.find(TypeParam::kBadField), std::string::npos) << error;
  error.clear();
  EXPECT_EQ(MakeSolver(TypeParam::kRegistryName, {{"starts", std::string("many")}}, &error),
            nullptr);
  EXPECT_NE(error.find("starts"), std::string::npos) << error;
}

TYPED_TEST(LocalSolverConformance, InvalidBoundsAndStartsAreRejected) {
  for (const ChainedRosenbrock& p :
       {ChainedRosenbrock(3, 1.0, -1.0), ChainedRosenbrock(3, -1.0, INFINITY)}) {
    const Spy spy(p);
    const Summary s = TypeParam::Make(TypeParam::Defaults())->Minimize(spy);
    EXPECT_EQ(s.termination, TerminationReason::kInvalidProblem) << s.message;
    EXPECT_FALSE(s.message.empty());
    EXPECT_EQ(spy.Total(), 0);
  }
  const ChainedRosenbrock problem(3);
  const auto solver = TypeParam::Make(TypeParam::Defaults());
  for (const std::vector<double>& x0 : {std::vector<double>{1.0, 1.0},
                                         std::vector<double>{1.0, 1.0, 5.0},
                                         std::vector<double>{1.0, NAN, 1.0}}) {
    const Summary s = solver->Minimize(problem, Start::Point(x0));
    EXPECT_EQ(s.termination, TerminationReason::kInvalidStart) << s.message;
    EXPECT_EQ(s.evaluations, 0);
  }
}

TYPED_TEST(LocalSolverConformance, MissingCapabilityIsAClearError) {
  const ChainedRosenbrock problem = TypeParam::WithoutCapability(4);
  const Summary s = TypeParam::Make(TypeParam::Defaults())->Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kInvalidProblem);
  EXPECT_NE(s.message.find(TypeParam::kCapability), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("'chained_rosenbrock'"), std::string::npos) << s.message;
  EXPECT_EQ(s.evaluations, 0);
}

TYPED_TEST(LocalSolverConformance, NonFiniteStartAndNaNRegions) {
  const PartlyNaN problem(4, 0.0);  // NaN where x_0 > 0
  const Summary start = TypeParam::Make(TypeParam::Defaults())
                            ->Minimize(problem, Start::Point({0.5, 0.0, 0.0, 0.0}));
  EXPECT_EQ(start.termination, TerminationReason::kNonFiniteStart) << start.message;
  EXPECT_FALSE(start.message.empty());
  // From a finite start the run may hit the NaN region: a clear Summary, a finite best point.
  const Summary s = TypeParam::Make(TypeParam::Defaults())
                        ->Minimize(problem, Start::Point({-1.5, 1.0, 1.0, 1.0}));
  EXPECT_TRUE(std::isfinite(s.best_f)) << s.message;
  EXPECT_LE(s.best_x[0], 0.0);
  EXPECT_FALSE(s.message.empty());
  for (const HistoryRecord& h : s.history) EXPECT_FALSE(std::isnan(h.best_f));
}

TYPED_TEST(LocalSolverConformance, ProblemExceptionsBecomeAFailureSummary) {
  const ThrowsLater problem(6, 5);
  RecordingObserver observer;
  std::vector<Observer*> observers{&observer};
  const Summary s = TypeParam::Make(TypeParam::Defaults())->Minimize(
      problem, Start::Point(RosenbrockStart(6)), observers);
  EXPECT_EQ(s.termination, TerminationReason::kProblemError);
  EXPECT_NE(s.message.find("simulation diverged"), std::string::npos) << s.message;
  EXPECT_EQ(observer.end_calls, 1);
}

TYPED_TEST(LocalSolverConformance, SampledStartsFollowTheSeedAndRunsAreDeterministic) {
  const ChainedRosenbrock problem(6);
  auto o = TypeParam::Defaults();
  o.seed = 7;
  o.stop.max_iterations = 8;
  const Summary a = TypeParam::Make(o)->Minimize(problem);
  const Summary b = TypeParam::Make(o)->Minimize(problem);
  ASSERT_TRUE(a.Ok()) << a.message;
  // The same seed gives the same Summary, field by field (wall times aside).
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best_f, b.best_f);
  EXPECT_EQ(a.initial_f, b.initial_f);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.termination, b.termination);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.counters, b.counters);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].best_f, b.history[i].best_f);
    EXPECT_EQ(a.history[i].evaluations, b.history[i].evaluations);
  }
  o.seed = 8;
  const Summary c = TypeParam::Make(o)->Minimize(problem);
  EXPECT_NE(a.initial_f, c.initial_f);  // another sampled start
}

TYPED_TEST(LocalSolverConformance, MultiStartIsDeterministicWhateverTheThreads) {
  const ChainedRosenbrock problem(6);
  auto o = TypeParam::Defaults();
  TypeParam::SetStarts(o, 5);
  o.seed = 3;
  o.stop.max_iterations = 15;
  o.parallel = false;
  const Summary serial = TypeParam::Make(o)->Minimize(problem);
  ASSERT_TRUE(serial.Ok()) << serial.message;
  EXPECT_EQ(serial.stages.size(), 5u);
  EXPECT_EQ(serial.iterations, 5);
  EXPECT_EQ(serial.population.size(), 5u);
  EXPECT_EQ(serial.counters.at("starts"), 5);
  double best_stage = std::numeric_limits<double>::infinity();
  std::int64_t stage_evaluations = 0;
  for (const Summary& st : serial.stages) {
    best_stage = std::min(best_stage, st.best_f);
    stage_evaluations += st.evaluations;
  }
  EXPECT_EQ(serial.best_f, best_stage);
  EXPECT_EQ(serial.evaluations, stage_evaluations + 5);  // + the five starts
  EXPECT_EQ(problem.Evaluate(serial.best_x), serial.best_f);
  for (int threads : {2, 3}) {
    o.parallel = true;
    o.threads = threads;
    const Summary parallel = TypeParam::Make(o)->Minimize(problem);
    EXPECT_EQ(parallel.best_x, serial.best_x) << threads;
    EXPECT_EQ(parallel.best_f, serial.best_f) << threads;
    EXPECT_EQ(parallel.evaluations, serial.evaluations) << threads;
    EXPECT_EQ(parallel.population, serial.population) << threads;
    ASSERT_EQ(parallel.history.size(), serial.history.size());
    for (std::size_t i = 0; i < serial.history.size(); ++i) {
      EXPECT_EQ(parallel.history[i].best_f, serial.history[i].best_f);
      EXPECT_EQ(parallel.history[i].evaluations, serial.history[i].evaluations);
    }
  }
  o.seed = 4;
  const Summary other = TypeParam::Make(o)->Minimize(problem);
  EXPECT_NE(other.stages.front().initial_f, serial.stages.front().initial_f);
}

TYPED_TEST(LocalSolverConformance, StopsAtTheTimeLimit) {
  const ChainedRosenbrock problem(200);
  auto o = TypeParam::Defaults();
  o.stop.max_iterations = 0;
  o.stop.time_limit_s = 0.02;
  TypeParam::SetStarts(o, 1000);
  o.parallel = false;
  const Summary s = TypeParam::Make(o)->Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kTimeLimit) << s.message;
  EXPECT_LT(s.wall_time_s, 5.0);
}

#endif

}  // namespace
}  // namespace kinetune::solvers

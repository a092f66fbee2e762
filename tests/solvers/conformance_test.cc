// The conformance suite every solver passes (Drake's generic integrator test, style example 13).
// Instantiated for each solver in its paper and kinetune presets.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>

#include "kinetune/solvers/benchmarks.h"
#include "kinetune/solvers/observers.h"
#include "solver_traits.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

using testing::BoxProblem;
using testing::HalfNaNProblem;
using testing::RecordingProblem;
using testing::SameResult;
using testing::ShiftedSphere;
using testing::ThrowingProblem;

template <class Traits>
class SolverConformance : public ::testing::Test {
 protected:
  using Options = typename Traits::Options;
  static Options Small() {
    Options o = Traits::Defaults();
    // Short runs: the suite checks behaviour, not quality.
    Traits::Common(o).stop.max_evaluations = 1500;
    return o;
  }
};

// Another component may run this suite for its own solvers: it defines
// KINETUNE_CONFORMANCE_TYPES as a header declaring SolverTypes and TraitsNames (tests/pagmo).
#ifdef KINETUNE_CONFORMANCE_TYPES
#include KINETUNE_CONFORMANCE_TYPES
#else
using SolverTypes =
    ::testing::Types<testing::FireflyTraits<false, false>, testing::FireflyTraits<false, true>,
                     testing::FireflyTraits<true, false>, testing::FireflyTraits<true, true>,
                     testing::AbcTraits<false>, testing::AbcTraits<true>,
                     testing::CfaAbcTraits<false>, testing::CfaAbcTraits<true>>;

class TraitsNames {
 public:
  template <class T>
  static std::string GetName(int i) {
    static const char* names[] = {"FireflyPaper",  "FireflyKinetune", "CfaPaper",
                                  "CfaKinetune",   "AbcPaper",        "AbcKinetune",
                                  "CfaAbcPaper",   "CfaAbcKinetune"};
    return names[i];
  }
};
#endif
TYPED_TEST_SUITE(SolverConformance, SolverTypes, TraitsNames);

TYPED_TEST(SolverConformance, EveryEvaluatedPointStaysInTheBox) {
  // The optimum (5, ..., 5) is outside [-1, 1]^4, so moves keep hitting the upper bound.
  const ShiftedSphere inner(4, 5.0, -1.0, 1.0);
  for (BoundHandling b :
       {BoundHandling::kClip, BoundHandling::kReflect, BoundHandling::kRandomReinit}) {
    auto o = TestFixture::Small();
    TypeParam::SetBoundHandling(o, b);
    const RecordingProblem problem(inner);
    const Summary s = TypeParam::Make(o)->Minimize(problem);
    ASSERT_TRUE(s.Ok()) << s.message;
    const auto points = problem.points();
    ASSERT_EQ(static_cast<std::int64_t>(points.size()), s.evaluations);
    for (const auto& x : points) {
      for (double v : x) {
        ASSERT_GE(v, -1.0);
        ASSERT_LE(v, 1.0);
      }
    }
    for (double v : s.best_x) {
      EXPECT_GE(v, -1.0);
      EXPECT_LE(v, 1.0);
    }
    // Pushed against the bound, the best point approaches the corner (1, ..., 1): f = 4 * 16.
    EXPECT_LT(s.best_f, 4 * 16.0 + 4.0) << static_cast<int>(b);
  }
}

TYPED_TEST(SolverConformance, ExactEvaluationBudgetIsNeverExceeded) {
  const Sphere inner(5);
  for (std::int64_t budget : {1, 7, 50, 333, 1001}) {
    auto o = TypeParam::Defaults();
    TypeParam::SetUnlimitedIterations(o);
    TypeParam::Common(o).stop.max_evaluations = budget;
    const RecordingProblem problem(inner);
    const Summary s = TypeParam::Make(o)->Minimize(problem);
    ASSERT_TRUE(s.Ok()) << s.message;
    EXPECT_EQ(s.evaluations, budget);
    EXPECT_EQ(problem.calls(), budget) << "the framework must count every evaluation";
    EXPECT_EQ(s.evaluation_overshoot, 0);
    EXPECT_EQ(s.max_evaluations, budget);
    EXPECT_EQ(s.termination, TerminationReason::kBudgetExhausted) << s.message;
    EXPECT_EQ(s.history.back().evaluations, budget);
  }
}

TYPED_TEST(SolverConformance, FinishIterationOvershootIsBoundedAndReported) {
  const Sphere inner(5);
  for (std::int64_t budget : {7, 333, 1001}) {
    auto o = TypeParam::Defaults();
    TypeParam::SetUnlimitedIterations(o);
    TypeParam::Common(o).stop.max_evaluations = budget;
    TypeParam::Common(o).stop.finish_iteration = true;
    const RecordingProblem problem(inner);
    const Summary s = TypeParam::Make(o)->Minimize(problem);
    ASSERT_TRUE(s.Ok()) << s.message;
    EXPECT_EQ(problem.calls(), s.evaluations);
    EXPECT_GE(s.evaluations, budget);
    EXPECT_EQ(s.evaluation_overshoot, s.evaluations - budget);
    EXPECT_LE(s.evaluation_overshoot, TypeParam::MaxEvaluationsPerIteration(o));
    EXPECT_EQ(s.termination, TerminationReason::kBudgetExhausted) << s.message;
  }
}

TYPED_TEST(SolverConformance, SameSeedGivesIdenticalSummaryDifferentSeedDoesNot) {
  const Sphere problem(6);
  auto o = TestFixture::Small();
  TypeParam::Common(o).seed = 42;
  const Summary a = TypeParam::Make(o)->Minimize(problem);
  const Summary b = TypeParam::Make(o)->Minimize(problem);
  ASSERT_TRUE(a.Ok()) << a.message;
  std::string diff;
  EXPECT_TRUE(SameResult(a, b, &diff)) << diff;
  EXPECT_EQ(a.seed, 42u);

  TypeParam::Common(o).seed = 43;
  const Summary c = TypeParam::Make(o)->Minimize(problem);
  EXPECT_EQ(c.seed, 43u);
  EXPECT_NE(a.best_x, c.best_x);
  EXPECT_FALSE(SameResult(a, c, &diff));
}

TYPED_TEST(SolverConformance, ParallelEvaluationIsBitIdenticalToSerial) {
  const testing::ShiftedSphere problem(6, 0.3, -2.0, 2.0);
  auto o = TestFixture::Small();
  TypeParam::Common(o).parallel = false;
  const Summary serial = TypeParam::Make(o)->Minimize(problem);
  ASSERT_TRUE(serial.Ok()) << serial.message;
  EXPECT_EQ(serial.threads, 1);
  for (int threads : {2, 3}) {
    TypeParam::Common(o).parallel = true;
    TypeParam::Common(o).threads = threads;
    const Summary parallel = TypeParam::Make(o)->Minimize(problem);
    EXPECT_EQ(parallel.threads, threads);
    std::string diff;
    EXPECT_TRUE(SameResult(serial, parallel, &diff)) << threads << " threads: " << diff;
  }
}

TYPED_TEST(SolverConformance, InvalidOptionsGiveAFailureSummaryNamingTheField) {
  const Sphere inner(3);
  const RecordingProblem problem(inner);
  auto o = TestFixture::Small();
  TypeParam::Invalidate(o);
  RecordingObserver observer;
  std::vector<Observer*> observers{&observer};
  const Summary s = TypeParam::Make(o)->Minimize(problem, {}, observers);
  EXPECT_EQ(s.termination, TerminationReason::kInvalidOptions);
  EXPECT_NE(s.message.find(TypeParam::kBadField), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("Options::"), std::string::npos) << s.message;
  EXPECT_FALSE(s.Ok());
  EXPECT_EQ(s.evaluations, 0);
  EXPECT_EQ(problem.calls(), 0);
  EXPECT_EQ(observer.begin_calls, 0);

  // No stopping rule at all is invalid too.
  auto unbounded = TypeParam::Defaults();
  TypeParam::SetUnlimitedIterations(unbounded);
  if constexpr (std::is_same_v<typename TypeParam::Options, CfaAbcOptions>) {
    unbounded.cfa.stop.max_iterations = 0;
  }
  TypeParam::Common(unbounded).stop.max_evaluations = 0;
  const Summary u = TypeParam::Make(unbounded)->Minimize(problem);
  EXPECT_EQ(u.termination, TerminationReason::kInvalidOptions);
  EXPECT_NE(u.message.find("max_iterations"), std::string::npos) << u.message;
}

TYPED_TEST(SolverConformance, InvalidBoundsAreRejected) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<BoxProblem> problems = {
      BoxProblem(Bounds{{-1, 1}, {1, -1}}, 2),     // reversed
      BoxProblem(Bounds{{-1, nan}, {1, 1}}, 2),    // NaN
      BoxProblem(Bounds{{-1, -1}, {1, INFINITY}}, 2),  // infinite
      BoxProblem(Bounds{{-1, -1}, {1}}, 2),        // sizes differ
      BoxProblem(Bounds{{-1, -1}, {1, 1}}, 3),     // Dimension() disagrees
  };
  for (const BoxProblem& p : problems) {
    const Summary s = TypeParam::Make(TestFixture::Small())->Minimize(p);
    EXPECT_EQ(s.termination, TerminationReason::kInvalidProblem) << s.message;
    EXPECT_EQ(s.evaluations, 0);
    EXPECT_FALSE(s.message.empty());
  }
}

TYPED_TEST(SolverConformance, InvalidStartIsRejected) {
  const Sphere problem(3);
  const auto solver = TypeParam::Make(TestFixture::Small());
  EXPECT_EQ(solver->Minimize(problem, Start::Point({1.0, 2.0})).termination,
            TerminationReason::kInvalidStart);
  EXPECT_EQ(solver->Minimize(problem, Start::Point({1.0, 2.0, 500.0})).termination,
            TerminationReason::kInvalidStart);
  EXPECT_EQ(solver->Minimize(problem, Start::Point({1.0, NAN, 0.0})).termination,
            TerminationReason::kInvalidStart);
}

TYPED_TEST(SolverConformance, StartPointIsUsed) {
  const Sphere problem(4);
  const std::vector<double> x0 = {0.5, -0.25, 0.0, 0.125};
  const Summary s = TypeParam::Make(TestFixture::Small())->Minimize(problem, Start::Point(x0));
  ASSERT_TRUE(s.Ok()) << s.message;
  // x0 is far better than random points of [-100, 100]^4, so it is the initial best.
  EXPECT_EQ(s.initial_f, problem.Evaluate(x0));
  EXPECT_LE(s.best_f, s.initial_f);
}

TYPED_TEST(SolverConformance, ObserversAreFiredAndAgreeWithTheSummary) {
  const Sphere problem(4);
  RecordingObserver first;
  RecordingObserver second;
  std::vector<Observer*> observers{&first, &second};
  const Summary s = TypeParam::Make(TestFixture::Small())->Minimize(problem, {}, observers);
  ASSERT_TRUE(s.Ok()) << s.message;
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
  // history[0] is the start; one record per iteration after it.
  ASSERT_EQ(static_cast<int>(s.history.size()), s.iterations + 1);
  EXPECT_EQ(s.history.front().iteration, 0);
  EXPECT_EQ(s.history.front().best_f, s.initial_f);
  EXPECT_EQ(s.history.back().best_f, s.best_f);
  EXPECT_EQ(problem.Evaluate(s.best_x), s.best_f);
}

TYPED_TEST(SolverConformance, ObserverStopIsHonoured) {
  const Sphere problem(4);
  RecordingObserver stopper(3);
  RecordingObserver watcher;
  std::vector<Observer*> observers{&stopper, &watcher};
  const Summary s = TypeParam::Make(TestFixture::Small())->Minimize(problem, {}, observers);
  EXPECT_EQ(s.termination, TerminationReason::kUserStop) << s.message;
  EXPECT_EQ(s.iterations, 3);
  EXPECT_EQ(watcher.entries.size(), 3u);
  EXPECT_EQ(watcher.end_calls, 1);
  EXPECT_TRUE(s.Ok());

  std::atomic<bool> flag{true};
  UserStopObserver user(&flag);
  std::vector<Observer*> user_observers{&user};
  const Summary u = TypeParam::Make(TestFixture::Small())->Minimize(problem, {}, user_observers);
  EXPECT_EQ(u.termination, TerminationReason::kUserStop);
  EXPECT_EQ(u.iterations, 1);
}

TYPED_TEST(SolverConformance, StopsAtTheTarget) {
  const testing::ShiftedSphere problem(3, 0.0, -1.0, 1.0);
  auto o = TypeParam::Defaults();
  TypeParam::SetUnlimitedIterations(o);
  TypeParam::Common(o).stop.max_evaluations = 200000;
  TypeParam::Common(o).stop.target_f = 0.05;
  const Summary s = TypeParam::Make(o)->Minimize(problem);
  ASSERT_EQ(s.termination, TerminationReason::kTargetReached) << s.message;
  EXPECT_LE(s.best_f, 0.05);
  // It stopped at the first iteration that reached the target.
  ASSERT_GE(s.history.size(), 2u);
  EXPECT_GT(s.history[s.history.size() - 2].best_f, 0.05);
}

TYPED_TEST(SolverConformance, StopsAtTheTimeLimit) {
  const Sphere problem(5);
  auto o = TypeParam::Defaults();
  TypeParam::SetUnlimitedIterations(o);
  TypeParam::Common(o).stop.max_evaluations = 0;
  TypeParam::Common(o).stop.time_limit_s = 0.05;
  const Summary s = TypeParam::Make(o)->Minimize(problem);
  EXPECT_EQ(s.termination, TerminationReason::kTimeLimit) << s.message;
  EXPECT_GE(s.wall_time_s, 0.05);
  EXPECT_LT(s.wall_time_s, 2.0);
}

TYPED_TEST(SolverConformance, NaNObjectiveIsTreatedAsInfinitelyBad) {
  const HalfNaNProblem problem(3);
  const Summary s = TypeParam::Make(TestFixture::Small())->Minimize(problem);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_TRUE(std::isfinite(s.best_f));
  EXPECT_LE(s.best_x[0], 0.0);
  for (double f : s.population_f) EXPECT_FALSE(std::isnan(f));
  for (const HistoryRecord& h : s.history) EXPECT_FALSE(std::isnan(h.best_f));
}

TYPED_TEST(SolverConformance, ProblemExceptionsBecomeAFailureSummary) {
  const ThrowingProblem problem;
  RecordingObserver observer;
  std::vector<Observer*> observers{&observer};
  const Summary s = TypeParam::Make(TestFixture::Small())->Minimize(problem, {}, observers);
  EXPECT_EQ(s.termination, TerminationReason::kProblemError);
  EXPECT_NE(s.message.find("simulation diverged"), std::string::npos) << s.message;
  EXPECT_EQ(observer.end_calls, 1);
}

TYPED_TEST(SolverConformance, ReportsNameTheSolverAndTheOutcome) {
  const Sphere problem(3);
  const auto solver = TypeParam::Make(TestFixture::Small());
  const Summary s = solver->Minimize(problem);
  EXPECT_EQ(s.solver, solver->Name());
  EXPECT_EQ(s.problem, "sphere");
  EXPECT_NE(s.BriefReport().find(solver->Name()), std::string::npos);
  EXPECT_NE(s.FullReport().find("Evaluations"), std::string::npos);
  // The echoed options reproduce the solver.
  const OptionMap echoed = solver->GetOptions();
  EXPECT_EQ(std::get<double>(echoed.at("seed")), static_cast<double>(s.seed));
}

}  // namespace
}  // namespace kinetune::solvers

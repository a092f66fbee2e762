#pragma once
// One traits struct per solver configuration, for the typed conformance suite.

#include <memory>
#include <string>

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/cfa_abc.h"
#include "kinetune/solvers/firefly.h"
#include "kinetune/solvers/summary.h"

namespace kinetune::solvers::testing {

template <bool kCrossover, bool kKinetune>
struct FireflyTraits {
  using Options = FireflyOptions;
  static Options Defaults() {
    if (kKinetune) return kCrossover ? FireflyOptions::KinetuneCfa() : FireflyOptions::Kinetune();
    return kCrossover ? FireflyOptions::PaperCfa() : FireflyOptions::Paper();
  }
  static std::unique_ptr<Solver> Make(const Options& o) {
    return std::make_unique<FireflySolver>(o, kCrossover ? "cfa" : "firefly");
  }
  static SolverOptions& Common(Options& o) { return o; }
  static void SetBoundHandling(Options& o, BoundHandling b) { o.bound_handling = b; }
  static void SetUnlimitedIterations(Options& o) { o.stop.max_iterations = 0; }
  static void Invalidate(Options& o) { o.gamma = -1.0; }
  static constexpr const char* kBadField = "gamma";
  // Per-move: at most S - 1 moves per firefly, plus one no-brighter move.
  static std::int64_t MaxEvaluationsPerIteration(const Options& o) {
    return static_cast<std::int64_t>(o.population_size) * o.population_size;
  }
};

template <bool kKinetune>
struct AbcTraits {
  using Options = AbcOptions;
  static Options Defaults() { return kKinetune ? AbcOptions::Kinetune() : AbcOptions::Paper(); }
  static std::unique_ptr<Solver> Make(const Options& o) { return std::make_unique<AbcSolver>(o); }
  static SolverOptions& Common(Options& o) { return o; }
  static void SetBoundHandling(Options& o, BoundHandling b) { o.bound_handling = b; }
  static void SetUnlimitedIterations(Options& o) { o.stop.max_iterations = 0; }
  static void Invalidate(Options& o) { o.food_sources = 1; }
  static constexpr const char* kBadField = "food_sources";
  static std::int64_t MaxEvaluationsPerIteration(const Options& o) {
    return o.food_sources + o.EffectiveOnlookers() + o.food_sources;  // + scouts
  }
};

template <bool kKinetune>
struct CfaAbcTraits {
  using Options = CfaAbcOptions;
  static Options Defaults() {
    Options o = kKinetune ? CfaAbcOptions::Kinetune() : CfaAbcOptions::Paper();
    if (kKinetune) o.stop.max_evaluations = 0;  // the tests set their own budgets
    if (kKinetune) o.cfa_share = 0.0;           // (a share needs an evaluation budget)
    if (kKinetune) o.cfa.stop.max_iterations = 100;
    if (kKinetune) o.abc.stop.max_iterations = 100;
    return o;
  }
  static std::unique_ptr<Solver> Make(const Options& o) {
    return std::make_unique<CfaAbcSolver>(o);
  }
  static SolverOptions& Common(Options& o) { return o; }
  static void SetBoundHandling(Options& o, BoundHandling b) {
    o.cfa.bound_handling = b;
    o.abc.bound_handling = b;
  }
  static void SetUnlimitedIterations(Options& o) {
    o.stop.max_iterations = 0;
    o.cfa.stop.max_iterations = 5;  // a short first stage, then ABC runs until the limit
    o.cfa.stop.max_evaluations = 0;
    o.abc.stop.max_iterations = 0;
  }
  static void Invalidate(Options& o) { o.cfa.gamma = -1.0; }
  static constexpr const char* kBadField = "gamma";
  static std::int64_t MaxEvaluationsPerIteration(const Options& o) {
    return std::max(FireflyTraits<true, false>::MaxEvaluationsPerIteration(o.cfa),
                    AbcTraits<false>::MaxEvaluationsPerIteration(o.abc));
  }
};

/// Everything of a Summary that must not depend on timing or threads.
inline bool SameResult(const Summary& a, const Summary& b, std::string* diff) {
  auto fail = [&](const std::string& what) {
    *diff = what;
    return false;
  };
  if (a.termination != b.termination) return fail("termination");
  if (a.evaluations != b.evaluations) return fail("evaluations");
  if (a.iterations != b.iterations) return fail("iterations");
  if (a.best_x != b.best_x) return fail("best_x");
  if (!(a.best_f == b.best_f)) return fail("best_f");
  if (!(a.initial_f == b.initial_f)) return fail("initial_f");
  if (a.seed != b.seed) return fail("seed");
  if (a.history.size() != b.history.size()) return fail("history size");
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    if (a.history[i].iteration != b.history[i].iteration ||
        a.history[i].evaluations != b.history[i].evaluations ||
        !(a.history[i].best_f == b.history[i].best_f)) {
      return fail("history[" + std::to_string(i) + "]");
    }
  }
  if (a.population != b.population) return fail("population");
  if (a.population_f != b.population_f) return fail("population_f");
  if (a.counters != b.counters) return fail("counters");
  return true;
}

}  // namespace kinetune::solvers::testing

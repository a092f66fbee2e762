// ABC's speculative bee phases (abc.cc, RunAhead): on a problem that batches, the colony is
// drawn and evaluated ahead as if every candidate failed, and replayed. The run must be the
// one the unspeculated algorithm makes, to the bit, whatever the options, the budget and the
// threads: same best point and value, evaluations, counters, history and final population.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/benchmarks.h"
#include "kinetune/solvers/cfa_abc.h"

namespace kinetune::solvers {
namespace {

// Rastrigin (many local minima: candidates succeed and fail in long, irregular runs) that
// claims SIMD lanes, so that ABC evaluates ahead, and counts the points it is asked for.
class Batching final : public Problem {
 public:
  Batching(int dimension, int lanes) : inner_(dimension), lanes_(lanes) {}
  std::string Name() const override { return "batching_rastrigin"; }
  int Dimension() const override { return inner_.Dimension(); }
  Bounds GetBounds() const override { return inner_.GetBounds(); }
  double Evaluate(std::span<const double> x) const override {
    calls_.fetch_add(1);
    return inner_.Evaluate(x);
  }
  int PreferredBatchSize() const override { return lanes_; }
  std::int64_t calls() const { return calls_.load(); }

 private:
  Rastrigin inner_;
  int lanes_;
  mutable std::atomic<std::int64_t> calls_{0};
};

void ExpectSameRun(const Summary& a, const Summary& b, const std::string& what) {
  EXPECT_EQ(a.best_x, b.best_x) << what;
  EXPECT_EQ(a.best_f, b.best_f) << what;
  EXPECT_EQ(a.evaluations, b.evaluations) << what;
  EXPECT_EQ(a.iterations, b.iterations) << what;
  EXPECT_EQ(a.termination, b.termination) << what;
  EXPECT_EQ(a.counters, b.counters) << what;
  EXPECT_EQ(a.population, b.population) << what;
  EXPECT_EQ(a.population_f, b.population_f) << what;
  ASSERT_EQ(a.history.size(), b.history.size()) << what;
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].evaluations, b.history[i].evaluations) << what << ", record " << i;
    EXPECT_EQ(a.history[i].best_f, b.history[i].best_f) << what << ", record " << i;
  }
}

struct Variant {
  std::string name;
  AbcOptions options;
};

std::vector<Variant> Variants() {
  std::vector<Variant> v;
  v.push_back({"paper", AbcOptions::Paper()});
  v.push_back({"kinetune", AbcOptions::Kinetune()});
  AbcOptions three = AbcOptions::Kinetune();
  three.food_sources = 3;  // the CFA-ABC hand-over's colony
  v.push_back({"kinetune, 3 sources", three});
  AbcOptions scouts = AbcOptions::Paper();
  scouts.limit = 6;  // scouts in most cycles
  scouts.max_scouts_per_cycle = 0;
  scouts.food_sources = 5;
  v.push_back({"paper, limit 6, every scout", scouts});
  AbcOptions sweep = AbcOptions::Paper();
  sweep.onlooker_rule = OnlookerRule::kSweep;
  sweep.onlookers = 7;
  sweep.gbest_weight = 1.5;
  sweep.selection = AbcSelection::kObjective;
  sweep.accept_equal = false;
  v.push_back({"sweep, 7 onlookers, gbest", sweep});
  AbcOptions sync = AbcOptions::Paper();
  sync.phase_update = PhaseUpdate::kSynchronous;
  sync.onlooker_weights = OnlookerWeights::kRank;
  sync.limit = 10;
  sync.scout_rule = ScoutRule::kAroundBest;
  v.push_back({"synchronous, rank, scouts around the best", sync});
  return v;
}

TEST(AbcSpeculation, GivesTheUnspeculatedRunForEveryOptionBudgetAndThreadCount) {
  const Batching one_by_one(6, 1);
  for (const Variant& variant : Variants()) {
    for (std::int64_t budget : {1, 7, 50, 333, 2000}) {
      for (bool finish_iteration : {false, true}) {
        AbcOptions o = variant.options;
        o.stop.max_iterations = 0;
        o.stop.max_evaluations = budget;
        o.stop.finish_iteration = finish_iteration;
        o.seed = 11;
        const Summary expected = AbcSolver(o).Minimize(one_by_one);
        ASSERT_TRUE(expected.Ok()) << expected.message;
        for (int lanes : {2, 5, 8, 16}) {
          for (int threads : {1, 2}) {
            o.parallel = threads > 1;
            o.threads = threads;
            const Batching batching(6, lanes);
            const Summary got = AbcSolver(o).Minimize(batching);
            ExpectSameRun(got, expected,
                          variant.name + ", budget " + std::to_string(budget) +
                              (finish_iteration ? ", finishing the iteration" : "") + ", " +
                              std::to_string(lanes) + " lanes, " + std::to_string(threads) +
                              " threads");
          }
        }
      }
    }
  }
}

TEST(AbcSpeculation, ProblemsThatDoNotBatchSeeExactlyTheCountedEvaluations) {
  // At one lane nothing is evaluated ahead; with lanes, ahead-of-time points are the price.
  AbcOptions o = AbcOptions::Kinetune();
  o.food_sources = 3;
  o.stop.max_iterations = 0;
  o.stop.max_evaluations = 3000;
  const Batching one_by_one(6, 1);
  const Summary s = AbcSolver(o).Minimize(one_by_one);
  EXPECT_EQ(one_by_one.calls(), s.evaluations);
  const Batching batching(6, 8);
  const Summary t = AbcSolver(o).Minimize(batching);
  EXPECT_EQ(t.evaluations, s.evaluations);
  EXPECT_GT(batching.calls(), t.evaluations);
}

TEST(AbcSpeculation, CfaAbcAtBothPresetsGivesTheUnspeculatedRun) {
  for (const char* preset : {"paper", "kinetune"}) {
    const CfaAbcOptions base =
        std::string(preset) == "paper" ? CfaAbcOptions::Paper() : CfaAbcOptions::Kinetune();
    CfaAbcOptions o = base;
    o.stop.max_evaluations = 4000;
    o.seed = 3;
    const Summary expected = CfaAbcSolver(o).Minimize(Batching(8, 1));
    const Summary got = CfaAbcSolver(o).Minimize(Batching(8, 8));
    ExpectSameRun(got, expected, preset);
  }
}

}  // namespace
}  // namespace kinetune::solvers

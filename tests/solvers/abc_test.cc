// ABC details (eq. 34-37) that are easy to get wrong, and Sphere quality.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/benchmarks.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

using internal::AbcFitness;
using internal::RouletteSelect;
using internal::SelectOnlookerSources;

TEST(Abc, FitnessFollowsEquation35IncludingNegativeObjectives) {
  EXPECT_DOUBLE_EQ(AbcFitness(0.0), 1.0);
  EXPECT_DOUBLE_EQ(AbcFitness(1.0), 0.5);
  EXPECT_DOUBLE_EQ(AbcFitness(3.0), 0.25);
  EXPECT_DOUBLE_EQ(AbcFitness(-3.0), 4.0);  // 1 + |f|, not 1 / (1 + f) = -0.5
  EXPECT_DOUBLE_EQ(AbcFitness(-0.5), 1.5);
  EXPECT_EQ(AbcFitness(std::numeric_limits<double>::infinity()), 0.0);
  // Lower objective, higher fitness, across the sign change.
  EXPECT_GT(AbcFitness(-1e-3), AbcFitness(0.0));
  EXPECT_GT(AbcFitness(0.0), AbcFitness(1e-3));
}

TEST(Abc, MinimisesAnObjectiveThatIsNegative) {
  // f = |x - 0.2|^2 - 100 <= -100 + ...: every fitness comes from the 1 + |f| branch.
  const testing::ShiftedSphere problem(5, 0.2, -1.0, 1.0, -100.0);
  AbcOptions o = AbcOptions::Paper();
  o.stop.max_iterations = 300;
  const Summary s = AbcSolver(o).Minimize(problem);
  ASSERT_TRUE(s.Ok()) << s.message;
  // Measured: -100 + 2e-8 (seed 1). A broken negative branch leaves it near the start.
  EXPECT_LT(s.best_f, -100.0 + 1e-3);
}

TEST(Abc, RouletteCanPickEverySourceIncludingTheLast) {
  const std::vector<double> equal = {1, 1, 1, 1};
  EXPECT_EQ(RouletteSelect(equal, 0.0), 0);
  EXPECT_EQ(RouletteSelect(equal, 0.26), 1);
  EXPECT_EQ(RouletteSelect(equal, 0.999999), 3);
  EXPECT_EQ(RouletteSelect(equal, std::nextafter(1.0, 0.0)), 3);
  const std::vector<double> last_only = {0, 0, 5};
  for (double u : {0.0, 0.5, std::nextafter(1.0, 0.0)}) EXPECT_EQ(RouletteSelect(last_only, u), 2);
  const std::vector<double> first_only = {1, 0};
  EXPECT_EQ(RouletteSelect(first_only, std::nextafter(1.0, 0.0)), 0);
  const std::vector<double> none = {0, 0, 0};
  EXPECT_EQ(RouletteSelect(none, 0.9), 2);
}

TEST(Abc, OnlookerRulesVisitEveryFoodSource) {
  Rng rng(5);
  const std::vector<double> fitness(20, 0.5);
  std::vector<int> hits(20, 0);
  for (int cycle = 0; cycle < 1000; ++cycle) {
    for (int i : SelectOnlookerSources(OnlookerRule::kRoulette, fitness, 20, rng)) ++hits[i];
  }
  for (int i = 0; i < 20; ++i) {
    EXPECT_GT(hits[i], 800) << "source " << i;  // expected 1000 each
    EXPECT_LT(hits[i], 1200) << "source " << i;
  }
  // Karaboga's sweep with equal fitness (p = 1): sources in order, wrapping around.
  std::vector<int> expected;
  for (int r = 0; r < 2; ++r) {
    for (int i = 0; i < 20; ++i) expected.push_back(i);
  }
  EXPECT_EQ(SelectOnlookerSources(OnlookerRule::kSweep, fitness, 40, rng), expected);

  // End to end on a plateau: onlookers reached all 20 sources.
  const testing::ConstantProblem plateau(3, 1.0);
  for (OnlookerRule rule : {OnlookerRule::kRoulette, OnlookerRule::kSweep}) {
    AbcOptions o;
    o.onlooker_rule = rule;
    o.stop.max_iterations = 20;
    const Summary s = AbcSolver(o).Minimize(plateau);
    EXPECT_EQ(s.counters.at("onlooker_sources_visited"), 20);
    EXPECT_EQ(s.counters.at("onlooker_visits"), 20 * 20);
  }
}

TEST(Abc, AbandonmentCounterSendsScouts) {
  const testing::ConstantProblem plateau(3, 1.0);
  AbcOptions o;
  o.stop.max_iterations = 10;
  o.limit = 5;
  o.accept_equal = false;  // every trial on the plateau fails and counts
  o.max_scouts_per_cycle = 1;
  Summary s = AbcSolver(o).Minimize(plateau);
  ASSERT_TRUE(s.Ok()) << s.message;
  // One employed trial per source and cycle, onlookers on top: counters reach 5 by cycle 5
  // at the latest, after which one source per cycle is abandoned.
  ASSERT_TRUE(s.counters.count("scouts"));
  EXPECT_GE(s.counters.at("scouts"), 6);
  EXPECT_LE(s.counters.at("scouts"), 10);
  // Scout evaluations are counted: 20 initial + 10 cycles * (20 + 20) + scouts.
  EXPECT_EQ(s.evaluations, 20 + 10 * 40 + s.counters.at("scouts"));

  o.max_scouts_per_cycle = 0;  // every exhausted source
  s = AbcSolver(o).Minimize(plateau);
  EXPECT_GT(s.counters.at("scouts"), 10);

  o.accept_equal = true;  // the paper's text: ties replace the source and reset the counter
  s = AbcSolver(o).Minimize(plateau);
  EXPECT_EQ(s.counters.count("scouts"), 0u);

  o.accept_equal = false;
  o.limit = 0;  // automatic: 40 * 3 / 2 = 60 trials, never reached in 10 cycles
  s = AbcSolver(o).Minimize(plateau);
  EXPECT_EQ(s.counters.at("limit"), 60);
  EXPECT_EQ(s.counters.count("scouts"), 0u);
}

TEST(Abc, SphereN10ReachesItsThreshold) {
  const Sphere problem(10);
  struct Case {
    const char* label;
    AbcOptions options;
    double threshold;
  };
  // Paper: 100 cycles, 4,020 evaluations; 15 seeds: median 1.2e-3, worst 5.8e-3.
  // Kinetune at the same 4,000 evaluations: median 8.9e-4, worst 2.0e-2.
  AbcOptions kinetune = AbcOptions::Kinetune();
  kinetune.stop.max_iterations = 0;
  kinetune.stop.max_evaluations = 4000;
  const Case cases[] = {{"abc paper", AbcOptions::Paper(), 0.1}, {"abc kinetune", kinetune, 0.2}};
  for (const Case& c : cases) {
    for (std::uint64_t seed : {1, 2, 3}) {
      AbcOptions o = c.options;
      o.seed = seed;
      const Summary s = AbcSolver(o).Minimize(problem);
      ASSERT_TRUE(s.Ok()) << s.message;
      EXPECT_LT(s.best_f, c.threshold) << c.label << " seed " << seed;
    }
  }
}

}  // namespace
}  // namespace kinetune::solvers

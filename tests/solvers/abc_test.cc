// ABC details (eq. 34-37) that are easy to get wrong, and Sphere quality.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/benchmarks.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

using internal::AbcFitness;
using internal::RankWeights;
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

TEST(Abc, RankWeightsAreLinearInTheRankAndScaleFree) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(RankWeights(std::vector<double>{3.0, 1.0, 2.0, inf}),
            (std::vector<double>{2, 4, 3, 1}));
  // Ties: the earlier source ranks first. Only the order matters, not the scale of f.
  EXPECT_EQ(RankWeights(std::vector<double>{1e-3, 1e-3, 5e-4}), (std::vector<double>{2, 1, 3}));
  EXPECT_EQ(RankWeights(std::vector<double>{1e3, 1e3, 5e2}), (std::vector<double>{2, 1, 3}));
}

TEST(Abc, OnlookerRuleBestSendsEveryOnlookerToTheBestSource) {
  Rng rng(3);
  const std::vector<double> fitness = {0.2, 0.9, 0.5, 0.9};
  EXPECT_EQ(SelectOnlookerSources(OnlookerRule::kBest, fitness, 5, rng),
            (std::vector<int>{1, 1, 1, 1, 1}));  // the first of the equal best
  // End to end: with 5 sources and 5 onlookers per cycle, the best source gets them all.
  const Sphere problem(4);
  AbcOptions o = AbcOptions::Paper();
  o.food_sources = 5;
  o.onlooker_rule = OnlookerRule::kBest;
  o.stop.max_iterations = 30;
  const Summary s = AbcSolver(o).Minimize(problem);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.counters.at("onlooker_visits"), 30 * 5);
  EXPECT_LE(s.counters.at("onlooker_sources_visited"), 5);
}

// The minimum number of coordinates in which each point evaluated after the initial colony
// differs from an earlier evaluated point (its source is one of them).
std::vector<int> ChangedCoordinates(const std::vector<std::vector<double>>& points, int initial) {
  std::vector<int> changed;
  for (std::size_t p = initial; p < points.size(); ++p) {
    int best = static_cast<int>(points[p].size());
    for (std::size_t q = 0; q < p; ++q) {
      int d = 0;
      for (std::size_t m = 0; m < points[p].size(); ++m) d += points[p][m] != points[q][m];
      best = std::min(best, d);
    }
    changed.push_back(best);
  }
  return changed;
}

TEST(Abc, ModificationRateChangesSeveralCoordinatesPerCandidate) {
  // The colony starts in [-1, 1]^20 inside the box [-10, 10]^20 and phi_max = 0.1 keeps the
  // steps short, so no coordinate is clipped (two clipped candidates could coincide).
  const testing::ShiftedSphere inner(20, 0.3, -10.0, 10.0);
  Rng rng(11);
  std::vector<std::vector<double>> colony(20, std::vector<double>(20));
  for (auto& x : colony) {
    for (double& v : x) v = Uniform(rng, -1.0, 1.0);
  }
  for (double mr : {0.0, 0.5}) {
    const testing::RecordingProblem problem(inner);
    AbcOptions o = AbcOptions::Paper();
    o.parallel = false;
    o.modification_rate = mr;
    o.phi_max = 0.1;
    o.stop.max_iterations = 10;
    const Summary s = AbcSolver(o).Minimize(problem, Start::Population(colony));
    ASSERT_TRUE(s.Ok()) << s.message;
    const std::vector<int> changed = ChangedCoordinates(problem.points(), o.food_sources);
    ASSERT_EQ(changed.size(), 10u * 40u);
    double mean = 0;
    for (int c : changed) {
      EXPECT_GE(c, 1);
      if (mr == 0.0) {
        EXPECT_EQ(c, 1);  // eq. 36: exactly one coordinate
      }
      mean += c;
    }
    mean /= static_cast<double>(changed.size());
    if (mr > 0.0) {
      EXPECT_GT(mean, 7.0);  // expected 20 * 0.5 = 10
      EXPECT_LT(mean, 13.0);
    }
  }
}

TEST(Abc, AdaptiveStepsMoveAColonyWhosePartnerStepsAreZero) {
  // All food sources at one point: eq. 36's step phi (x_ij - x_kj) is exactly zero, so the
  // paper's ABC cannot move at all; the adaptive step (a fraction of the box) can.
  const testing::ShiftedSphere problem(6, 0.25, -1.0, 1.0);
  const std::vector<double> x0(6, -0.5);
  const Start start = Start::Population(std::vector<std::vector<double>>(20, x0));
  AbcOptions o = AbcOptions::Paper();
  o.stop.max_iterations = 50;
  const Summary frozen = AbcSolver(o).Minimize(problem, start);
  ASSERT_TRUE(frozen.Ok()) << frozen.message;
  EXPECT_EQ(frozen.best_f, frozen.initial_f);
  o.step_rule = AbcStepRule::kAdaptive;
  const Summary moving = AbcSolver(o).Minimize(problem, start);
  ASSERT_TRUE(moving.Ok()) << moving.message;
  // Measured 3.0e-3 (seed 1; seeds 1-5 at most 1.9e-2) from 3.375: the threshold, 3.4e-2,
  // only says "moves and converges".
  EXPECT_LT(moving.best_f, 1e-2 * moving.initial_f);
}

TEST(Abc, KeepBestSourceNeverAbandonsTheBest) {
  // A plateau with strict acceptance: every trial fails, every counter reaches the limit.
  const testing::ConstantProblem inner(3, 1.0);
  for (bool keep : {false, true}) {
    const testing::RecordingProblem problem(inner);
    AbcOptions o = AbcOptions::Paper();
    o.parallel = false;
    o.accept_equal = false;
    o.limit = 5;
    o.max_scouts_per_cycle = 0;
    o.keep_best_source = keep;
    o.stop.max_iterations = 20;
    const Summary s = AbcSolver(o).Minimize(problem);
    ASSERT_TRUE(s.Ok()) << s.message;
    EXPECT_GT(s.counters.at("scouts"), 0);
    // Equal values: the best is the first source, which keeps its initial point only if kept.
    const std::vector<double> first = problem.points().front();
    const bool still_there =
        std::find(s.population.begin(), s.population.end(), first) != s.population.end();
    EXPECT_EQ(still_there, keep);
  }
}

TEST(Abc, SphereN10ReachesItsThreshold) {
  const Sphere problem(10);
  struct Case {
    const char* label;
    AbcOptions options;
    double threshold;
  };
  // Paper: 100 cycles, 4,020 evaluations; 15 seeds: median 1.2e-3, worst 5.8e-3.
  // Kinetune at the same 4,000 evaluations: median 3.8e-6, worst 2.4e-4 (explore --problems
  // sphere-10 --set solver=abc --set preset=kinetune --set max_iterations=0
  // --set max_evaluations=4000).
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

// Firefly / crossover firefly details (eq. 27-33) and Sphere quality.

#include <gtest/gtest.h>

#include <cmath>

#include "kinetune/solvers/benchmarks.h"
#include "kinetune/solvers/firefly.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

TEST(Firefly, CrossoverCoefficientDecaysWithTheIteration) {
  // Eq. 32: a = delta * alpha^t; for a fixed delta it shrinks geometrically.
  for (double delta : {0.1, 0.5, 1.0}) {
    double previous = FireflySolver::CrossoverCoefficient(0.97, 1, delta);
    EXPECT_DOUBLE_EQ(previous, delta * 0.97);
    for (int t = 2; t <= 100; ++t) {
      const double a = FireflySolver::CrossoverCoefficient(0.97, t, delta);
      EXPECT_LT(a, previous);
      EXPECT_GE(a, 0.0);
      EXPECT_LE(a, std::pow(0.97, t));
      previous = a;
    }
  }
  EXPECT_NEAR(FireflySolver::CrossoverCoefficient(0.97, 100, 1.0), 0.0476, 1e-4);
}

TEST(Firefly, AnnealedCrossoverBoundFollowsTheBudgetNotTheIteration) {
  FireflyOptions o = FireflyOptions::PaperCfa();
  EXPECT_DOUBLE_EQ(FireflySolver::CrossoverBound(o, 10, 0.9), std::pow(0.97, 10));
  // Iteration schedule: after 1,000 iterations (20,000 evaluations at S = 20 per generation)
  // the bound is 6e-14 and the crossover returns x_best itself.
  EXPECT_LT(FireflySolver::CrossoverBound(o, 1000, 1.0), 1e-13);
  o.crossover_schedule = CrossoverSchedule::kAnnealed;
  EXPECT_DOUBLE_EQ(FireflySolver::CrossoverBound(o, 1000, 0.0), 1.0);
  EXPECT_NEAR(FireflySolver::CrossoverBound(o, 1000, 1.0), std::pow(0.97, 100), 1e-15);
  EXPECT_EQ(FireflySolver::CrossoverBound(o, 1, 1.0), FireflySolver::CrossoverBound(o, 1000, 1.0));
  EXPECT_NEAR(FireflySolver::CrossoverBound(o, 7, 0.5), std::pow(0.97, 50), 1e-14);
}

TEST(Firefly, PerMoveEvaluationCostsAboutHalfOfSSquaredPerIteration) {
  const Sphere problem(10);
  FireflyOptions o = FireflyOptions::PaperCfa();
  const Summary s = FireflySolver(o, "cfa").Minimize(problem);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.termination, TerminationReason::kMaxIterations);
  EXPECT_EQ(s.iterations, 100);
  // S = 20: one evaluation per (i, brighter j) pair, S(S-1)/2 = 190 when brightness is a
  // strict order, plus the best firefly's crossover. Measured: 191.0 per iteration.
  const double per_iteration = static_cast<double>(s.evaluations - 20) / s.iterations;
  EXPECT_GT(per_iteration, 150.0);
  EXPECT_LE(per_iteration, 20.0 * 20.0);
  // The crossover fired for the firefly with no brighter one, once per iteration (or more
  // on ties), and attraction moves make up the rest.
  EXPECT_GE(s.counters.at("crossover_moves"), s.iterations);
  EXPECT_EQ(s.counters.at("crossover_moves") + s.counters.at("attraction_moves"),
            s.evaluations - 20);

  o.evaluation = FireflyEvaluation::kPerGeneration;
  const Summary g = FireflySolver(o, "cfa").Minimize(problem);
  EXPECT_EQ(g.evaluations, 20 + 100 * 20);
}

TEST(Firefly, EuclideanAttractionVanishesIn189DimensionsNormalizedDoesNot) {
  // Why the attraction must be normalised: r^2 between random points of [-1, 1]^189 is ~126, so
  // beta0 exp(-r^2) ~ 1e-55 and, without the random step, no firefly moves at all.
  const testing::ShiftedSphere problem(189, 0.0, -1.0, 1.0);
  FireflyOptions o = FireflyOptions::Paper();
  o.alpha = 0.0;
  o.stop.max_iterations = 5;
  const Summary frozen = FireflySolver(o).Minimize(problem);
  ASSERT_TRUE(frozen.Ok()) << frozen.message;
  EXPECT_EQ(frozen.best_f, frozen.initial_f);

  o.distance = FireflyDistance::kNormalized;
  const Summary moving = FireflySolver(o).Minimize(problem);
  EXPECT_LT(moving.best_f, 0.8 * moving.initial_f);
}

TEST(Firefly, CrossoverBestLeavesTheBestWhereItIsCrossoverMateMovesIt) {
  // The paper's CFA: the firefly with no brighter one is the best, and a x + (1 - a) x_best
  // with x = x_best changes nothing. The mate variant searches, keeping only improvements.
  const Sphere problem(5);
  FireflyOptions o = FireflyOptions::KinetuneCfa();
  o.stop.max_iterations = 50;
  const Summary s = FireflySolver(o, "cfa").Minimize(problem);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_GT(s.counters.at("crossover_moves"), 0);
  EXPECT_GT(s.counters.at("crossover_accepted"), 0);
  EXPECT_LE(s.counters.at("crossover_accepted"), s.counters.at("crossover_moves"));
}

// Sphere n = 10 (box +-100) within the stated budgets, three seeds each. Thresholds are set
// from 15-seed measurements (see each case) with a wide margin.
struct SphereCase {
  const char* label;
  FireflyOptions options;
  double threshold;
};

TEST(Firefly, SphereN10ReachesItsThreshold) {
  const Sphere problem(10);
  FireflyOptions fa_paper = FireflyOptions::Paper();        // 100 it., ~19,100 evals
  FireflyOptions cfa_paper = FireflyOptions::PaperCfa();    // 100 it., ~19,100 evals
  FireflyOptions fa_kt = FireflyOptions::Kinetune();
  FireflyOptions cfa_kt = FireflyOptions::KinetuneCfa();
  for (FireflyOptions* o : {&fa_kt, &cfa_kt}) {
    o->stop.max_iterations = 0;
    o->stop.max_evaluations = 4000;
  }
  const SphereCase cases[] = {
      // Paper reading: the unscaled random step (alpha 0.2 on a box of width 200) and the
      // vanishing attraction leave the swarm nearly where it started: 15 seeds gave median
      // 1.6e4, worst 2.6e4 (random points average 3.3e4). The threshold only says "improves".
      {"firefly paper", fa_paper, 3.2e4},
      {"cfa paper", cfa_paper, 3.2e4},
      // Kinetune, 4,000 evaluations: measured median 3.6e-4, worst 9.3e-4 (FA) and median
      // 4.4e-4, worst 7.7e-4 (CFA).
      {"firefly kinetune", fa_kt, 0.05},
      {"cfa kinetune", cfa_kt, 0.05},
  };
  for (const SphereCase& c : cases) {
    for (std::uint64_t seed : {1, 2, 3}) {
      FireflyOptions o = c.options;
      o.seed = seed;
      const Summary s = FireflySolver(o).Minimize(problem);
      ASSERT_TRUE(s.Ok()) << s.message;
      EXPECT_LT(s.best_f, c.threshold) << c.label << " seed " << seed;
      EXPECT_LT(s.best_f, s.initial_f) << c.label << " seed " << seed;
    }
  }
}

}  // namespace
}  // namespace kinetune::solvers

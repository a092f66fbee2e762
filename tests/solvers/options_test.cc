// Options as data: the registry, presets, key/value configuration and validation messages.

#include <gtest/gtest.h>

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/benchmarks.h"
#include "kinetune/solvers/cfa_abc.h"
#include "kinetune/solvers/firefly.h"
#include "kinetune/solvers/registry.h"

namespace kinetune::solvers {
namespace {

TEST(Registry, BuildsEverySolverByNameAndListsTheValidOnes) {
  for (const std::string& name : SolverNames()) {
    std::string error;
    for (const char* preset : {"paper", "kinetune"}) {
      const auto solver = MakeSolver(name, {{"preset", std::string(preset)}}, &error);
      ASSERT_NE(solver, nullptr) << error;
      EXPECT_EQ(solver->Name(), name);
      std::string why;
      EXPECT_TRUE(solver->IsValid(&why)) << why;
      EXPECT_FALSE(SolverOptionDocs(name).empty());
    }
  }
  std::string error;
  EXPECT_EQ(MakeSolver("pso", {}, &error), nullptr);
  EXPECT_NE(error.find("'pso'"), std::string::npos);
  EXPECT_NE(error.find("abc, cfa, cfa_abc, firefly"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("abc", {{"preset", std::string("fast")}}, &error), nullptr);
  EXPECT_NE(error.find("kinetune, paper"), std::string::npos) << error;
}

TEST(Registry, SetsOptionsFromAKeyValueMap) {
  std::string error;
  const auto solver = MakeSolver("cfa",
                                 {{"gamma", 0.5},
                                  {"population_size", 12.0},
                                  {"bound_handling", std::string("reflect")},
                                  {"parallel", false},
                                  {"seed", 77.0}},
                                 &error);
  ASSERT_NE(solver, nullptr) << error;
  const auto* cfa = dynamic_cast<const FireflySolver*>(solver.get());
  ASSERT_NE(cfa, nullptr);
  EXPECT_EQ(cfa->options().gamma, 0.5);
  EXPECT_EQ(cfa->options().population_size, 12);
  EXPECT_EQ(cfa->options().bound_handling, BoundHandling::kReflect);
  EXPECT_FALSE(cfa->options().parallel);
  EXPECT_EQ(cfa->options().seed, 77u);
  EXPECT_EQ(cfa->options().no_brighter_move, NoBrighterMove::kCrossoverBest);  // "cfa" paper
  // The echo holds every field with the values set.
  const OptionMap echoed = solver->GetOptions();
  EXPECT_EQ(std::get<double>(echoed.at("gamma")), 0.5);
  EXPECT_EQ(std::get<std::string>(echoed.at("bound_handling")), "reflect");
  EXPECT_EQ(echoed.size(), FireflyOptions::Table().size());
  // And rebuilding from the echo gives the same options.
  const auto again = MakeSolver("cfa", echoed, &error);
  ASSERT_NE(again, nullptr) << error;
  EXPECT_EQ(again->GetOptions(), echoed);
}

TEST(Registry, NestedKeysConfigureTheStagesOfTheHybrid) {
  std::string error;
  const auto solver = MakeSolver(
      "cfa_abc", {{"cfa.gamma", 2.0}, {"abc.limit", 7.0}, {"max_evaluations", 5000.0}}, &error);
  ASSERT_NE(solver, nullptr) << error;
  const auto* hybrid = dynamic_cast<const CfaAbcSolver*>(solver.get());
  ASSERT_NE(hybrid, nullptr);
  EXPECT_EQ(hybrid->options().cfa.gamma, 2.0);
  EXPECT_EQ(hybrid->options().abc.limit, 7);
  EXPECT_EQ(hybrid->options().stop.max_evaluations, 5000);
  // The composite owns the seed: a stage seed is an unknown key.
  EXPECT_EQ(MakeSolver("cfa_abc", {{"cfa.seed", 3.0}}, &error), nullptr);
  EXPECT_NE(error.find("unknown option 'cfa.seed'"), std::string::npos) << error;
}

TEST(Registry, RejectsUnknownKeysWrongTypesAndInvalidValues) {
  std::string error;
  EXPECT_EQ(MakeSolver("firefly", {{"gama", 1.0}}, &error), nullptr);
  EXPECT_NE(error.find("FireflyOptions: unknown option 'gama'"), std::string::npos) << error;
  EXPECT_NE(error.find("gamma"), std::string::npos) << "the valid keys are listed";

  EXPECT_EQ(MakeSolver("abc", {{"limit", std::string("ten")}}, &error), nullptr);
  EXPECT_NE(error.find("AbcOptions::limit expects an integer"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("abc", {{"limit", 2.5}}, &error), nullptr);
  EXPECT_NE(error.find("2.5"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("abc", {{"onlooker_rule", std::string("greedy")}}, &error), nullptr);
  EXPECT_NE(error.find("roulette, sweep"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("abc", {{"accept_equal", 1.0}}, &error), nullptr);
  EXPECT_NE(error.find("true or false"), std::string::npos) << error;

  EXPECT_EQ(MakeSolver("firefly", {{"gamma", -1.0}}, &error), nullptr);
  EXPECT_EQ(error, "FireflyOptions::gamma = -1; must be > 0");
  EXPECT_EQ(MakeSolver("cfa_abc", {{"abc.phi_max", 0.0}}, &error), nullptr);
  EXPECT_NE(error.find("CfaAbcOptions::abc.phi_max = 0; must be > 0"), std::string::npos)
      << error;
}

TEST(Options, MessagesNameStructFieldValueAndRule) {
  FireflyOptions f;
  std::string why;
  EXPECT_TRUE(f.IsValid(&why)) << why;
  f.crossover_base = 1.5;
  EXPECT_FALSE(f.IsValid(&why));
  EXPECT_EQ(why, "FireflyOptions::crossover_base = 1.5; must be in (0, 1]");
  f = FireflyOptions{};
  f.beta_min = 2.0;
  EXPECT_FALSE(f.IsValid(&why));
  EXPECT_EQ(why, "FireflyOptions::beta_min = 2; must be <= beta0 = 1");
  f = FireflyOptions{};
  f.stop.max_evaluations = -3;
  EXPECT_FALSE(f.IsValid(&why));
  EXPECT_EQ(why, "FireflyOptions::max_evaluations = -3; must be >= 0");

  AbcOptions a;
  a.scout_radius = -0.1;
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_EQ(why, "AbcOptions::scout_radius = -0.1; must be > 0");
  a = AbcOptions{};
  a.stop.target_f = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_NE(why.find("AbcOptions::target_f"), std::string::npos) << why;
}

TEST(Presets, PaperDefaultsFollowTable3AndThePresetContract) {
  const FireflyOptions fa = FireflyOptions::Paper();
  EXPECT_EQ(fa.population_size, 20);
  EXPECT_EQ(fa.stop.max_iterations, 100);
  EXPECT_EQ(fa.beta0, 1.0);
  EXPECT_EQ(fa.gamma, 1.0);
  EXPECT_EQ(fa.evaluation, FireflyEvaluation::kPerMove);
  EXPECT_EQ(fa.distance, FireflyDistance::kEuclidean);
  EXPECT_EQ(fa.step_scale, FireflyStepScale::kAbsolute);
  EXPECT_EQ(fa.no_brighter_move, NoBrighterMove::kRandomWalk);
  EXPECT_EQ(FireflyOptions::PaperCfa().no_brighter_move, NoBrighterMove::kCrossoverBest);

  const AbcOptions abc = AbcOptions::Paper();
  EXPECT_EQ(abc.food_sources, 20);
  EXPECT_EQ(abc.stop.max_iterations, 100);
  EXPECT_EQ(abc.EffectiveLimit(189), 40 * 189 / 2);  // colony * dimension / 2
  EXPECT_EQ(abc.onlooker_rule, OnlookerRule::kRoulette);
  EXPECT_EQ(abc.scout_rule, ScoutRule::kRandom);

  const CfaAbcOptions hybrid = CfaAbcOptions::Paper();
  EXPECT_EQ(hybrid.cfa.no_brighter_move, NoBrighterMove::kCrossoverBest);
  EXPECT_EQ(hybrid.cfa.stop.max_iterations, 100);
  EXPECT_EQ(hybrid.abc.stop.max_iterations, 100);
  std::string why;
  EXPECT_TRUE(hybrid.IsValid(&why)) << why;
  EXPECT_TRUE(CfaAbcOptions::Kinetune().IsValid(&why)) << why;
  EXPECT_EQ(CfaAbcOptions::Kinetune().stop.max_evaluations, 23000);
}

}  // namespace
}  // namespace kinetune::solvers

// The pagmo adapters beyond the conformance suite: the registry and option errors, quality on
// Sphere-10, pagmo itself as the oracle of the evaluation bridge (the same initial population
// and seed through the adapter and through pagmo directly give the same result), the batch path.

#include "kinetune/solvers/pagmo_solvers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <string>
#include <vector>

#include "kinetune/solvers/benchmarks.h"
#include "kinetune/solvers/random.h"
#include "kinetune/solvers/registry.h"
#include "test_problems.h"

namespace kinetune::solvers {
namespace {

const std::vector<std::string> kNames = {"pagmo_abc",   "pagmo_de",  "pagmo_sade", "pagmo_pso",
                                         "pagmo_cmaes", "pagmo_sga", "pagmo_xnes"};

TEST(PagmoRegistry, EverySolverIsRegisteredWithDocs) {
  const std::vector<std::string> names = SolverNames();
  for (const std::string& name : kNames) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
    EXPECT_FALSE(SolverOptionDocs(name).empty()) << name;
    std::string error;
    const auto solver = MakeSolver(name, {{"max_evaluations", 100.0}}, &error);
    ASSERT_NE(solver, nullptr) << name << ": " << error;
    EXPECT_EQ(solver->Name(), name);
  }
}

TEST(PagmoRegistry, BadOptionsNameTheFieldAndTheAllowedValues) {
  std::string error;
  EXPECT_EQ(MakeSolver("pagmo_de", {{"CR", 1.5}}, &error), nullptr);
  EXPECT_NE(error.find("PagmoDeOptions::CR = 1.5; must be in [0, 1]"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("pagmo_sga", {{"crossover", std::string("twopoint")}}, &error), nullptr);
  EXPECT_NE(error.find("crossover"), std::string::npos) << error;
  EXPECT_NE(error.find("exponential, binomial, single, sbx"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("pagmo_cmaes", {{"cc", 2.0}}, &error), nullptr);
  EXPECT_NE(error.find("must be -1 (automatic) or in [0, 1]"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("pagmo_pso", {{"speed", 1.0}}, &error), nullptr);
  EXPECT_NE(error.find("unknown option 'speed'"), std::string::npos) << error;
  EXPECT_NE(error.find("neighb_type"), std::string::npos) << error;  // the valid keys are listed
  EXPECT_EQ(MakeSolver("pagmo_sade", {{"population_size", 6.0}}, &error), nullptr);
  EXPECT_NE(error.find("PagmoSadeOptions::population_size = 6; must be >= 7"), std::string::npos)
      << error;
  EXPECT_EQ(MakeSolver("pagmo_sga", {{"crossover", std::string("sbx")}, {"population_size", 21.0}},
                       &error),
            nullptr);
  EXPECT_NE(error.find("even"), std::string::npos) << error;
  EXPECT_EQ(MakeSolver("pagmo_abc", {{"preset", std::string("fast")}}, &error), nullptr);
  EXPECT_NE(error.find("valid presets: kinetune, paper"), std::string::npos) << error;
}

// Sphere-10 on [-100, 100]^10 (f = 3.3e4 at a typical random point), 20,000 evaluations, seed 7.
// Measured once with this exact configuration (docs/pagmo.md); each bound is about 10x the
// measured value, so a broken bridge (lost evaluations, a wrong population) fails by orders of
// magnitude while a harmless change of floating-point order does not.
struct SphereCase {
  std::string name;
  double measured;
};

TEST(PagmoQuality, EachSolverReachesSphere10BelowItsMeasuredBound) {
  const Sphere problem(10);
  const std::vector<SphereCase> cases = {
      // Measured (build-pagmo, Release, gcc 12, pagmo 2.18): the printed best_f of this test.
      {"pagmo_abc", 2.53e-08}, {"pagmo_de", 3.81e-17},    {"pagmo_sade", 1.93e-38},
      {"pagmo_pso", 1.24e-28}, {"pagmo_cmaes", 3.32e-83}, {"pagmo_sga", 0.794},
      {"pagmo_xnes", 1.00e-13}};
  for (const SphereCase& c : cases) {
    std::string error;
    const auto solver = MakeSolver(
        c.name, {{"max_evaluations", 20000.0}, {"max_iterations", 0.0}, {"seed", 7.0}}, &error);
    ASSERT_NE(solver, nullptr) << error;
    const Summary s = solver->Minimize(problem);
    ASSERT_TRUE(s.Ok()) << c.name << ": " << s.message;
    EXPECT_EQ(s.evaluations, 20000);
    std::printf("[ sphere10 ] %-12s best_f = %.6g\n", c.name.c_str(), s.best_f);
    EXPECT_LT(s.best_f, 10.0 * c.measured) << c.name;
  }
}

// A plain pagmo UDP for the oracle runs.
struct PlainSphere {
  int n = 10;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    double s = 0.0;
    for (double v : x) s += v * v;
    return {s};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(n, -100.0), pagmo::vector_double(n, 100.0)};
  }
};

// kinetune's initial population for a seed: eq. 34 samples from the run's engine.
pagmo::population KinetunePopulation(int size, std::uint64_t seed) {
  const PlainSphere udp;
  pagmo::population pop{pagmo::problem{udp}, 0u, 1u};
  Rng rng(seed);
  for (int i = 0; i < size; ++i) {
    pagmo::vector_double x(udp.n);
    for (double& v : x) v = Uniform(rng, -100.0, 100.0);
    pop.push_back(x, udp.fitness(x));
  }
  return pop;
}

TEST(PagmoOracle, AdapterBeeColonyEqualsPagmoOnTheSameStart) {
  const int np = 20;
  const unsigned generations = 150;
  const std::uint64_t seed = 11;
  pagmo::algorithm direct{pagmo::bee_colony(generations, 20u, static_cast<unsigned>(seed))};
  const pagmo::population out = direct.evolve(KinetunePopulation(np, seed));

  PagmoAbcOptions o;
  o.seed = seed;
  o.stop.max_iterations = 0;
  o.stop.max_evaluations = np + 2 * np * generations;
  const Summary s = PagmoAbcSolver(o).Minimize(Sphere(10));
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.iterations, static_cast<int>(generations));
  EXPECT_EQ(s.best_f, out.champion_f()[0]);
  EXPECT_EQ(s.best_x, out.champion_x());
  // One history record per generation, exactly 2 * population evaluations apart.
  ASSERT_EQ(s.history.size(), generations + 1);
  for (std::size_t i = 1; i < s.history.size(); ++i) {
    EXPECT_EQ(s.history[i].evaluations - s.history[i - 1].evaluations, 2 * np);
  }
}

TEST(PagmoOracle, AdapterDeOneGenerationPerCallEqualsOnePagmoCall) {
  // de keeps no state between generations but its engine, so 100 calls of one generation are
  // the same run as one call of 100.
  const int np = 20;
  const unsigned generations = 100;
  const std::uint64_t seed = 5;
  pagmo::algorithm direct{
      pagmo::de(generations, 0.8, 0.9, 2u, 0.0, 0.0, static_cast<unsigned>(seed))};
  const pagmo::population out = direct.evolve(KinetunePopulation(np, seed));

  PagmoDeOptions o;
  o.seed = seed;
  o.stop.max_iterations = static_cast<int>(generations);
  const Summary s = PagmoDeSolver(o).Minimize(Sphere(10));
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.evaluations, np + np * static_cast<std::int64_t>(generations));
  EXPECT_EQ(s.best_f, out.champion_f()[0]);
}

TEST(PagmoBatch, GenerationalPsoEvaluatesInParallelAndEqualsSerial) {
  const testing::ShiftedSphere inner(8, 0.3, -2.0, 2.0);
  PagmoPsoOptions o;
  o.generational = true;
  o.stop.max_iterations = 0;
  o.stop.max_evaluations = 1234;  // not a multiple of the population: a partial generation
  o.parallel = false;
  const testing::RecordingProblem serial_problem(inner);
  const Summary serial = PagmoPsoSolver(o).Minimize(serial_problem);
  ASSERT_TRUE(serial.Ok()) << serial.message;
  EXPECT_EQ(serial.evaluations, 1234);
  EXPECT_EQ(serial_problem.calls(), 1234);
  o.parallel = true;
  o.threads = 3;
  const Summary parallel = PagmoPsoSolver(o).Minimize(inner);
  EXPECT_EQ(parallel.threads, 3);
  EXPECT_EQ(parallel.best_x, serial.best_x);
  EXPECT_EQ(parallel.best_f, serial.best_f);
  EXPECT_EQ(parallel.history.size(), serial.history.size());
  // The swarm differs from particle-by-particle pso (the global best moves once per generation).
  o.generational = false;
  const Summary sequential = PagmoPsoSolver(o).Minimize(inner);
  EXPECT_NE(sequential.best_x, serial.best_x);
}

TEST(PagmoSeed, SeedsAbove32BitsAreFoldedAndEchoed) {
  PagmoDeOptions o;
  o.seed = (1ULL << 40) + 3;
  const Summary a = PagmoDeSolver(o).Minimize(Sphere(4));
  ASSERT_TRUE(a.Ok()) << a.message;
  EXPECT_EQ(a.seed, o.seed);
  o.seed = 3;  // a different kinetune seed: a different initial population, a different run
  const Summary b = PagmoDeSolver(o).Minimize(Sphere(4));
  EXPECT_NE(a.best_x, b.best_x);
}

TEST(PagmoConvergence, CmaesToleranceExitIsReportedAsConverged) {
  PagmoCmaesOptions o;
  o.ftol = 1e-8;
  o.stop.max_iterations = 0;
  o.stop.max_evaluations = 200000;
  const Summary s = PagmoCmaesSolver(o).Minimize(Sphere(3, 1.0));
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.termination, TerminationReason::kMaxIterations) << s.message;
  EXPECT_NE(s.message.find("converged (pagmo pagmo_cmaes"), std::string::npos) << s.message;
  EXPECT_EQ(s.counters.at("converged"), 1);
  EXPECT_LT(s.evaluations, 200000);
  EXPECT_LT(s.best_f, 1e-6);
}

}  // namespace
}  // namespace kinetune::solvers

// The generation loop shared by the pagmo adapters, the construction of each pagmo algorithm
// from its Options, and the registration. With pagmo_bridge.cc, the only translation units of
// kinetune that include pagmo's headers. Never build them with -march=native: pagmo's cmaes and
// xnes hold Eigen matrices across the library boundary, and Debian's libpagmo is built without
// it (a different alignment of Eigen's fixed-size types crashes).

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/batch_evaluators/member_bfe.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <string>
#include <vector>

#include "kinetune/solvers/pagmo_solvers.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/solvers/registry_helpers.h"
#include "pagmo_bridge.h"

namespace kinetune::solvers {

namespace {

using pagmo_adapter::Bridge;
using pagmo_adapter::ContextProblem;
using pagmo_adapter::EvolveHalted;

// pagmo seeds are 32-bit; seeds below 2^32 pass through unchanged.
unsigned FoldSeed(std::uint64_t seed) { return static_cast<unsigned>(seed ^ (seed >> 32)); }

/// How one pagmo algorithm is driven.
struct AlgorithmPlan {
  /// Builds the algorithm for `generations` generations with this seed.
  std::function<pagmo::algorithm(unsigned generations, unsigned seed)> make;
  int population_size = 0;
  /// Evaluations of one generation, exact for every adapted algorithm (docs/pagmo.md): the
  /// bridge ends kinetune's iterations at these boundaries inside an evolve call.
  std::int64_t evaluations_per_generation = 0;
};

double PopulationBest(const std::vector<double>& f) {
  return f.empty() ? std::numeric_limits<double>::infinity()
                   : *std::min_element(f.begin(), f.end());
}

// Generations the next evolve call may run so that it ends at the stop rules.
unsigned GenerationsForCall(const SolverContext& context, std::int64_t per_generation) {
  std::int64_t g = std::numeric_limits<int>::max();
  const StopCriteria& stop = context.options().stop;
  if (stop.max_iterations > 0)
    g = std::min<std::int64_t>(g, stop.max_iterations - context.iteration());
  if (stop.max_evaluations > 0) {
    const std::int64_t remaining = stop.max_evaluations - context.evaluations();
    // finish_iteration: the generation in which the budget runs out is completed. Otherwise the
    // call ends at the last complete generation; a remainder is run by a further call.
    const std::int64_t whole = stop.finish_iteration
                                   ? (remaining + per_generation - 1) / per_generation
                                   : remaining / per_generation;
    g = std::min(g, whole);
  }
  return static_cast<unsigned>(std::max<std::int64_t>(1, g));
}

// The run is one evolve call of as many generations as the stop rules allow: pagmo keeps part
// of its state inside evolve only (bee_colony's failure counters, pso's positions: its memory
// flag keeps the velocities alone), so one call per generation would not be pagmo's algorithm.
// A second call runs a remainder shorter than a generation (pagmo's adaptation restarts there,
// from the population the first call returned).
void RunPagmo(SolverContext& context, const AlgorithmPlan& plan, const char* name) {
  std::vector<std::vector<double>> x = context.InitialPopulation(plan.population_size);
  std::vector<double> f = context.EvaluateInitial(x);

  Bridge bridge;
  bridge.context = &context;
  bridge.evaluations_per_generation = plan.evaluations_per_generation;
  const unsigned seed = FoldSeed(context.options().seed);
  pagmo::population pop{pagmo::problem{ContextProblem{&bridge}}, 0u, seed};
  for (std::size_t i = 0; i < x.size(); ++i) pop.push_back(x[i], {f[i]});

  std::int64_t calls = 0;
  std::int64_t generations = 0;
  while (!context.stopped()) {
    const unsigned planned = GenerationsForCall(context, plan.evaluations_per_generation);
    // A further call needs a fresh stream: pagmo's engine would restart from its seed.
    const unsigned call_seed = calls == 0 ? seed : static_cast<unsigned>(context.rng()());
    pagmo::algorithm algorithm = plan.make(planned, call_seed);
    bridge.BeginCall();
    bool completed = false;
    try {
      pop = algorithm.evolve(pop);
      completed = true;
    } catch (const EvolveHalted&) {
      // The budget refused an evaluation, or a boundary inside the call stopped the run; what
      // pagmo held of this call's population is lost (the best point is the context's).
    }
    ++calls;
    generations += bridge.generations_in_call;
    if (completed) {
      x = pop.get_x();
      const auto& pf = pop.get_f();
      for (std::size_t i = 0; i < pf.size(); ++i) f[i] = pf[i][0];
    }
    if (bridge.refused && !context.stopped()) {
      // A partial last generation is an iteration of its own, as for the native solvers.
      context.EndIteration(std::min(PopulationBest(f), bridge.generation_best_f));
    } else if (completed && !context.stopped() && bridge.generations_in_call < planned) {
      // pagmo's own ftol/xtol exit (cmaes, xnes) ended the call early.
      context.AddCounter("converged", 1);
      context.Stop(TerminationReason::kMaxIterations,
                   std::string("converged (pagmo ") + name + " ftol/xtol exit)");
    }
  }
  context.AddCounter("pagmo.evolve_calls", calls);
  context.AddCounter("generations", generations);
  context.SetFinalPopulation(std::move(x), std::move(f));
}

std::string CrossoverName(PagmoSgaCrossover c) {
  switch (c) {
    case PagmoSgaCrossover::kBinomial:
      return "binomial";
    case PagmoSgaCrossover::kSingle:
      return "single";
    case PagmoSgaCrossover::kSbx:
      return "sbx";
    case PagmoSgaCrossover::kExponential:
      break;
  }
  return "exponential";
}
std::string MutationName(PagmoSgaMutation m) {
  switch (m) {
    case PagmoSgaMutation::kGaussian:
      return "gaussian";
    case PagmoSgaMutation::kUniform:
      return "uniform";
    case PagmoSgaMutation::kPolynomial:
      break;
  }
  return "polynomial";
}
std::string SelectionName(PagmoSgaSelection s) {
  return s == PagmoSgaSelection::kTruncated ? "truncated" : "tournament";
}

// Each evolve call builds its algorithm afresh (pagmo fixes the generation count at
// construction), so pagmo's memory flag would have nothing to remember.
constexpr bool kMemory = false;
// Samples outside the box are clipped: every evaluated point stays in the box.
constexpr bool kForceBounds = true;

AlgorithmPlan PlanOf(const PagmoAbcOptions& o) {
  AlgorithmPlan p;
  p.make = [o](unsigned gen, unsigned seed) {
    return pagmo::algorithm{pagmo::bee_colony(gen, static_cast<unsigned>(o.limit), seed)};
  };
  p.population_size = o.population_size;
  // Employed bees (the abandoned source's bee skipped) + one scout + population_size onlookers.
  p.evaluations_per_generation = 2 * static_cast<std::int64_t>(o.population_size);
  return p;
}

AlgorithmPlan PlanOf(const PagmoDeOptions& o) {
  AlgorithmPlan p;
  p.make = [o](unsigned gen, unsigned seed) {
    // ftol = xtol = 0: pagmo's exits are off, kinetune's stop rules end the run.
    return pagmo::algorithm{
        pagmo::de(gen, o.F, o.CR, static_cast<unsigned>(o.variant), 0.0, 0.0, seed)};
  };
  p.population_size = o.population_size;
  p.evaluations_per_generation = o.population_size;
  return p;
}

AlgorithmPlan PlanOf(const PagmoSadeOptions& o) {
  AlgorithmPlan p;
  p.make = [o](unsigned gen, unsigned seed) {
    return pagmo::algorithm{pagmo::sade(gen, static_cast<unsigned>(o.variant),
                                        static_cast<unsigned>(o.variant_adptv), 0.0, 0.0, kMemory,
                                        seed)};
  };
  p.population_size = o.population_size;
  p.evaluations_per_generation = o.population_size;
  return p;
}

AlgorithmPlan PlanOf(const PagmoPsoOptions& o) {
  AlgorithmPlan p;
  p.make = [o](unsigned gen, unsigned seed) {
    const auto variant = static_cast<unsigned>(o.variant);
    const auto type = static_cast<unsigned>(o.neighb_type);
    const auto param = static_cast<unsigned>(o.neighb_param);
    if (!o.generational) {
      return pagmo::algorithm{
          pagmo::pso(gen, o.omega, o.eta1, o.eta2, o.max_vel, variant, type, param, kMemory, seed)};
    }
    pagmo::pso_gen swarm(gen, o.omega, o.eta1, o.eta2, o.max_vel, variant, type, param, kMemory,
                         seed);
    // member_bfe calls the UDP's batch_fitness: the context's (parallel, deterministic) batch.
    swarm.set_bfe(pagmo::bfe{pagmo::member_bfe{}});
    return pagmo::algorithm{swarm};
  };
  p.population_size = o.population_size;
  p.evaluations_per_generation = o.population_size;
  return p;
}

AlgorithmPlan PlanOf(const PagmoCmaesOptions& o) {
  AlgorithmPlan p;
  p.make = [o](unsigned gen, unsigned seed) {
    return pagmo::algorithm{pagmo::cmaes(gen, o.cc, o.cs, o.c1, o.cmu, o.sigma0, o.ftol, o.xtol,
                                         kMemory, kForceBounds, seed)};
  };
  p.population_size = o.population_size;
  p.evaluations_per_generation = o.population_size;
  return p;
}

AlgorithmPlan PlanOf(const PagmoSgaOptions& o) {
  AlgorithmPlan p;
  p.make = [o](unsigned gen, unsigned seed) {
    return pagmo::algorithm{pagmo::sga(gen, o.cr, o.eta_c, o.m, o.param_m,
                                       static_cast<unsigned>(o.param_s), CrossoverName(o.crossover),
                                       MutationName(o.mutation), SelectionName(o.selection), seed)};
  };
  p.population_size = o.population_size;
  p.evaluations_per_generation = o.population_size;
  return p;
}

AlgorithmPlan PlanOf(const PagmoXnesOptions& o) {
  AlgorithmPlan p;
  p.make = [o](unsigned gen, unsigned seed) {
    return pagmo::algorithm{pagmo::xnes(gen, o.eta_mu, o.eta_sigma, o.eta_b, o.sigma0, o.ftol,
                                        o.xtol, kMemory, kForceBounds, seed)};
  };
  p.population_size = o.population_size;
  p.evaluations_per_generation = o.population_size;
  return p;
}

template <class O>
std::unique_ptr<Solver> MakePagmo(const OptionMap& options, std::string* error) {
  using namespace registry_helpers;
  std::string preset;
  // Both presets are accepted (studies may name one) and give pagmo's defaults.
  if (!PresetOf(options, O::kName, &preset, error)) return nullptr;
  O o;
  if (!Configure(&o, O::kStructName, options, error)) return nullptr;
  return std::make_unique<PagmoSolver<O>>(o);
}

template <class O>
bool Register() {
  return RegisterSolver(O::kName, MakePagmo<O>, registry_helpers::Docs(O{}));
}

}  // namespace

template <class O>
void PagmoSolver<O>::Run(SolverContext& context) const {
  RunPagmo(context, PlanOf(options_), O::kName);
}

template class PagmoSolver<PagmoAbcOptions>;
template class PagmoSolver<PagmoDeOptions>;
template class PagmoSolver<PagmoSadeOptions>;
template class PagmoSolver<PagmoPsoOptions>;
template class PagmoSolver<PagmoCmaesOptions>;
template class PagmoSolver<PagmoSgaOptions>;
template class PagmoSolver<PagmoXnesOptions>;

bool RegisterPagmoSolvers() {
  static const bool registered = [] {
    bool ok = true;
    ok = Register<PagmoAbcOptions>() && ok;
    ok = Register<PagmoDeOptions>() && ok;
    ok = Register<PagmoSadeOptions>() && ok;
    ok = Register<PagmoPsoOptions>() && ok;
    ok = Register<PagmoCmaesOptions>() && ok;
    ok = Register<PagmoSgaOptions>() && ok;
    ok = Register<PagmoXnesOptions>() && ok;
    return ok;
  }();
  return registered;
}

}  // namespace kinetune::solvers

// Pulled in by every consumer of kinetune::solvers_pagmo (the target's INTERFACE link option
// -u kinetune_solvers_pagmo_registered), so that the registration runs before main().
extern "C" {
extern const bool kinetune_solvers_pagmo_registered;
const bool kinetune_solvers_pagmo_registered = kinetune::solvers::RegisterPagmoSolvers();
}

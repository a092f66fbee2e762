#pragma once
// ESA pagmo2's population methods (Biscani & Izzo, JOSS 5(53) 2020, https://esa.github.io/pagmo2)
// as kinetune solvers: "pagmo_abc" (bee_colony), "pagmo_de", "pagmo_sade", "pagmo_pso",
// "pagmo_cmaes", "pagmo_sga", "pagmo_xnes". This header does not include pagmo.
//
// The kinetune problem is handed to pagmo as a user-defined problem whose fitness (and batch
// fitness) goes through the SolverContext, so kinetune, not pagmo, counts the evaluations: the
// budget, target, time limit, observers and Stop behave exactly as for the native solvers, and an
// evaluation budget means the same thing for both families. The initial population is kinetune's
// (the start's points, then eq. 34 samples from the run's own engine), evaluated as one batch.
//
// One kinetune iteration is one pagmo generation. Evaluations per generation, exact for each
// (docs/pagmo.md): population_size for de, sade, pso, cmaes, sga and xnes; 2 * population_size
// for bee_colony (employed bees + onlookers; its one scout replaces an employed bee's
// evaluation). The run is one pagmo evolve call of as many generations as the stop rules allow,
// whose generation boundaries the bridge finds by counting evaluations (pagmo keeps part of its
// state inside evolve only, so one call per generation would not be pagmo's algorithm); a
// remainder shorter than a generation is a second call, restarted from the population the first
// one returned. When a run stops inside a call (target, time limit, observer), pagmo's last
// population is lost: Summary::population is the one the last complete call returned (the best
// point is kinetune's, always exact). IterationRecord::population_best_f is the best objective
// evaluated in the generation.

#include <memory>
#include <string>

#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::solvers {

/// What every pagmo adapter shares: the population (pagmo's `pop` size) on top of the common
/// options. The pagmo seed is the kinetune seed folded to 32 bits (seed ^ (seed >> 32)), so seeds
/// below 2^32 pass through unchanged.
struct PagmoOptions : SolverOptions {
  int population_size = 20;  ///< Individuals (bee_colony: food sources), the paper's 20 bees.
};

/// pagmo::bee_colony (Karaboga & Basturk 2007): greedy one-coordinate moves of the employed bees,
/// onlookers placed by a sweep with probabilities fit_i / sum fit, and at most one scout per
/// generation (the source with the most failures, once they reach `limit`).
struct PagmoAbcOptions : PagmoOptions {
  static constexpr const char* kName = "pagmo_abc";
  static constexpr const char* kStructName = "PagmoAbcOptions";
  int limit = 20;  ///< Failures before a source is abandoned (pagmo's default 20).

  PagmoAbcOptions() { stop.max_iterations = 100; }
  bool IsValid(std::string* why) const;
  static const OptionTable<PagmoAbcOptions>& Table();
};

/// pagmo::de (Storn & Price 1997): variant 1..10 (pagmo's numbering, 2 = rand/1/exp).
struct PagmoDeOptions : PagmoOptions {
  static constexpr const char* kName = "pagmo_de";
  static constexpr const char* kStructName = "PagmoDeOptions";
  double F = 0.8;   ///< Weight of the difference vector, in [0, 2].
  double CR = 0.9;  ///< Crossover probability, in [0, 1].
  int variant = 2;  ///< Mutation variant, 1..10.

  PagmoDeOptions() { stop.max_iterations = 100; }
  bool IsValid(std::string* why) const;
  static const OptionTable<PagmoDeOptions>& Table();
};

/// pagmo::sade (self-adaptive DE: jDE of Brest et al. 2006, or iDE of Elsayed et al. 2011).
struct PagmoSadeOptions : PagmoOptions {
  static constexpr const char* kName = "pagmo_sade";
  static constexpr const char* kStructName = "PagmoSadeOptions";
  int variant = 2;        ///< Mutation variant, 1..18.
  int variant_adptv = 1;  ///< 1 = jDE, 2 = iDE.

  PagmoSadeOptions() { stop.max_iterations = 100; }
  bool IsValid(std::string* why) const;
  static const OptionTable<PagmoSadeOptions>& Table();
};

/// pagmo::pso (Poli, Kennedy & Blackwell 2007). `generational` picks pagmo::pso_gen instead: the
/// swarm is moved, then evaluated as one batch (in parallel when enabled), instead of particle
/// after particle.
struct PagmoPsoOptions : PagmoOptions {
  static constexpr const char* kName = "pagmo_pso";
  static constexpr const char* kStructName = "PagmoPsoOptions";
  double omega = 0.7298;  ///< Inertia weight (variants 1-4) or constriction factor (5, 6), [0, 1].
  double eta1 = 2.05;     ///< Social component, [0, 4].
  double eta2 = 2.05;     ///< Cognitive component, [0, 4].
  double max_vel = 0.5;   ///< Largest velocity, fraction of the box width, (0, 1].
  int variant = 5;        ///< 1..6 (5 = canonical constriction, Clerc & Kennedy).
  int neighb_type = 2;    ///< 1 gbest, 2 lbest, 3 von Neumann, 4 adaptive random.
  int neighb_param = 4;   ///< lbest: neighbours; adaptive random: largest out-degree.
  bool generational = false;

  PagmoPsoOptions() { stop.max_iterations = 100; }
  bool IsValid(std::string* why) const;
  static const OptionTable<PagmoPsoOptions>& Table();
};

/// pagmo::cmaes (Hansen 2006). Samples are always
/// clipped to the box (pagmo's force_bounds = true): every evaluated point stays in the box, as
/// for every kinetune solver. -1 = pagmo's automatic value for cc, cs, c1, cmu.
struct PagmoCmaesOptions : PagmoOptions {
  static constexpr const char* kName = "pagmo_cmaes";
  static constexpr const char* kStructName = "PagmoCmaesOptions";
  double cc = -1.0;
  double cs = -1.0;
  double c1 = -1.0;
  double cmu = -1.0;
  double sigma0 = 0.5;  ///< Initial step, fraction of the box width, (0, 1].
  /// pagmo's own exits (spread of the population in f, length of a step in x). 0 = off, so that
  /// only kinetune's stop rules end a run (pagmo's default is 1e-6); a run that pagmo ends this way
  /// stops with max_iterations, message "converged (pagmo ...)" and counter "converged" = 1.
  double ftol = 0.0;
  double xtol = 0.0;

  PagmoCmaesOptions() { stop.max_iterations = 100; }
  bool IsValid(std::string* why) const;
  static const OptionTable<PagmoCmaesOptions>& Table();
};

enum class PagmoSgaCrossover { kExponential, kBinomial, kSingle, kSbx };
enum class PagmoSgaMutation { kPolynomial, kGaussian, kUniform };
enum class PagmoSgaSelection { kTournament, kTruncated };

/// pagmo::sga: selection, crossover, mutation, then the best population_size of parents and
/// children (pure elitism).
struct PagmoSgaOptions : PagmoOptions {
  static constexpr const char* kName = "pagmo_sga";
  static constexpr const char* kStructName = "PagmoSgaOptions";
  double cr = 0.9;       ///< Crossover probability, [0, 1].
  double eta_c = 1.0;    ///< sbx distribution index, [1, 100].
  double m = 0.02;       ///< Mutation probability per gene, [0, 1].
  double param_m = 1.0;  ///< polynomial: distribution index [1, 100]; otherwise width [0, 1].
  int param_s = 2;       ///< Tournament size, or how many best the truncated selection uses.
  PagmoSgaCrossover crossover = PagmoSgaCrossover::kExponential;
  PagmoSgaMutation mutation = PagmoSgaMutation::kPolynomial;
  PagmoSgaSelection selection = PagmoSgaSelection::kTournament;

  PagmoSgaOptions() { stop.max_iterations = 100; }
  bool IsValid(std::string* why) const;
  static const OptionTable<PagmoSgaOptions>& Table();
};

/// pagmo::xnes (exponential natural evolution strategies, Glasmachers et al. 2010), samples
/// clipped to the box. -1 = pagmo's automatic
/// value for the learning rates and sigma0.
struct PagmoXnesOptions : PagmoOptions {
  static constexpr const char* kName = "pagmo_xnes";
  static constexpr const char* kStructName = "PagmoXnesOptions";
  double eta_mu = -1.0;
  double eta_sigma = -1.0;
  double eta_b = -1.0;
  double sigma0 = -1.0;
  double ftol = 0.0;  ///< As PagmoCmaesOptions::ftol.
  double xtol = 0.0;

  PagmoXnesOptions() { stop.max_iterations = 100; }
  bool IsValid(std::string* why) const;
  static const OptionTable<PagmoXnesOptions>& Table();
};

/// One pagmo algorithm on the shared Solver interface. Counters: "pagmo.evolve_calls",
/// "generations" (complete ones), "converged" (pagmo's own ftol/xtol exit).
template <class O>
class PagmoSolver final : public Solver {
 public:
  using Options = O;
  explicit PagmoSolver(O options = {}) : options_(std::move(options)) {}

  std::string Name() const override { return O::kName; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  OptionMap GetOptions() const override { return GetOptionFields(options_, O::Table()); }
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override { return std::make_unique<PagmoSolver>(*this); }
  const O& options() const { return options_; }

 protected:
  void Run(SolverContext& context) const override;

 private:
  O options_;
};

using PagmoAbcSolver = PagmoSolver<PagmoAbcOptions>;
using PagmoDeSolver = PagmoSolver<PagmoDeOptions>;
using PagmoSadeSolver = PagmoSolver<PagmoSadeOptions>;
using PagmoPsoSolver = PagmoSolver<PagmoPsoOptions>;
using PagmoCmaesSolver = PagmoSolver<PagmoCmaesOptions>;
using PagmoSgaSolver = PagmoSolver<PagmoSgaOptions>;
using PagmoXnesSolver = PagmoSolver<PagmoXnesOptions>;

extern template class PagmoSolver<PagmoAbcOptions>;
extern template class PagmoSolver<PagmoDeOptions>;
extern template class PagmoSolver<PagmoSadeOptions>;
extern template class PagmoSolver<PagmoPsoOptions>;
extern template class PagmoSolver<PagmoCmaesOptions>;
extern template class PagmoSolver<PagmoSgaOptions>;
extern template class PagmoSolver<PagmoXnesOptions>;

/// Registers the seven pagmo_* solvers with the solver registry (idempotent). Linking
/// kinetune::solvers_pagmo does it before main() runs; the call is there for explicitness.
bool RegisterPagmoSolvers();

}  // namespace kinetune::solvers

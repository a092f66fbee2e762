#pragma once
// Artificial bee colony (Karaboga 2005; paper eq. 34-37).

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kinetune/solvers/bound_handling.h"
#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/random.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::solvers {

/// How onlooker bees pick food sources.
enum class OnlookerRule {
  kRoulette,  ///< Each onlooker draws a source with p_i = fit_i / sum fit (eq. 37). Paper.
  kSweep,     ///< Karaboga's reference code: sweep the sources cyclically, sending an onlooker
              ///< to source i when U < 0.9 fit_i / max fit + 0.1, until all are placed.
  kBest,      ///< Every onlooker works on the best source (the limit of selection pressure):
              ///< the employed bees explore, the onlookers exploit.
};

/// The weights onlookers draw sources with.
enum class OnlookerWeights {
  kFitness,  ///< The fitness of eq. 35. Paper. For f << 1, 1 / (1 + f) is nearly 1 for every
             ///< source (0.998 against 0.99), so the choice is nearly uniform.
  kRank,     ///< Linear ranking: the best of SN sources weighs SN, the worst 1 (scale-free).
};

/// What greedy selection compares.
enum class AbcSelection {
  kFitness,    ///< The fitness of eq. 35 (saturates at 1 for f < ~1e-16). Paper.
  kObjective,  ///< The objective itself (same order for f >= 0, without the saturation).
};

/// Where a scout goes.
enum class ScoutRule {
  kRandom,      ///< A uniform point of the box (eq. 34). Paper.
  kAroundBest,  ///< best + U[-1, 1] scout_radius (upper - lower) per coordinate: a restart
                ///< that keeps what was learnt (useful in high dimension).
};

/// The step a candidate takes in a changed coordinate j of source i.
enum class AbcStepRule {
  kPartner,   ///< phi (x_ij - x_kj), k a random other source (eq. 36). Paper. The step's scale
              ///< is the colony's spread, whatever the landscape needs.
  kAdaptive,  ///< phi sigma_ij (upper_j - lower_j): each source keeps a step per coordinate,
              ///< multiplied by step_expand after a success and by step_shrink after a failure
              ///< (an adaptive coordinate search, in the spirit of Rechenberg's success rule),
              ///< reset to step_initial when a scout replaces the source.
};

/// Whether a phase sees the updates of earlier bees of the same phase.
enum class PhaseUpdate {
  kSequential,   ///< Bee after bee, as in Karaboga's code. Paper.
  kSynchronous,  ///< All candidates of a phase from the positions at its start, evaluated as
                 ///< one batch (in parallel), then greedy selection in bee order.
};

struct AbcOptions : SolverOptions {
  int food_sources = 20;  ///< SN = employed bees ("20 bees" of Table 3).
  int onlookers = 0;      ///< 0 = food_sources (Karaboga).
  /// Abandonment limit ("limit1"); 0 = automatic: round(limit_factor * colony * dimension)
  /// with colony = employed + onlookers.
  int limit = 0;
  double limit_factor = 0.5;     ///< Paper preset: colony * dimension / 2.
  int max_scouts_per_cycle = 1;  ///< Karaboga: one scout per cycle; 0 = every exhausted source.
  /// Greedy selection accepts a candidate as good as the source and resets its counter (the
  /// paper's text, 3.2.3.2: "better than or equal"). false: only strictly better (Karaboga's
  /// code), so plateaus count as failures.
  bool accept_equal = true;
  AbcSelection selection = AbcSelection::kFitness;
  OnlookerRule onlooker_rule = OnlookerRule::kRoulette;
  ScoutRule scout_rule = ScoutRule::kRandom;
  double scout_radius = 0.1;  ///< For kAroundBest, fraction of the box width.
  /// true: the source with the lowest objective is never abandoned (elitist scouts). false: it
  /// is abandoned like any other once its counter reaches the limit (Karaboga; the best point
  /// is kept by the framework either way). Paper false.
  bool keep_best_source = false;
  PhaseUpdate phase_update = PhaseUpdate::kSequential;
  double phi_max = 1.0;       ///< phi ~ U[-phi_max, phi_max] (eq. 36), paper 1.
  /// Coordinates a candidate changes: 0 = exactly one random coordinate (eq. 36, paper); in
  /// (0, 1]: each coordinate with this probability, at least one (the "modification rate" MR of
  /// Akay & Karaboga, Inf. Sci. 192, 2012), with one partner k and phi drawn per coordinate.
  double modification_rate = 0.0;
  /// Gbest guidance (GABC, Zhu & Kwong, Appl. Math. Comput. 217, 2010): each changed coordinate
  /// also moves by psi (best_j - x_ij), psi ~ U[0, gbest_weight], best = the best point so far;
  /// 0 = off (paper).
  double gbest_weight = 0.0;
  AbcStepRule step_rule = AbcStepRule::kPartner;
  double step_initial = 0.25;  ///< Adaptive: initial sigma, fraction of the box width.
  double step_expand = 2.0;    ///< Adaptive: sigma factor after a success.
  double step_shrink = 0.9;    ///< Adaptive: sigma factor after a failure.
  double step_min = 1e-9;      ///< Adaptive: sigma is kept in [step_min, step_max].
  double step_max = 1.0;
  /// false: phi (and psi) drawn for each changed coordinate (eq. 36, paper); true: one phi
  /// (and psi) per candidate, so that with several coordinates changed the move follows the
  /// difference vector x_i - x_k (a line move, as in differential evolution).
  bool shared_phi = false;
  OnlookerWeights onlooker_weights = OnlookerWeights::kFitness;
  BoundHandling bound_handling = BoundHandling::kClip;

  AbcOptions() { stop.max_iterations = 100; }  // Table 3: 100 iterations.

  static AbcOptions Paper();
  /// Objective-based strict selection, limit_factor 0.25 with scouts around the best (the best
  /// source kept), synchronous (parallel) phases, adaptive steps per source and coordinate,
  /// every onlooker on the best source, modification rate 0.01 (validation/ERRATA.md).
  static AbcOptions Kinetune();

  /// The abandonment limit used on a problem of this dimension.
  int EffectiveLimit(int dimension) const;
  int EffectiveOnlookers() const { return onlookers > 0 ? onlookers : food_sources; }

  bool IsValid(std::string* why) const;
  static const OptionTable<AbcOptions>& Table();
};

namespace internal {
/// Eq. 35: 1 / (1 + f) for f >= 0, 1 + |f| otherwise (+inf -> 0).
double AbcFitness(double f);
/// Index i with probability weights[i] / sum(weights), u ~ U[0, 1). Returns the last index
/// with positive weight when rounding leaves u * sum above the cumulative sum.
int RouletteSelect(std::span<const double> weights, double u);
/// Linear-ranking weights: the source with the lowest objective weighs f.size(), the worst 1
/// (ties by index, the earlier first).
std::vector<double> RankWeights(std::span<const double> f);
/// The sources the `count` onlookers of one cycle visit, in order.
std::vector<int> SelectOnlookerSources(OnlookerRule rule, std::span<const double> fitness,
                                       int count, Rng& rng);
}  // namespace internal

/// Karaboga's ABC. Each cycle:
///   employed bees: for each source i, v = x_i except v_j = x_ij + phi (x_ij - x_kj)
///     (eq. 36; j random coordinate, k != i random source, phi ~ U[-1, 1]); greedy selection;
///     the counter of i is reset on success, incremented otherwise;
///   onlookers: pick sources by eq. 37 and do the same;
///   scouts: a source whose counter reached `limit` is replaced by eq. 34 and its counter reset.
/// Fitness eq. 35. Karaboga, Technical Report TR06, Erciyes University 2005; paper 3.2.3.
class AbcSolver final : public Solver {
 public:
  explicit AbcSolver(AbcOptions options = {}) : options_(std::move(options)) {}

  std::string Name() const override { return "abc"; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  OptionMap GetOptions() const override;
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override { return std::make_unique<AbcSolver>(*this); }
  const AbcOptions& options() const { return options_; }

 protected:
  void Run(SolverContext& context) const override;

 private:
  AbcOptions options_;
};

}  // namespace kinetune::solvers

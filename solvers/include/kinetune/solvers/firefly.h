#pragma once
// Firefly algorithm (Yang 2009; paper eq. 27-31) and the crossover firefly algorithm CFA
// (paper eq. 32-33), one solver with named options for every reading of the paper.

#include <memory>
#include <string>

#include "kinetune/solvers/bound_handling.h"
#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::solvers {

/// How the distance r in beta = beta0 exp(-gamma r^2) is measured.
enum class FireflyDistance {
  kEuclidean,   ///< r^2 = sum_m (x_i,m - x_j,m)^2 (eq. 29). Paper.
  kNormalized,  ///< r^2 = (1/n) sum_m ((x_i,m - x_j,m) / (upper_m - lower_m))^2, in [0, 1]:
                ///< attraction no longer vanishes with the dimension (r^2 ~ 126 at n = 189).
};

/// The random term alpha (rand - 0.5) of eq. 31.
enum class FireflyStepScale {
  kAbsolute,  ///< alpha (rand - 0.5), whatever the box. Paper.
  kBoxWidth,  ///< alpha (rand - 0.5) (upper_m - lower_m).
};

/// How alpha (the random-step size alpha1 of eq. 31) changes with the iteration t (1-based).
enum class AlphaSchedule {
  kConstant,   ///< alpha. Paper.
  kGeometric,  ///< alpha * alpha_decay^t (Yang's reduction).
  kAnnealed,   ///< alpha * (alpha_final / alpha)^progress, progress in [0, 1] of the budget.
};

/// When moved fireflies are evaluated.
enum class FireflyEvaluation {
  kPerMove,        ///< After every move (pseudo-code step 11): up to S(S-1)/2 per iteration,
                   ///< sequential, brightness updated at once. Paper.
  kPerGeneration,  ///< Each firefly makes all its moves against the positions and brightness
                   ///< at the start of the iteration, then the S fireflies are evaluated as
                   ///< one batch (in parallel): S evaluations per iteration.
};

/// How the crossover coefficient's bound shrinks (eq. 32: a = delta * bound).
enum class CrossoverSchedule {
  kIteration,  ///< bound = crossover_base^t, t the 1-based iteration. Paper (100 iterations:
               ///< 0.97^100 = 0.048 at the end). With S evaluations per iteration and a large
               ///< budget t reaches 1,000 and the bound 1e-13: the move degenerates to x_best.
  kAnnealed,   ///< bound = crossover_final^progress, progress in [0, 1] of the budget: the
               ///< paper's range of a whatever the budget.
};

/// What a firefly with no brighter one does.
enum class NoBrighterMove {
  kRandomWalk,      ///< x_i += alpha (rand - 0.5): standard FA. Paper preset of "firefly".
  kCrossoverBest,   ///< Flat crossover x_i = a x_i + (1 - a) x_best, a = delta * crossover_base^t,
                    ///< delta ~ U[0, 1] (eq. 32-33 with the x_j typo read as x_best). Paper
                    ///< preset of "cfa". The firefly with no brighter one is the best, so this
                    ///< leaves it (almost) where it is.
  kCrossoverMate,   ///< Flat crossover of the best with a random other firefly k:
                    ///< x' = x_best + a (x_k - x_best), kept only if better (a local search
                    ///< whose radius shrinks with a). kinetune preset of "cfa".
};

/// Options of the firefly / crossover firefly solver. In-class defaults are the paper's FA
/// (Table 3 and section 6 of the paper preset); PaperCfa() switches on the crossover.
struct FireflyOptions : SolverOptions {
  int population_size = 20;  ///< S, Table 3.
  double beta0 = 1.0;        ///< Attraction at r = 0 (eq. 28), paper 1.
  double beta_min = 0.0;     ///< Floor of the attraction (Yang's later codes use 0.2); paper 0.
  double gamma = 1.0;        ///< Light absorption (eq. 28), paper 1.
  double alpha = 0.2;        ///< alpha1 of eq. 31, in [0, 1]; 0.2 as in Yang (2009) [15].
  AlphaSchedule alpha_schedule = AlphaSchedule::kConstant;
  double alpha_decay = 0.97;   ///< For kGeometric.
  double alpha_final = 1e-3;   ///< For kAnnealed: alpha at the end of the budget.
  FireflyDistance distance = FireflyDistance::kEuclidean;
  FireflyStepScale step_scale = FireflyStepScale::kAbsolute;
  FireflyEvaluation evaluation = FireflyEvaluation::kPerMove;
  NoBrighterMove no_brighter_move = NoBrighterMove::kRandomWalk;
  /// The "alpha" of eq. 32 (a = delta * crossover_base^iteration); the paper gives no value.
  double crossover_base = 0.97;
  CrossoverSchedule crossover_schedule = CrossoverSchedule::kIteration;
  /// For kAnnealed: the bound at the end of the budget (default 0.97^100, the paper's last).
  double crossover_final = 0.04755250792540563;
  BoundHandling bound_handling = BoundHandling::kClip;

  FireflyOptions() { stop.max_iterations = 100; }  // Table 3: 100 iterations.

  /// Paper reading of FA (eq. 27-31): the in-class defaults.
  static FireflyOptions Paper();
  /// Paper reading of CFA (eq. 27-33): Paper() with kCrossoverBest.
  static FireflyOptions PaperCfa();
  /// Enhanced FA: normalised distance, box-scaled annealed step, per-generation evaluation.
  static FireflyOptions Kinetune();
  /// Enhanced CFA: Kinetune() with kCrossoverMate.
  static FireflyOptions KinetuneCfa();

  bool IsValid(std::string* why) const;
  static const OptionTable<FireflyOptions>& Table();
};

/// Firefly algorithm, minimisation form: firefly j is brighter than i when f(x_j) < f(x_i).
/// A firefly i moves towards every brighter j (eq. 31):
///     x_i <- x_i + beta(r_ij) (x_j - x_i) + alpha_t (u - 1/2) [* (upper - lower)],
///     beta(r) = beta_min + (beta0 - beta_min) exp(-gamma r^2)          (eq. 28-29),
/// u ~ U[0, 1]^n; one with no brighter firefly makes the NoBrighterMove (eq. 32-33 for CFA).
/// One iteration is the double loop of pseudo-code steps 7-12. Yang, "Firefly algorithms for
/// multimodal optimization", SAGA 2009; the paper's section 3.2.1-3.2.2.
class FireflySolver final : public Solver {
 public:
  explicit FireflySolver(FireflyOptions options = {}, std::string name = "firefly")
      : options_(std::move(options)), name_(std::move(name)) {}

  std::string Name() const override { return name_; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  OptionMap GetOptions() const override;
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override {
    return std::make_unique<FireflySolver>(*this);
  }
  const FireflyOptions& options() const { return options_; }

  /// The crossover coefficient of eq. 32, a = delta * crossover_base^iteration.
  static double CrossoverCoefficient(double crossover_base, int iteration, double delta);
  /// The bound of the crossover coefficient (a = delta * bound) at 1-based `iteration` with
  /// `progress` in [0, 1] of the budget used, per options.crossover_schedule.
  static double CrossoverBound(const FireflyOptions& options, int iteration, double progress);

 protected:
  void Run(SolverContext& context) const override;

 private:
  FireflyOptions options_;
  std::string name_;
};

}  // namespace kinetune::solvers

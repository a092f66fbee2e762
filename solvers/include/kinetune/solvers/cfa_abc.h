#pragma once
// The paper's hybrid CFA-ABC (section 3.2.4) as a composition of two solvers.

#include <memory>
#include <string>

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/firefly.h"
#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::solvers {

/// Where the food sources CFA does not hand over start.
enum class HandoverFill {
  kUniform,     ///< Uniform in the box (eq. 34): ABC's own initialisation. Paper.
  kAroundBest,  ///< CFA's best + U[-1, 1] handover_radius (upper - lower) per coordinate
                ///< (clipped): a colony concentrated where CFA ended, so that ABC's steps
                ///< phi (x_ij - x_kj) have the scale of that neighbourhood.
};

struct CfaAbcOptions : SolverOptions {
  FireflyOptions cfa = FireflyOptions::PaperCfa();
  AbcOptions abc = AbcOptions::Paper();
  /// How many of CFA's best individuals seed ABC's food sources (0 = as many as ABC has); the
  /// rest are sampled in the box. The paper hands over "the best solution(s)".
  int handover = 0;
  /// > 0: the CFA stage gets round(cfa_share * max_evaluations) of the composite's evaluation
  /// budget (max_evaluations must then be > 0) and ABC the rest, whatever the stages' own
  /// evaluation and iteration caps; 0: the stages' own limits decide (paper: 100 CFA
  /// iterations, then 100 ABC cycles).
  double cfa_share = 0.0;
  HandoverFill handover_fill = HandoverFill::kUniform;
  double handover_radius = 0.05;  ///< For kAroundBest, fraction of the box width.

  /// Paper: CFA (100 iterations) then ABC (100 cycles), about 23,000 evaluations on S = 20.
  static CfaAbcOptions Paper();
  /// Enhanced stages, the paper's evaluation count as the budget (23,000), a quarter of it for
  /// CFA (cfa_share 0.25, with alpha 0.4 annealed to 0.01), only CFA's best handed to ABC
  /// (handover = 1), a colony of 3 food sources (validation/ERRATA.md, TUNING.md).
  static CfaAbcOptions Kinetune();

  bool IsValid(std::string* why) const;
  static const OptionTable<CfaAbcOptions>& Table();
};

/// CFA-ABC: run the first stage (CFA) from the start; hand its final population, best first,
/// with its objective values (not re-evaluated), to the second stage (ABC) as its start, with
/// what remains of the evaluation budget and time limit. The composite's seed, parallel,
/// threads, target and time limit override the stages' (stage 2 uses MixSeed(seed)); the
/// stages keep their own iteration and evaluation caps. Iterations are numbered over the whole
/// run. ABC is skipped when CFA ended by target, user stop, time or the total budget.
/// Holds the stages through the Solver interface, so "CFA-ABC then X" is the same class.
class CfaAbcSolver final : public Solver {
 public:
  explicit CfaAbcSolver(CfaAbcOptions options = {});

  std::string Name() const override { return "cfa_abc"; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  OptionMap GetOptions() const override;
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override {
    return std::make_unique<CfaAbcSolver>(options_);
  }
  const CfaAbcOptions& options() const { return options_; }

 protected:
  void Run(SolverContext& context) const override;

 private:
  CfaAbcOptions options_;
};

}  // namespace kinetune::solvers

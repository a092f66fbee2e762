#pragma once
// "ceres": nonlinear least squares on a problem's residual vector with Ceres Solver's trust-region
// minimiser (Agarwal, Mierle et al., http://ceres-solver.org): Levenberg-Marquardt or dogleg,
// the problem's box as bounds, the problem's analytic Jacobian. The objective is
// f = sum r_i^2 (Ceres minimises half of it). This header does not include Ceres.
//
// Also registers "cfa_abc_then_ceres": the paper's CFA-ABC, then Ceres from its best point.

#include <memory>
#include <string>

#include "kinetune/solvers/local_solver.h"
#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::solvers {

enum class CeresTrustRegion {
  kLevenbergMarquardt,  ///< "levenberg_marquardt"
  kDogleg,              ///< "dogleg"
};

enum class CeresDoglegType {
  kTraditional,  ///< "traditional" (Powell)
  kSubspace,     ///< "subspace"
};

enum class CeresLinearSolver {
  kDenseQr,              ///< "dense_qr": Householder QR of the Jacobian (most robust)
  kDenseNormalCholesky,  ///< "dense_normal_cholesky": Cholesky of J^T J (faster, squares the
                         ///< condition number)
  kCgnr,                 ///< "cgnr": conjugate gradients on the normal equations (inexact)
};

/// Options of the Ceres adapter. max_iterations (common) is Ceres' max_num_iterations.
struct CeresOptions : SolverOptions {
  CeresTrustRegion trust_region = CeresTrustRegion::kLevenbergMarquardt;
  CeresDoglegType dogleg_type = CeresDoglegType::kTraditional;
  CeresLinearSolver linear_solver = CeresLinearSolver::kDenseQr;
  /// Stop when |cost change| / cost < function_tolerance (Ceres' default 1e-6 stops early on
  /// these problems).
  double function_tolerance = 1e-10;
  /// Stop when max |projected gradient| < gradient_tolerance.
  double gradient_tolerance = 1e-12;
  /// Stop when |step| < parameter_tolerance (|x| + parameter_tolerance).
  double parameter_tolerance = 1e-10;
  double initial_trust_region_radius = 1e4;
  /// Steps whose residuals are not finite are rejected; this many in a row end the run.
  int max_consecutive_invalid_steps = 5;
  /// Local runs from the start and from points sampled in the box (multi-start, best kept).
  int starts = 1;
  /// kFillBudget: after the starts, restart from new points until the budget is spent
  /// (LocalRestarts, local_solver.h); needs max_evaluations or time_limit_s.
  LocalRestarts restarts = LocalRestarts::kNone;
  /// Sampled starts (no Start given, or multi-start) are shrunk towards the box's centre by this
  /// factor in (0, 1] (ShrinkSampledPoints, local_solver.h). 0.1 by default: weights uniform in
  /// the MLP's whole [-1, 1] box make a chaotic loop (J ~ 100 on the paper's cases) from which
  /// a local solver stalls at once; in [-0.1, 0.1] the robot barely moves (J ~ 2-4) and runs
  /// descend (measured, validation/bound/README.md).
  double start_scale = 0.1;
  /// A problem with general constraints is refused (Ceres cannot enforce them) unless set.
  bool ignore_constraints = false;
  /// Ceres' own per-iteration log on stdout.
  bool progress_to_stdout = false;

  CeresOptions() { stop.max_iterations = 100; }

  bool IsValid(std::string* why) const;
  static const OptionTable<CeresOptions>& Table();
};

/// Ceres' summary is mapped into the Summary (LocalOutcome, local_solver.h): CONVERGENCE (a
/// tolerance met) ends with kConverged, the message "converged (ceres CONVERGENCE): ..." and
/// counter "converged" = 1 (kTargetReached stays reserved for target_f); NO_CONVERGENCE with
/// kMaxIterations or kTimeLimit; FAILURE after consecutive invalid steps (trial points with
/// non-finite residuals) is a stall ("stalled" = 1: kMaxIterations if the run improved on its
/// start, kProblemError otherwise); any other FAILURE (e.g. residuals not finite at the start
/// although the objective is) gives kProblemError with Ceres' message. The best point is kept in
/// every case. A problem without residuals gives kInvalidProblem ("ceres needs residuals; problem
/// 'X' provides none"), as does one with constraints unless ignore_constraints. Counters: the
/// evaluations by kind (local_solver.h), "successful_steps", "unsuccessful_steps", "invalid_steps",
/// "non_finite_evaluations" (trial points whose residuals were not finite: with bounds Ceres
/// backtracks from them in its projected line search), "linear_solves", and Ceres' own
/// "ceres.residual_evaluations" / "ceres.jacobian_evaluations". With starts > 1 the run is a
/// multi-start (composite.h).
class CeresSolver final : public Solver {
 public:
  explicit CeresSolver(CeresOptions options = {}) : options_(std::move(options)) {}

  std::string Name() const override { return "ceres"; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  OptionMap GetOptions() const override;
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override { return std::make_unique<CeresSolver>(*this); }
  const CeresOptions& options() const { return options_; }

 protected:
  void Run(SolverContext& context) const override;

 private:
  void RunSingle(SolverContext& context) const;

  CeresOptions options_;
};

/// Registers "ceres" and "cfa_abc_then_ceres" with the solver registry (idempotent). Linking
/// kinetune::solvers_ceres does it before main() runs; the call is there for explicitness.
bool RegisterCeresSolvers();

}  // namespace kinetune::solvers

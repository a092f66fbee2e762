#pragma once
// "ipopt": the problem's objective with its exact gradient, minimised by Ipopt's interior-point
// method (Waechter and Biegler, Math. Programming 106(1), 2006) with a limited-memory
// (L-BFGS) Hessian, under the problem's box and, when the problem has them, its general
// constraints lower <= c(x) <= upper with their Jacobian (e.g. TrackingProblem's wheel-speed
// limits |VR[k]|, |VL[k]| <= vmax). This header does not include Ipopt.
//
// Also registers "cfa_abc_then_ipopt": the paper's CFA-ABC, then Ipopt from its best point.

#include <memory>
#include <string>

#include "kinetune/solvers/local_solver.h"
#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::solvers {

enum class IpoptMuStrategy {
  kMonotone,  ///< "monotone" (Fiacco-McCormick), Ipopt's default
  kAdaptive,  ///< "adaptive"
};

/// Options of the Ipopt adapter. max_iterations (common) is Ipopt's max_iter.
struct IpoptOptions : SolverOptions {
  double tolerance = 1e-8;                 ///< Ipopt "tol" (scaled NLP error)
  double acceptable_tolerance = 1e-6;      ///< "acceptable_tol"
  double constraint_tolerance = 1e-6;      ///< "constr_viol_tol" (absolute, unscaled)
  int limited_memory_history = 6;          ///< "limited_memory_max_history"
  IpoptMuStrategy mu_strategy = IpoptMuStrategy::kMonotone;
  /// "bound_relax_factor": 0 keeps every iterate inside the problem's box (Ipopt's default
  /// 1e-8 lets iterates step slightly outside it).
  double bound_relax_factor = 0.0;
  int print_level = 0;                     ///< 0 = silent ... 12 (Ipopt's journal on stdout)
  bool derivative_test = false;            ///< Ipopt's first-order derivative checker (printed)
  double derivative_test_tolerance = 1e-4; ///< "derivative_test_tol"
  /// Apply the problem's general constraints (false: optimise over the box only).
  bool use_constraints = true;
  int starts = 1;                          ///< local runs (multi-start), best kept
  /// kFillBudget: after the starts, restart from new points until the budget is spent
  /// (LocalRestarts, local_solver.h); needs max_evaluations or time_limit_s.
  LocalRestarts restarts = LocalRestarts::kNone;
  double start_scale = 0.1;                ///< see CeresOptions::start_scale

  IpoptOptions() { stop.max_iterations = 1000; }

  bool IsValid(std::string* why) const;
  static const OptionTable<IpoptOptions>& Table();
};

/// Ipopt's return status is mapped into the Summary (LocalOutcome, local_solver.h):
/// Solve_Succeeded and Solved_To_Acceptable_Level end with kConverged, the message
/// "converged (ipopt ...)" and counter "converged" = 1; Search_Direction_Becomes_Too_Small,
/// Error_In_Step_Computation (typically a line search failing at a jump of the objective) and
/// Restoration_Failed (with a feasible point) are stalls
/// ("stalled" = 1; kMaxIterations if the run improved on its start, kProblemError otherwise);
/// Maximum_Iterations_Exceeded gives kMaxIterations, Maximum_CpuTime_Exceeded kTimeLimit,
/// Invalid_Option kInvalidOptions, and every other status (Infeasible_Problem_Detected,
/// Invalid_Number_Detected, Diverging_Iterates, ...) kProblemError; the message names the status.
/// The best point is the best evaluated one (within constraint_tolerance of every constraint
/// when there are constraints; counter "best_is_feasible") and is kept whatever the status; a
/// constrained run that found no feasible point is a failure. A problem without a gradient gives
/// kInvalidProblem. Ipopt runs are serialised process-wide (its MUMPS linear solver keeps global
/// state), so multi-starts run one after the other.
class IpoptSolver final : public Solver {
 public:
  explicit IpoptSolver(IpoptOptions options = {}) : options_(std::move(options)) {}

  std::string Name() const override { return "ipopt"; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  OptionMap GetOptions() const override;
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override { return std::make_unique<IpoptSolver>(*this); }
  const IpoptOptions& options() const { return options_; }

 protected:
  void Run(SolverContext& context) const override;

 private:
  void RunSingle(SolverContext& context) const;

  IpoptOptions options_;
};

/// Registers "ipopt" and "cfa_abc_then_ipopt" (idempotent; linking kinetune::solvers_ipopt does
/// it before main() runs).
bool RegisterIpoptSolvers();

}  // namespace kinetune::solvers

#pragma once
// The glue between the framework and an external local (gradient-based) optimiser such as Ceres
// or Ipopt, which runs its own loop and calls back into the problem. The framework's promises
// hold for them too:
//   - evaluations are counted: every objective, gradient, residual (with or without Jacobian)
//     and constraint evaluation the library makes counts as one evaluation of the Summary (each
//     is one closed-loop rollout or a few), and is also counted by kind in Summary::counters;
//   - the best point is exact: each iterate the library reports is evaluated with
//     Problem::Evaluate (counted) before it is offered as the best, so best_f == Evaluate(best_x);
//   - max_evaluations is a ceiling: the adapter asks Admit before each evaluation, and the
//     evaluation the budget has no room for is refused (the library's callback reports a
//     failed evaluation without evaluating) and ends the run with kBudgetExhausted, wherever
//     in its iteration the library asked for it;
//   - the observers see every iteration of the library (OnIteration, Stop honoured), and the
//     common stop rules (max_evaluations, max_iterations, target_f, time_limit_s) are applied
//     at the end of each library iteration.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinetune/solvers/solver_context.h"

namespace kinetune::solvers {

/// Evaluations an external library made, by kind.
struct LocalEvaluationCounts {
  std::int64_t objective = 0;            ///< Problem::Evaluate
  std::int64_t gradient = 0;             ///< Problem::EvaluateWithGradient
  std::int64_t residual = 0;             ///< EvaluateResiduals without Jacobian
  std::int64_t jacobian = 0;             ///< EvaluateResiduals with Jacobian
  std::int64_t constraint = 0;           ///< EvaluateConstraints without Jacobian
  std::int64_t constraint_jacobian = 0;  ///< EvaluateConstraints with Jacobian
  std::int64_t Total() const {
    return objective + gradient + residual + jacobian + constraint + constraint_jacobian;
  }
};

/// How an external library's run ended.
enum class LocalOutcome {
  kConverged,       ///< one of its convergence tests passed (a tolerance was met)
  kStalled,         ///< it could not make further progress (tiny steps, failed line searches,
                    ///< a failed restoration, consecutive invalid steps)
  kIterationLimit,  ///< its iteration limit
  kTimeLimit,       ///< its time limit
  kStopped,         ///< the framework's callback asked it to stop (a stop rule, an observer)
  kFailed,          ///< an error of the library or of the problem's values
  kInvalidOptions,  ///< the library rejected its options
};

/// What a local solver ("ceres", "ipopt") does with the budget its runs leave: kNone (its
/// runs end when they converge: a reason the report states) or kFillBudget (restarts from new
/// seeded points of the box until max_evaluations or time_limit_s is spent, the best kept:
/// MultiStartOptions::fill_budget). Spelled "none" / "fill_budget" in configs.
enum class LocalRestarts { kNone, kFillBudget };
/// kFillBudget needs a budget to fill; false with "<struct_name>::restarts = fill_budget; ..."
/// otherwise.
bool CheckLocalRestarts(const char* struct_name, LocalRestarts restarts, const StopCriteria& stop,
                        std::string* why);

/// The termination reason of an outcome: a converged run ends with kConverged (kTargetReached
/// is kept for target_f, so that a study counting targets reached is not misled); a stalled run
/// that improved on its start ends with kMaxIterations, the local solver's natural end, and the
/// counters "converged" / "stalled" say which outcome it was. A stall that did not improve on
/// the start is a failure (kProblemError).
TerminationReason LocalTermination(LocalOutcome outcome, bool improved);

/// One local run inside Solver::Run. Not thread-safe: the library must call back on the thread
/// that runs Solver::Run (Ceres and Ipopt are configured so).
/// Shrinks the sampled points (those after the Start's own) of `population` towards the box's
/// centre: x = c + scale (x - c). A local solver started far out in a wide box (an MLP's
/// [-1, 1]^189) begins where the closed loop is chaotic; small weights are a better start.
void ShrinkSampledPoints(const SolverContext& context, double scale,
                         std::vector<std::vector<double>>* population);

class LocalSolverRun {
 public:
  explicit LocalSolverRun(SolverContext& context);

  /// The start: the Start's first point, or a uniform sample of the box drawn from the run's
  /// seed and shrunk towards the box's centre by `start_scale` (in (0, 1]), evaluated through
  /// the framework (history[0], initial_f; a non-finite start or a start at the target ends the
  /// run). Returns false when the run is already over.
  bool Begin(std::vector<double>* x0, double* f0, double start_scale = 1.0);
  /// Begin for a problem with general constraints: the start counts as a point of the run
  /// (history[0], initial_f, best) only if `feasible(x0)`; otherwise its objective is
  /// evaluated (counted) for the library, history[0] records +infinity and the best point
  /// remains to be found.
  bool BeginConstrained(std::vector<double>* x0, double* f0, double start_scale,
                        const std::function<bool(std::span<const double>)>& feasible);

  const LocalEvaluationCounts& counts() const { return counts_; }
  /// Before each evaluation the library asks for: counts it in `kind` (a field of counts())
  /// and returns true when the budget has room for it; otherwise stops the context
  /// (kBudgetExhausted, unless it is stopped already) and returns false, and the caller must
  /// not evaluate: the library is told the evaluation failed. max_evaluations is so a ceiling.
  bool Admit(std::int64_t LocalEvaluationCounts::*kind);

  /// Evaluates x exactly (counted as an objective evaluation) and offers it as the best;
  /// +infinity, x not offered, when the budget has no room for it (Admit).
  double EvaluateAndOffer(std::span<const double> x);
  /// Offers (x, f) as the best point (kept when strictly better); f must be Evaluate(x).
  void Offer(std::span<const double> x, double f);
  double best_f() const { return best_f_; }
  const std::vector<double>& best_x() const { return best_x_; }

  /// Ends one library iteration: forwards it to the observers (with the best point and
  /// `iterate_f`, the objective of the library's current iterate) and applies the stop rules.
  /// Returns false when the run must stop; the context then holds the reason.
  bool EndIteration(double iterate_f);

  /// After the library returned: accounts for evaluations made after its last iteration
  /// (forwarded as one more iteration, so that the Summary's evaluation count is exact), writes
  /// the counters ("objective_evaluations", ...) and stops the context with (reason, message)
  /// unless a stop rule or an observer already stopped it.
  void Finish(TerminationReason reason, const std::string& message);
  /// Finish with the reason of `outcome` (LocalTermination), the counters "converged" and
  /// "stalled", and `message` completed by what happened to the best point.
  void Finish(LocalOutcome outcome, const std::string& message);

 private:
  std::int64_t Evaluations() const { return initial_evaluations_ + counts_.Total(); }

  SolverContext& context_;
  LocalEvaluationCounts counts_;
  std::int64_t initial_evaluations_ = 0;
  std::int64_t forwarded_evaluations_ = 0;
  double best_f_;
  std::vector<double> best_x_;
  double last_iterate_f_;
};

}  // namespace kinetune::solvers

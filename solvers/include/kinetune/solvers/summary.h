#pragma once
// What a solver run returns (Ceres' Solver::Summary): never only printed.

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace kinetune::solvers {

enum class TerminationReason {
  kBudgetExhausted,  ///< max_evaluations reached.
  kMaxIterations,    ///< max_iterations reached.
  kTargetReached,    ///< best_f <= target_f.
  /// A local (gradient-based) solver met one of its own convergence tolerances (Ceres'
  /// CONVERGENCE, Ipopt's Solve_Succeeded / Solved_To_Acceptable_Level): a natural end, not a
  /// failure, and distinct from kTargetReached (kept for target_f).
  kConverged,
  kTimeLimit,        ///< time_limit_s reached.
  kUserStop,         ///< an observer returned ObserverAction::kStop.
  kInvalidOptions,   ///< options failed IsValid(); nothing was evaluated.
  kInvalidProblem,   ///< bounds invalid or inconsistent with Dimension().
  kInvalidStart,     ///< start point of wrong size, non-finite or outside the box.
  kNonFiniteStart,   ///< every individual of the initial population evaluated to +inf/NaN.
  kProblemError,     ///< the problem (or an observer) threw; message holds what().
};

/// "budget_exhausted", "max_iterations", ... (stable names for reports and CSV files).
std::string_view TerminationReasonName(TerminationReason reason);
/// True for the reasons that mean the run did not happen or broke (invalid input, exception).
bool IsFailure(TerminationReason reason);

/// Best-so-far after an iteration; iteration 0 is the initial population.
struct HistoryRecord {
  int iteration = 0;
  std::int64_t evaluations = 0;
  double best_f = std::numeric_limits<double>::infinity();
  double elapsed_s = 0.0;
};

struct Summary {
  std::string solver;   ///< Registry name ("cfa_abc", ...).
  std::string problem;  ///< Problem::Name().
  int dimension = 0;
  std::uint64_t seed = 0;
  int threads = 1;  ///< Threads used for population evaluation.

  TerminationReason termination = TerminationReason::kInvalidOptions;
  std::string message;

  std::vector<double> best_x;  ///< Best point ever evaluated (empty if none was).
  double best_f = std::numeric_limits<double>::infinity();
  double initial_f = std::numeric_limits<double>::infinity();  ///< Best of the start.

  std::int64_t evaluations = 0;      ///< Objective evaluations made, counted by the framework.
  std::int64_t max_evaluations = 0;  ///< The budget (0 = none).
  std::int64_t evaluation_overshoot = 0;  ///< max(0, evaluations - max_evaluations).
  int iterations = 0;                ///< Completed (possibly last partial) iterations.
  std::vector<HistoryRecord> history;

  /// Final population, best first, with its objective values (what a composite hands on).
  std::vector<std::vector<double>> population;
  std::vector<double> population_f;
  /// Algorithm event counts ("scouts", "crossover_moves", ...), for studies and tests.
  std::map<std::string, std::int64_t> counters;
  /// Summaries of the stages of a composite solver, in order.
  std::vector<Summary> stages;

  double wall_time_s = 0.0;

  /// The run happened and produced a finite best point.
  bool Ok() const;
  std::string BriefReport() const;
  std::string FullReport() const;
};

}  // namespace kinetune::solvers

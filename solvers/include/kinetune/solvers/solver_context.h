#pragma once
// The evaluation layer and run state the framework hands to a solver (one per Minimize call).
// The framework, not each solver, checks dimensions, counts evaluations, enforces the budget,
// maps NaN to +inf, keeps the best point ever evaluated, evaluates populations in parallel,
// records the history and fires observers.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinetune/solvers/observer.h"
#include "kinetune/solvers/problem.h"
#include "kinetune/solvers/random.h"
#include "kinetune/solvers/start.h"
#include "kinetune/solvers/stop_criteria.h"
#include "kinetune/solvers/summary.h"
#include "kinetune/solvers/thread_pool.h"

namespace kinetune::solvers {

/// The iteration protocol a solver follows:
///
///     auto pop = context.InitialPopulation(n);
///     std::vector<double> f = context.EvaluateInitial(pop);   // may stop the run
///     while (!context.stopped()) {
///       ... moves; each Evaluate/EvaluateBatch may refuse (budget) -> end the iteration ...
///       context.EndIteration(population_best_f);              // history, observers, rules
///     }
///     context.SetFinalPopulation(pop, f);
class SolverContext {
 public:
  SolverContext(const Problem& problem, Bounds bounds, const Start& start,
                const SolverOptions& options, std::string solver_name,
                std::span<Observer* const> observers);
  SolverContext(const SolverContext&) = delete;
  SolverContext& operator=(const SolverContext&) = delete;
  ~SolverContext();

  const Problem& problem() const { return problem_; }
  const Bounds& bounds() const { return bounds_; }
  int dimension() const { return bounds_.Dimension(); }
  const Start& start() const { return start_; }
  const SolverOptions& options() const { return options_; }
  /// The run's own engine, seeded from options().seed. Draw only outside parallel sections.
  Rng& rng() { return rng_; }

  // ---- evaluation layer -------------------------------------------------------------------
  /// Evaluates x (size must be dimension(); a mismatch is a solver bug and throws). Returns
  /// false, without evaluating, when the budget forbids another evaluation.
  bool Evaluate(std::span<const double> x, double* f);
  /// Evaluates the first k points, k = min(xs.size(), evaluations the budget allows), through
  /// Problem::EvaluateBatch in blocks of the problem's SIMD width, the blocks spread over the
  /// threads when enabled; fs[i] is written for i < k only. Returns k. The values do not
  /// depend on the blocks or the threads, so neither does a run: the phases that evaluate a
  /// whole population at once (initial populations, CFA's per-generation moves, pagmo's batch
  /// evaluator) batch, and ABC's bee phases batch through speculation (EvaluateAhead); the
  /// paper preset's firefly moves and the scouts evaluate one point at a time.
  int EvaluateBatch(std::span<const std::vector<double>> xs, std::span<double> fs);
  /// EvaluateBatch in two halves, for a solver that evaluates ahead of its decisions (ABC's
  /// speculative bee phases): EvaluateAhead writes every fs[i], in the same blocks and on the
  /// same threads, but neither counts the points nor offers them as the best; Commit then
  /// counts the first k = min(xs.size(), evaluations the budget allows) of points evaluated
  /// ahead and offers them as the best, in order, exactly as EvaluateBatch would have, and
  /// returns k. Points evaluated ahead and never committed leave no trace in the run.
  void EvaluateAhead(std::span<const std::vector<double>> xs, std::span<double> fs);
  int Commit(std::span<const std::vector<double>> xs, std::span<const double> fs);
  /// How many points one batch should hold to fill the problem's SIMD lanes (its width); 1
  /// when the problem evaluates one point at a time.
  int PreferredBatchSize() const { return std::max(1, problem_.PreferredBatchSize()); }
  std::int64_t evaluations() const { return evaluations_; }
  /// Evaluations still allowed inside the current iteration (a large number if unlimited).
  std::int64_t RemainingEvaluations() const;

  // ---- population helpers ----------------------------------------------------------------
  /// `size` individuals: the start's points first, then uniform samples of the box (eq. 34).
  std::vector<std::vector<double>> InitialPopulation(int size);
  /// Objective values of the initial population (start values are reused, not re-evaluated).
  /// Records history[0] and applies the stop rules (budget, target, all non-finite).
  /// Individuals the budget did not allow get +inf.
  std::vector<double> EvaluateInitial(const std::vector<std::vector<double>>& population);
  /// Uniform point of the box (eq. 34).
  std::vector<double> SamplePoint();

  // ---- iteration protocol ----------------------------------------------------------------
  /// Ends an iteration: history record, OnIteration of every observer, stop rules.
  /// Returns true when the run continues.
  bool EndIteration(double population_best_f);
  bool stopped() const { return stopped_; }
  int iteration() const { return iteration_; }
  /// Fraction of the run used, max over the evaluation, iteration and time limits (0 when the
  /// run is unbounded in all three); for budget-aware schedules.
  double Progress() const;
  double ElapsedSeconds() const;
  void Stop(TerminationReason reason, std::string message);

  double best_f() const { return best_f_; }
  const std::vector<double>& best_x() const { return best_x_; }

  /// Stores the final population (sorted best first) in the Summary.
  void SetFinalPopulation(std::vector<std::vector<double>> population, std::vector<double> f);
  void AddCounter(std::string_view name, std::int64_t delta);

  // ---- for composite solvers ---------------------------------------------------------------
  /// Forwards a stage's iteration as an iteration of this run: `stage_evaluations_offset` is
  /// the number of evaluations made by earlier stages. Returns the observers' verdict.
  ObserverAction ForwardStageIteration(const IterationRecord& stage_record,
                                       std::int64_t evaluations_offset);
  /// Adds a finished stage: evaluations, best point, counters (prefixed "stage.") and history.
  void AbsorbStage(const Summary& stage, std::string_view counter_prefix);

  /// The Summary so far (the framework completes it after the solver returns).
  Summary& summary() { return summary_; }

 private:
  void OfferBest(std::span<const double> x, double f);
  bool CheckStopRules();
  void RecordHistory();
  bool AllowsEvaluation() const;

  const Problem& problem_;
  Bounds bounds_;
  const Start& start_;
  SolverOptions options_;
  std::string solver_name_;
  std::span<Observer* const> observers_;
  Rng rng_;
  std::unique_ptr<ThreadPool> pool_;
  int num_threads_ = 1;
  std::vector<const double*> batch_points_;  // EvaluateBatch's points, grown once
  std::chrono::steady_clock::time_point start_time_;

  std::int64_t evaluations_ = 0;
  int iteration_ = 0;
  bool stopped_ = false;
  double best_f_;
  std::vector<double> best_x_;
  Summary summary_;
};

}  // namespace kinetune::solvers

#pragma once
// Composite solvers built from other solvers through the common interface (pagmo's mbh, style
// example 11): multi-start (N local runs from N points of the box, best kept) and "X then Y"
// (a global solver's best point polished by a local one). The stages are made by factories,
// so that the composite can hand each stage its seed and its share of the budget.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::solvers {

/// What a composite imposes on one of its stages; the stage combines these caps with its own
/// (the smaller non-zero limit wins).
struct StageLimits {
  std::uint64_t seed = 1;
  std::int64_t max_evaluations = 0;  ///< 0 = no cap from the composite
  double time_limit_s = 0.0;         ///< 0 = no cap from the composite
  double target_f = -std::numeric_limits<double>::infinity();
  bool parallel = true;
  int threads = 0;
};

/// Builds a stage solver under the given limits.
using StageFactory = std::function<std::unique_ptr<Solver>(const StageLimits& limits)>;

/// Applies `limits` to a stage's own common options (the stage keeps its iteration cap).
void ApplyStageLimits(const StageLimits& limits, SolverOptions* stage);

// ---- multi-start ---------------------------------------------------------------------------

struct MultiStartOptions : SolverOptions {
  /// Local runs; their starting points are the Start's points first, then uniform samples of
  /// the box drawn in order from the seed.
  int starts = 8;
  /// Sampled starting points are shrunk towards the box's centre by this factor (in (0, 1]):
  /// see ShrinkSampledPoints (local_solver.h).
  double start_scale = 1.0;
  /// The stage solver's library may be called from several threads at once (false for Ipopt,
  /// whose linear solver keeps global state): runs in parallel only when both this and
  /// `parallel` are set.
  bool stage_thread_safe = true;
  /// After the `starts` runs, spend what is left of the budget (max_evaluations, time_limit_s)
  /// in restarts from new points of the box, one after the other, the best kept: a local
  /// solver that converges early does not leave its budget unspent ("restarts": "fill_budget").
  bool fill_budget = false;

  MultiStartOptions() { parallel = true; }
  bool IsValid(std::string* why) const;
  static const OptionTable<MultiStartOptions>& Table();
};

/// Runs the stage from `starts` points and keeps the best. The starting points are evaluated
/// first, as one (parallel) batch, by the framework (history[0]); each run receives its point
/// with that value, a seed MixSeed(seed + i), and an equal share of what the evaluation budget
/// leaves after the starts. Runs proceed in batches of `threads` in parallel; results are taken
/// in start order, so that the Summary is bit-identical whatever the thread count: each run is
/// one iteration of the composite (observers see them in order) and one entry of
/// Summary::stages; Summary::population holds each run's best, best first. When a rule or an
/// observer stops the composite after run i, the runs after i are discarded even if they were
/// computed (counter "discarded_runs"). A run that ends in failure counts in "failed_runs";
/// its best point still competes if it is finite (a local solver that stalled after progress).
/// When every start has run, the termination is kConverged if every run converged (counter
/// "converged_runs"), kMaxIterations otherwise, and the message names the best run; if no run
/// produced a finite point, the composite reports the first failure.
/// With fill_budget, restart i = starts, starts + 1, ... follows while the budget lasts: its
/// point is a uniform sample of the box drawn from the run's engine (shrunk by start_scale),
/// evaluated by the framework, its seed MixSeed(seed + i), its budget all that is left; the
/// run ends with the budget (kBudgetExhausted, kTimeLimit), a target or a stop (counter
/// "restarts"). Restarts run serially, so the Summary still does not depend on the threads.
void RunMultiStart(SolverContext& context, const MultiStartOptions& options,
                   const StageFactory& stage);

/// Multi-start around any stage solver. Name() is `name`.
class MultiStartSolver final : public Solver {
 public:
  MultiStartSolver(std::string name, StageFactory stage, MultiStartOptions options,
                   OptionMap stage_options = {});

  std::string Name() const override { return name_; }
  bool IsValid(std::string* why) const override;
  /// The composite's options and the stage's, prefixed "stage.".
  OptionMap GetOptions() const override;
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override {
    return std::make_unique<MultiStartSolver>(name_, stage_, options_, stage_options_);
  }

 protected:
  void Run(SolverContext& context) const override { RunMultiStart(context, options_, stage_); }

 private:
  std::string name_;
  StageFactory stage_;
  MultiStartOptions options_;
  OptionMap stage_options_;
};

// ---- X then Y ------------------------------------------------------------------------------

struct PolishOptions : SolverOptions {
  /// With max_evaluations > 0: the share of it the first stage may use (its own cap still
  /// applies); the second stage gets whatever the first left. Without a budget each stage runs
  /// to its own limits.
  double first_share = 0.9;

  bool IsValid(std::string* why) const;
  static const OptionTable<PolishOptions>& Table();
};

/// Runs the first stage (e.g. CFA-ABC) from the start, then the second (e.g. Ceres) from the
/// first's best point and value (not re-evaluated). The composite's seed goes to the first
/// stage, MixSeed(seed) to the second; target_f, time limit (what is left of it) and parallel
/// settings are inherited. Iterations are numbered over the whole run; Summary::stages holds
/// both stages' Summaries and the message states the budget split. The second stage is skipped
/// when the first ends the run (target, user stop, time, the total budget) or fails. The
/// termination is the second stage's, except when that stage stalled without improving on the
/// first stage's best (counter "stalled", kProblemError): the first stage's termination then.
class PolishSolver final : public Solver {
 public:
  PolishSolver(std::string name, std::string first_name, StageFactory first,
               std::string second_name, StageFactory second, PolishOptions options);

  std::string Name() const override { return name_; }
  bool IsValid(std::string* why) const override;
  /// The composite's options, then each stage's, prefixed by the stage's name.
  OptionMap GetOptions() const override;
  const SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<Solver> Clone() const override {
    return std::make_unique<PolishSolver>(name_, first_name_, first_, second_name_, second_,
                                          options_);
  }

 protected:
  void Run(SolverContext& context) const override;

 private:
  std::string name_;
  std::string first_name_;
  StageFactory first_;
  std::string second_name_;
  StageFactory second_;
  PolishOptions options_;
};

}  // namespace kinetune::solvers

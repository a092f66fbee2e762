#pragma once
// Stopping rules and the options every solver shares (seed, parallel evaluation).

#include <cstdint>
#include <limits>
#include <string>

namespace kinetune::solvers {

/// When a run ends. Every rule is checked by the framework at the end of each iteration; the
/// evaluation budget is also enforced inside an iteration (see `finish_iteration`).
struct StopCriteria {
  /// Objective evaluations allowed; 0 = no limit. Exact unless `finish_iteration`.
  std::int64_t max_evaluations = 0;
  /// Iterations (generations, ABC cycles) allowed; 0 = no limit.
  int max_iterations = 0;
  /// Stop as soon as the best objective is <= target_f (checked once per iteration).
  double target_f = -std::numeric_limits<double>::infinity();
  /// Wall-clock limit in seconds, checked once per iteration; 0 = none.
  double time_limit_s = 0.0;
  /// false: the evaluation layer refuses evaluations beyond max_evaluations, so the budget is
  /// exact (overshoot 0) and the last iteration may be partial. true: the iteration in which the
  /// budget runs out is completed, so the overshoot is at most one iteration's evaluations.
  bool finish_iteration = false;

  /// True when some rule bounds the run (a target alone does not: it may never be reached).
  bool IsBounded() const {
    return max_evaluations > 0 || max_iterations > 0 || time_limit_s > 0.0;
  }
};

/// Options common to every solver. Each solver's Options struct derives from this one, so the
/// same keys ("seed", "max_evaluations", ...) configure every solver.
struct SolverOptions {
  /// Seed of the solver's own std::mt19937_64; echoed in the Summary.
  std::uint64_t seed = 1;
  StopCriteria stop;
  /// Evaluate populations on a small thread pool. Results are bit-identical to serial runs:
  /// evaluations are independent, written by index, and no random draw happens in parallel.
  bool parallel = true;
  /// Threads used when `parallel`, including the calling one; 0 = hardware concurrency.
  int threads = 0;
};

}  // namespace kinetune::solvers

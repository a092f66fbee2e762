#pragma once
// The fixed event set every solver fires (Ceres' IterationCallback, ensmallen's callbacks):
// OnBegin once, OnIteration after each iteration, OnEnd once.

#include <cstdint>
#include <span>
#include <string_view>

#include "kinetune/solvers/stop_criteria.h"
#include "kinetune/solvers/summary.h"

namespace kinetune::solvers {

enum class ObserverAction { kContinue, kStop };

struct BeginInfo {
  std::string_view solver;
  std::string_view problem;
  int dimension = 0;
  std::uint64_t seed = 0;
  StopCriteria stop;
};

/// State after one iteration. Views are valid only during the call.
struct IterationRecord {
  std::string_view solver;  ///< For a composite: the stage that ran this iteration ("cfa").
  int iteration = 0;        ///< 1-based, counted over the whole run (stages included).
  std::int64_t evaluations = 0;
  double best_f = 0.0;               ///< Best so far.
  std::span<const double> best_x;    ///< Best so far.
  double population_best_f = 0.0;    ///< Best of the current population (may exceed best_f).
  double elapsed_s = 0.0;
};

/// Observers are called from the thread that called Minimize, never concurrently.
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void OnBegin(const BeginInfo& /*info*/) {}
  virtual ObserverAction OnIteration(const IterationRecord& /*record*/) {
    return ObserverAction::kContinue;
  }
  virtual void OnEnd(const Summary& /*summary*/) {}
};

}  // namespace kinetune::solvers

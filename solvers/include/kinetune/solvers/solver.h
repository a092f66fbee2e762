#pragma once
// One call for every solver (ensmallen's Optimize, pagmo's algorithm): problem + start +
// observers -> Summary, with the options held by the solver object.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kinetune/solvers/observer.h"
#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/problem.h"
#include "kinetune/solvers/solver_context.h"
#include "kinetune/solvers/start.h"
#include "kinetune/solvers/stop_criteria.h"
#include "kinetune/solvers/summary.h"

namespace kinetune::solvers {

class Solver {
 public:
  virtual ~Solver() = default;

  /// The registry name ("firefly", "cfa", "abc", "cfa_abc").
  virtual std::string Name() const = 0;
  /// Validates the options; the message names struct, field, value and rule.
  virtual bool IsValid(std::string* why) const = 0;
  /// Every option and its value, keyed as in the registry's OptionMap (for reports/configs).
  virtual OptionMap GetOptions() const = 0;
  virtual const SolverOptions& common_options() const = 0;
  virtual std::unique_ptr<Solver> Clone() const = 0;

  /// Minimises `problem`. Never throws and never exits: invalid options, bounds or start, and
  /// exceptions thrown by the problem, come back as a Summary with a failure reason and message.
  /// OnBegin and OnEnd are fired once each when the run starts (not for invalid input).
  Summary Minimize(const Problem& problem, const Start& start,
                   std::span<Observer* const> observers) const;
  Summary Minimize(const Problem& problem, const Start& start = {}) const {
    return Minimize(problem, start, std::span<Observer* const>{});
  }

 protected:
  /// The algorithm proper; follows the SolverContext iteration protocol.
  virtual void Run(SolverContext& context) const = 0;
};

}  // namespace kinetune::solvers

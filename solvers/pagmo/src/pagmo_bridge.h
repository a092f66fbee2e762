#pragma once
// The kinetune problem as a pagmo user-defined problem whose every evaluation goes through the
// SolverContext (kinetune counts, enforces the budget, keeps the best point, fires observers).
// Private to kinetune::solvers_pagmo.

#include <cstdint>
#include <exception>
#include <limits>
#include <pagmo/threading.hpp>
#include <pagmo/types.hpp>
#include <string>
#include <utility>
#include <vector>

#include "kinetune/solvers/solver_context.h"

namespace kinetune::solvers::pagmo_adapter {

/// Thrown from inside pagmo's evolve to end it: the budget refused an evaluation, or the run
/// was stopped at a generation boundary that lies inside an evolve call (bee_colony). pagmo has
/// no other way to be interrupted; what it had in its population is lost, the context is not.
struct EvolveHalted final : std::exception {
  const char* what() const noexcept override { return "pagmo evolve halted by kinetune"; }
};

/// State shared by every copy of the UDP (pagmo copies its problem into each population).
struct Bridge {
  SolverContext* context = nullptr;
  /// > 0: the algorithm runs several generations inside one evolve call, each exactly this many
  /// evaluations, and the bridge ends kinetune's iterations at those boundaries.
  std::int64_t evaluations_per_generation = 0;
  std::int64_t evaluations_in_call = 0;
  /// Best objective evaluated in the current generation (its population's best is pagmo's).
  double generation_best_f = std::numeric_limits<double>::infinity();
  std::int64_t generations_in_call = 0;
  bool halted = false;   ///< Set when a boundary's EndIteration stopped the run.
  bool refused = false;  ///< Set when the budget refused an evaluation.

  void BeginCall() {
    evaluations_in_call = 0;
    generations_in_call = 0;
    generation_best_f = std::numeric_limits<double>::infinity();
  }
  /// Counts one evaluation towards the in-call generation boundaries.
  void AfterEvaluation(double f);
};

class ContextProblem {
 public:
  ContextProblem() = default;  // pagmo requires a default-constructible UDP
  explicit ContextProblem(Bridge* bridge) : bridge_(bridge) {}

  pagmo::vector_double fitness(const pagmo::vector_double& x) const;
  /// Several decision vectors, concatenated; evaluated by the context as one batch (on its
  /// thread pool when parallel), counted in index order, so the result equals a serial loop.
  pagmo::vector_double batch_fitness(const pagmo::vector_double& xs) const;
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const;
  std::string get_name() const;
  /// pagmo must not call fitness from several threads: the context is single-threaded outside
  /// its own batches.
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }

 private:
  Bridge* bridge_ = nullptr;
};

}  // namespace kinetune::solvers::pagmo_adapter

#include "kinetune/solvers/solver.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>

namespace kinetune::solvers {

namespace {

Summary Failure(const Solver& solver, const Problem* problem, TerminationReason reason,
                std::string message) {
  Summary s;
  s.solver = solver.Name();
  if (problem != nullptr) {
    try {
      s.problem = problem->Name();
      s.dimension = problem->Dimension();
    } catch (...) {
      // A problem that cannot even name itself: the message below says what failed.
    }
  }
  s.seed = solver.common_options().seed;
  s.max_evaluations = solver.common_options().stop.max_evaluations;
  s.termination = reason;
  s.message = std::move(message);
  return s;
}

// The start must be usable as is: silently clipping a user's point would hide a mistake.
bool CheckStart(const Start& start, const Bounds& bounds, std::string* why) {
  const int n = bounds.Dimension();
  if (!start.values.empty() && start.values.size() != start.points.size()) {
    std::ostringstream os;
    os << "Start: " << start.values.size() << " values for " << start.points.size()
       << " points; give none or one per point";
    *why = os.str();
    return false;
  }
  for (std::size_t p = 0; p < start.points.size(); ++p) {
    const std::vector<double>& x = start.points[p];
    if (static_cast<int>(x.size()) != n) {
      std::ostringstream os;
      os << "Start: point " << p << " has " << x.size() << " coordinates; the problem has "
         << n;
      *why = os.str();
      return false;
    }
    for (int m = 0; m < n; ++m) {
      if (!std::isfinite(x[m]) || x[m] < bounds.lower[m] || x[m] > bounds.upper[m]) {
        std::ostringstream os;
        os << "Start: point " << p << " coordinate " << m << " = " << x[m]
           << "; must be finite and inside [" << bounds.lower[m] << ", " << bounds.upper[m]
           << "]";
        *why = os.str();
        return false;
      }
    }
  }
  return true;
}

}  // namespace

Summary Solver::Minimize(const Problem& problem, const Start& start,
                         std::span<Observer* const> observers) const {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!IsValid(&why)) return Failure(*this, &problem, TerminationReason::kInvalidOptions, why);

  Bounds bounds;
  int dimension = 0;
  try {
    bounds = problem.GetBounds();
    dimension = problem.Dimension();
  } catch (const std::exception& e) {
    return Failure(*this, &problem, TerminationReason::kProblemError,
                   std::string("problem threw while describing itself: ") + e.what());
  }
  if (!bounds.IsValid(&why)) {
    return Failure(*this, &problem, TerminationReason::kInvalidProblem,
                   "problem '" + problem.Name() + "': " + why);
  }
  if (bounds.Dimension() != dimension) {
    std::ostringstream os;
    os << "problem '" << problem.Name() << "': Dimension() = " << dimension
       << " but the bounds have " << bounds.Dimension() << " entries";
    return Failure(*this, &problem, TerminationReason::kInvalidProblem, os.str());
  }
  if (!CheckStart(start, bounds, &why)) {
    return Failure(*this, &problem, TerminationReason::kInvalidStart, why);
  }

  Summary summary;
  bool begun = false;
  try {
    SolverContext context(problem, std::move(bounds), start, common_options(), Name(),
                          observers);
    BeginInfo info{context.summary().solver, context.summary().problem, dimension,
                   common_options().seed, common_options().stop};
    for (Observer* observer : observers) observer->OnBegin(info);
    begun = true;
    Run(context);
    if (!context.stopped()) {
      // A solver returning without a stop reason is a bug; say so rather than guess.
      context.Stop(TerminationReason::kProblemError, "solver returned without a stop reason");
    }
    summary = std::move(context.summary());
    summary.evaluations = context.evaluations();
    summary.iterations = context.iteration();
    summary.best_f = context.best_f();
    summary.best_x = context.best_x();
  } catch (const std::exception& e) {
    summary = Failure(*this, &problem, TerminationReason::kProblemError,
                      std::string("exception during the run: ") + e.what());
  } catch (...) {
    summary = Failure(*this, &problem, TerminationReason::kProblemError,
                      "unknown exception during the run");
  }
  const std::int64_t max = summary.max_evaluations;
  summary.evaluation_overshoot = max > 0 ? std::max<std::int64_t>(0, summary.evaluations - max) : 0;
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (begun) {
    for (Observer* observer : observers) {
      try {
        observer->OnEnd(summary);
      } catch (...) {
        // OnEnd is the last word; a failing observer must not lose the result.
      }
    }
  }
  return summary;
}

}  // namespace kinetune::solvers

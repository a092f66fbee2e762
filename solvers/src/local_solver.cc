#include "kinetune/solvers/local_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace kinetune::solvers {

TerminationReason LocalTermination(LocalOutcome outcome, bool improved) {
  switch (outcome) {
    case LocalOutcome::kConverged: return TerminationReason::kConverged;
    case LocalOutcome::kStalled:
      return improved ? TerminationReason::kMaxIterations : TerminationReason::kProblemError;
    case LocalOutcome::kIterationLimit: return TerminationReason::kMaxIterations;
    case LocalOutcome::kTimeLimit: return TerminationReason::kTimeLimit;
    case LocalOutcome::kStopped: return TerminationReason::kUserStop;
    case LocalOutcome::kFailed: return TerminationReason::kProblemError;
    case LocalOutcome::kInvalidOptions: return TerminationReason::kInvalidOptions;
  }
  return TerminationReason::kProblemError;
}

bool CheckLocalRestarts(const char* struct_name, LocalRestarts restarts, const StopCriteria& stop,
                        std::string* why) {
  if (restarts != LocalRestarts::kFillBudget || stop.max_evaluations > 0 ||
      stop.time_limit_s > 0.0) {
    return true;
  }
  if (why != nullptr) {
    *why = std::string(struct_name) +
           "::restarts = fill_budget; needs a budget to fill: max_evaluations > 0 or "
           "time_limit_s > 0";
  }
  return false;
}

LocalSolverRun::LocalSolverRun(SolverContext& context)
    : context_(context),
      best_f_(std::numeric_limits<double>::infinity()),
      last_iterate_f_(std::numeric_limits<double>::infinity()) {}

void ShrinkSampledPoints(const SolverContext& context, double scale,
                         std::vector<std::vector<double>>* population) {
  if (scale == 1.0) return;
  const Bounds& b = context.bounds();
  for (std::size_t p = context.start().points.size(); p < population->size(); ++p) {
    std::vector<double>& x = (*population)[p];
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double c = 0.5 * (b.lower[i] + b.upper[i]);
      x[i] = std::clamp(c + scale * (x[i] - c), b.lower[i], b.upper[i]);
    }
  }
}

bool LocalSolverRun::Begin(std::vector<double>* x0, double* f0, double start_scale) {
  std::vector<std::vector<double>> population = context_.InitialPopulation(1);
  ShrinkSampledPoints(context_, start_scale, &population);
  const std::vector<double> f = context_.EvaluateInitial(population);
  initial_evaluations_ = context_.evaluations();
  forwarded_evaluations_ = initial_evaluations_;
  *x0 = population.front();
  *f0 = f.front();
  if (std::isfinite(*f0)) Offer(*x0, *f0);
  last_iterate_f_ = *f0;
  return !context_.stopped();
}

bool LocalSolverRun::BeginConstrained(
    std::vector<double>* x0, double* f0, double start_scale,
    const std::function<bool(std::span<const double>)>& feasible) {
  std::vector<std::vector<double>> population = context_.InitialPopulation(1);
  ShrinkSampledPoints(context_, start_scale, &population);
  if (feasible(population.front())) {
    // As an unconstrained start (the framework evaluates it, unless the Start gave its value).
    const std::vector<double> f = context_.EvaluateInitial(population);
    initial_evaluations_ = context_.evaluations();
    forwarded_evaluations_ = initial_evaluations_;
    *x0 = population.front();
    *f0 = f.front();
    if (std::isfinite(*f0)) Offer(*x0, *f0);
    last_iterate_f_ = *f0;
    return !context_.stopped();
  }
  *x0 = population.front();
  const std::vector<double>& values = context_.start().values;
  if (!context_.start().points.empty() && !values.empty()) {
    *f0 = values.front();
  } else if (Admit(&LocalEvaluationCounts::objective)) {
    *f0 = context_.problem().Evaluate(*x0);
  } else {
    *f0 = std::numeric_limits<double>::infinity();
    return false;
  }
  if (std::isnan(*f0)) *f0 = std::numeric_limits<double>::infinity();
  last_iterate_f_ = *f0;
  // No feasible point yet: the run's history starts at +infinity.
  context_.summary().initial_f = std::numeric_limits<double>::infinity();
  context_.summary().history.push_back(
      HistoryRecord{0, Evaluations(), std::numeric_limits<double>::infinity(),
                    context_.ElapsedSeconds()});
  return true;
}

bool LocalSolverRun::Admit(std::int64_t LocalEvaluationCounts::*kind) {
  const std::int64_t budget = context_.options().stop.max_evaluations;
  if (budget > 0 && Evaluations() >= budget) {
    std::ostringstream os;
    os << Evaluations() << " evaluations, budget " << budget
       << " (the local solver's next evaluation was refused)";
    context_.Stop(TerminationReason::kBudgetExhausted, os.str());
    return false;
  }
  ++(counts_.*kind);
  return true;
}

double LocalSolverRun::EvaluateAndOffer(std::span<const double> x) {
  if (!Admit(&LocalEvaluationCounts::objective)) return std::numeric_limits<double>::infinity();
  double f = context_.problem().Evaluate(x);
  if (std::isnan(f)) f = std::numeric_limits<double>::infinity();
  Offer(x, f);
  return f;
}

void LocalSolverRun::Offer(std::span<const double> x, double f) {
  if (f < best_f_ || (best_x_.empty() && !std::isnan(f))) {
    best_f_ = f;
    best_x_.assign(x.begin(), x.end());
  }
}

bool LocalSolverRun::EndIteration(double iterate_f) {
  last_iterate_f_ = std::isnan(iterate_f) ? std::numeric_limits<double>::infinity() : iterate_f;
  IterationRecord record;
  record.solver = context_.summary().solver;
  record.evaluations = Evaluations();
  record.best_f = best_f_;
  record.best_x = best_x_;
  record.population_best_f = std::max(last_iterate_f_, best_f_);
  record.elapsed_s = context_.ElapsedSeconds();
  forwarded_evaluations_ = record.evaluations;
  if (context_.ForwardStageIteration(record, 0) == ObserverAction::kStop) {
    context_.Stop(TerminationReason::kUserStop, "stopped by an observer");
    return false;
  }
  const StopCriteria& s = context_.options().stop;
  std::ostringstream os;
  if (best_f_ <= s.target_f) {
    os << "best objective " << best_f_ << " <= target_f " << s.target_f;
    context_.Stop(TerminationReason::kTargetReached, os.str());
  } else if (s.max_evaluations > 0 && Evaluations() >= s.max_evaluations) {
    os << Evaluations() << " evaluations, budget " << s.max_evaluations
       << " (spent by the end of an iteration of the local solver)";
    context_.Stop(TerminationReason::kBudgetExhausted, os.str());
  } else if (s.max_iterations > 0 && context_.iteration() >= s.max_iterations) {
    os << context_.iteration() << " iterations, max_iterations " << s.max_iterations;
    context_.Stop(TerminationReason::kMaxIterations, os.str());
  } else if (s.time_limit_s > 0.0 && context_.ElapsedSeconds() >= s.time_limit_s) {
    os << "time limit " << s.time_limit_s << " s";
    context_.Stop(TerminationReason::kTimeLimit, os.str());
  }
  return !context_.stopped();
}

void LocalSolverRun::Finish(TerminationReason reason, const std::string& message) {
  if (Evaluations() > forwarded_evaluations_) {
    // Evaluations after the library's last reported iteration (a final line search, a last
    // evaluation for its own summary): one more record keeps the counts exact.
    IterationRecord record;
    record.solver = context_.summary().solver;
    record.evaluations = Evaluations();
    record.best_f = best_f_;
    record.best_x = best_x_;
    record.population_best_f = std::max(last_iterate_f_, best_f_);
    record.elapsed_s = context_.ElapsedSeconds();
    forwarded_evaluations_ = record.evaluations;
    if (context_.ForwardStageIteration(record, 0) == ObserverAction::kStop) {
      context_.Stop(TerminationReason::kUserStop, "stopped by an observer");
    }
  }
  context_.AddCounter("objective_evaluations", counts_.objective);
  context_.AddCounter("gradient_evaluations", counts_.gradient);
  context_.AddCounter("residual_evaluations", counts_.residual);
  context_.AddCounter("jacobian_evaluations", counts_.jacobian);
  if (counts_.constraint + counts_.constraint_jacobian > 0) {
    context_.AddCounter("constraint_evaluations", counts_.constraint);
    context_.AddCounter("constraint_jacobian_evaluations", counts_.constraint_jacobian);
  }
  context_.Stop(reason, message);
}

void LocalSolverRun::Finish(LocalOutcome outcome, const std::string& message) {
  const double initial = context_.summary().initial_f;
  const bool improved = !best_x_.empty() && std::isfinite(best_f_) && best_f_ < initial;
  context_.AddCounter("converged", outcome == LocalOutcome::kConverged ? 1 : 0);
  context_.AddCounter("stalled", outcome == LocalOutcome::kStalled ? 1 : 0);
  std::string text = message;
  if (outcome == LocalOutcome::kStalled || outcome == LocalOutcome::kFailed) {
    std::ostringstream os;
    if (best_x_.empty() || !std::isfinite(best_f_)) {
      os << "; no usable point was found";
    } else {
      os << "; the best point found (f = " << best_f_ << (improved ? ", improved on the start" : "")
         << ") is kept";
    }
    text += os.str();
  }
  Finish(LocalTermination(outcome, improved), text);
}

}  // namespace kinetune::solvers

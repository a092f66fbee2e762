#include "kinetune/solvers/summary.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace kinetune::solvers {

std::string_view TerminationReasonName(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kBudgetExhausted: return "budget_exhausted";
    case TerminationReason::kMaxIterations: return "max_iterations";
    case TerminationReason::kTargetReached: return "target_reached";
    case TerminationReason::kConverged: return "converged";
    case TerminationReason::kTimeLimit: return "time_limit";
    case TerminationReason::kUserStop: return "user_stop";
    case TerminationReason::kInvalidOptions: return "invalid_options";
    case TerminationReason::kInvalidProblem: return "invalid_problem";
    case TerminationReason::kInvalidStart: return "invalid_start";
    case TerminationReason::kNonFiniteStart: return "non_finite_start";
    case TerminationReason::kProblemError: return "problem_error";
  }
  return "unknown";
}

bool IsFailure(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kInvalidOptions:
    case TerminationReason::kInvalidProblem:
    case TerminationReason::kInvalidStart:
    case TerminationReason::kNonFiniteStart:
    case TerminationReason::kProblemError:
      return true;
    default:
      return false;
  }
}

bool Summary::Ok() const { return !IsFailure(termination) && std::isfinite(best_f); }

namespace {
std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", v);
  return buffer;
}
}  // namespace

std::string Summary::BriefReport() const {
  std::ostringstream os;
  os << solver << " on " << problem << " (n=" << dimension
     << "): " << TerminationReasonName(termination);
  if (IsFailure(termination)) {
    os << ": " << message;
    return os.str();
  }
  os << ", f " << Num(initial_f) << " -> " << Num(best_f) << ", " << evaluations
     << " evaluations, " << iterations << " iterations, " << Num(wall_time_s) << " s, seed "
     << seed;
  return os.str();
}

std::string Summary::FullReport() const {
  std::ostringstream os;
  os << "Solver            " << solver << "\n"
     << "Problem           " << problem << " (dimension " << dimension << ")\n"
     << "Termination       " << TerminationReasonName(termination) << "\n"
     << "Message           " << message << "\n"
     << "Seed              " << seed << "\n"
     << "Threads           " << threads << "\n"
     << "Initial f         " << Num(initial_f) << "\n"
     << "Best f            " << Num(best_f) << "\n"
     << "Evaluations       " << evaluations;
  if (max_evaluations > 0) {
    os << " of " << max_evaluations << " (overshoot " << evaluation_overshoot << ")";
  }
  os << "\n"
     << "Iterations        " << iterations << "\n"
     << "Wall time         " << Num(wall_time_s) << " s\n";
  for (const auto& [name, count] : counters) {
    os << "Counter           " << name << " = " << count << "\n";
  }
  for (const Summary& stage : stages) {
    os << "Stage             " << stage.BriefReport() << "\n";
  }
  if (!history.empty()) {
    os << "History (iteration, evaluations, best f):\n";
    // At most ~20 rows: a report, not a dump (the CSV observer has every row).
    const std::size_t step = history.size() > 20 ? history.size() / 20 : 1;
    for (std::size_t i = 0; i < history.size(); i += step) {
      const HistoryRecord& h = history[i];
      os << "  " << h.iteration << ", " << h.evaluations << ", " << Num(h.best_f) << "\n";
    }
    if ((history.size() - 1) % step != 0) {
      const HistoryRecord& h = history.back();
      os << "  " << h.iteration << ", " << h.evaluations << ", " << Num(h.best_f) << "\n";
    }
  }
  return os.str();
}

}  // namespace kinetune::solvers

#include "kinetune/solvers/observers.h"

#include <cstdio>
#include <string>

namespace kinetune::solvers {

namespace {
std::string Num(double v, const char* format = "%.6g") {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), format, v);
  return buffer;
}
}  // namespace

void ProgressObserver::OnBegin(const BeginInfo& info) {
  last_print_s_ = -1.0;
  os_ << info.solver << " on " << info.problem << " (n=" << info.dimension << ", seed "
      << info.seed << ")\n";
}

ObserverAction ProgressObserver::OnIteration(const IterationRecord& record) {
  // Throttled by wall time so that a fast run does not flood the terminal.
  if (last_print_s_ < 0.0 || record.elapsed_s - last_print_s_ >= min_interval_s_) {
    last_print_s_ = record.elapsed_s;
    os_ << "  " << record.solver << " it " << record.iteration << "  evals "
        << record.evaluations << "  best " << Num(record.best_f) << "  "
        << Num(record.elapsed_s, "%.2f") << " s\n";
    os_.flush();
  }
  return ObserverAction::kContinue;
}

void ProgressObserver::OnEnd(const Summary& summary) {
  os_ << "  " << summary.BriefReport() << "\n";
}

void CsvHistoryObserver::OnBegin(const BeginInfo&) {
  os_ << "solver,iteration,evaluations,best_f,elapsed_s\n";
}

ObserverAction CsvHistoryObserver::OnIteration(const IterationRecord& record) {
  os_ << record.solver << "," << record.iteration << "," << record.evaluations << ","
      << Num(record.best_f, "%.17g") << "," << Num(record.elapsed_s, "%.6f") << "\n";
  return ObserverAction::kContinue;
}

void CsvHistoryObserver::OnEnd(const Summary&) { os_.flush(); }

ObserverAction TimeLimitObserver::OnIteration(const IterationRecord&) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return elapsed >= seconds_ ? ObserverAction::kStop : ObserverAction::kContinue;
}

ObserverAction RecordingObserver::OnIteration(const IterationRecord& record) {
  entries.push_back(Entry{std::string(record.solver), record.iteration, record.evaluations,
                          record.best_f, record.population_best_f,
                          std::vector<double>(record.best_x.begin(), record.best_x.end())});
  if (stop_after_ > 0 && static_cast<int>(entries.size()) >= stop_after_) {
    return ObserverAction::kStop;
  }
  return ObserverAction::kContinue;
}

}  // namespace kinetune::solvers

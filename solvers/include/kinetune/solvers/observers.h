#pragma once
// Built-in observers: a progress line, a CSV history, stop at target, time limit, user stop flag,
// and a recorder that keeps every record (for studies and tests).

#include <atomic>
#include <chrono>
#include <ostream>
#include <string>
#include <vector>

#include "kinetune/solvers/observer.h"

namespace kinetune::solvers {

/// Prints "solver it N  evals E  best F  T s" to `os`, at most once per `min_interval_s`
/// (the first and the last iteration are always printed, and a closing line at the end).
class ProgressObserver final : public Observer {
 public:
  explicit ProgressObserver(std::ostream& os, double min_interval_s = 1.0)
      : os_(os), min_interval_s_(min_interval_s) {}
  void OnBegin(const BeginInfo& info) override;
  ObserverAction OnIteration(const IterationRecord& record) override;
  void OnEnd(const Summary& summary) override;

 private:
  std::ostream& os_;
  double min_interval_s_;
  double last_print_s_ = -1.0;
};

/// Writes the best-so-far history as CSV: solver,iteration,evaluations,best_f,elapsed_s.
/// Writes to a stream so that the caller decides about files (and atomic renames).
class CsvHistoryObserver final : public Observer {
 public:
  explicit CsvHistoryObserver(std::ostream& os) : os_(os) {}
  void OnBegin(const BeginInfo& info) override;
  ObserverAction OnIteration(const IterationRecord& record) override;
  void OnEnd(const Summary& summary) override;

 private:
  std::ostream& os_;
};

/// Stops once the best objective is <= target.
class StopAtTargetObserver final : public Observer {
 public:
  explicit StopAtTargetObserver(double target) : target_(target) {}
  ObserverAction OnIteration(const IterationRecord& record) override {
    return record.best_f <= target_ ? ObserverAction::kStop : ObserverAction::kContinue;
  }

 private:
  double target_;
};

/// Stops once `seconds` of wall time have passed since OnBegin.
class TimeLimitObserver final : public Observer {
 public:
  explicit TimeLimitObserver(double seconds) : seconds_(seconds) {}
  void OnBegin(const BeginInfo&) override { start_ = std::chrono::steady_clock::now(); }
  ObserverAction OnIteration(const IterationRecord&) override;

 private:
  double seconds_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Stops when *flag becomes true (set it from a signal handler or another thread).
class UserStopObserver final : public Observer {
 public:
  explicit UserStopObserver(const std::atomic<bool>* flag) : flag_(flag) {}
  ObserverAction OnIteration(const IterationRecord&) override {
    return flag_ != nullptr && flag_->load() ? ObserverAction::kStop : ObserverAction::kContinue;
  }

 private:
  const std::atomic<bool>* flag_;
};

/// Keeps every event: how many OnBegin / OnEnd calls, and a copy of each iteration record.
/// Optionally asks to stop after `stop_after_iterations` records (0 = never).
class RecordingObserver final : public Observer {
 public:
  struct Entry {
    std::string solver;
    int iteration = 0;
    std::int64_t evaluations = 0;
    double best_f = 0.0;
    double population_best_f = 0.0;
    std::vector<double> best_x;
  };
  explicit RecordingObserver(int stop_after_iterations = 0)
      : stop_after_(stop_after_iterations) {}
  void OnBegin(const BeginInfo&) override { ++begin_calls; }
  ObserverAction OnIteration(const IterationRecord& record) override;
  void OnEnd(const Summary&) override { ++end_calls; }

  int begin_calls = 0;
  int end_calls = 0;
  std::vector<Entry> entries;

 private:
  int stop_after_;
};

}  // namespace kinetune::solvers

#pragma once
// Ctrl-C while a solver runs without the GIL: Python only sees a signal when asked, so the run
// asks at the end of every iteration, stops there like any observer-stopped run (the best so
// far is kept), and the caller raises the KeyboardInterrupt once it holds the GIL again.

#include <optional>

#include <pybind11/pybind11.h>

#include "kinetune/solvers/observer.h"

namespace kinetune::python {

class InterruptObserver final : public solvers::Observer {
 public:
  solvers::ObserverAction OnIteration(const solvers::IterationRecord&) override {
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() == 0) return solvers::ObserverAction::kContinue;
    error_.emplace();  // fetches the KeyboardInterrupt that PyErr_CheckSignals raised
    return solvers::ObserverAction::kStop;
  }
  bool interrupted() const { return error_.has_value(); }
  /// Raises the interrupt, if there was one (the GIL must be held).
  void RethrowInterrupt() {
    if (!error_) return;
    error_->restore();
    error_.reset();
    throw pybind11::error_already_set();
  }

 private:
  std::optional<pybind11::error_already_set> error_;
};

}  // namespace kinetune::python

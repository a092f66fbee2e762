#pragma once
// A problem written in Python, seen by kinetune's solvers as a solvers::Problem.
//
// The object needs `dimension` (an int, or a method returning one), `bounds` (a pair
// (lower, upper) of arrays, or a method returning one) and `evaluate(x) -> float`. Optional:
//   evaluate_with_gradient(x) -> (f, gradient)   otherwise central differences of evaluate;
//   residuals(x) -> array r with sum r**2 == f   for ceres (least squares); its Jacobian from
//   residuals_jacobian(x) -> array (len(r), n)   otherwise central differences of residuals.
// Every call into Python takes the GIL, so the solver may call from any thread. A Python
// exception stops the run (the solver sees a std::runtime_error and reports a problem error)
// and is kept, so that minimize raises it again.

#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "kinetune/solvers/problem.h"

namespace kinetune::python {

class PythonProblem final : public solvers::Problem {
 public:
  /// Reads dimension and bounds (and the number of residuals) once; the GIL must be held.
  /// ValueError / TypeError when the object does not follow the protocol above.
  explicit PythonProblem(pybind11::object object);
  ~PythonProblem() override;  // the GIL must be held

  std::string Name() const override { return name_; }
  int Dimension() const override { return dimension_; }
  solvers::Bounds GetBounds() const override { return bounds_; }
  double Evaluate(std::span<const double> x) const override;

  bool HasGradient() const override { return true; }
  double EvaluateWithGradient(std::span<const double> x,
                              std::span<double> gradient) const override;

  bool HasResiduals() const override { return num_residuals_ > 0; }
  int NumResiduals() const override { return num_residuals_; }
  bool EvaluateResiduals(std::span<const double> x, std::span<double> residuals,
                         std::span<double> jacobian) const override;

  /// The first Python exception raised during the run, raised again (the GIL must be held);
  /// nothing when there was none.
  void RethrowPythonError() const;

 private:
  // Evaluations of the Python functions; the GIL must be held.
  double CallEvaluate(std::span<const double> x) const;
  void CallResiduals(std::span<const double> x, std::span<double> residuals) const;
  // Keeps `error` for RethrowPythonError and throws what the solver framework catches.
  [[noreturn]] void Fail(pybind11::error_already_set& error) const;
  // Central-difference step for coordinate i at x, kept inside the box: {h_minus, h_plus}.
  std::pair<double, double> Steps(std::span<const double> x, int i) const;

  pybind11::object object_;
  pybind11::object evaluate_;
  pybind11::object evaluate_with_gradient_;  // None when not given
  pybind11::object residuals_;               // None when not given
  pybind11::object residuals_jacobian_;      // None when not given
  std::string name_;
  int dimension_ = 0;
  solvers::Bounds bounds_;
  int num_residuals_ = 0;

  mutable std::mutex error_mutex_;
  mutable std::optional<pybind11::error_already_set> error_;
};

}  // namespace kinetune::python

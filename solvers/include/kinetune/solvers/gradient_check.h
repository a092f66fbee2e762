#pragma once
// Derivative checks by central finite differences (in the spirit of Ceres' GradientChecker):
// the gradient of a problem's objective, the Jacobian of its residuals and the Jacobian of its
// constraints, against
//     d f / d x_i ~ (f(x + h_i e_i) - f(x - h_i e_i)) / (2 h_i),   h_i = step * max(1, |x_i|),
// optionally refined by one Richardson extrapolation, (4 D(h/2) - D(h)) / 3, whose error is
// O(h^4) instead of O(h^2).

#include <span>
#include <vector>

#include "kinetune/solvers/problem.h"

namespace kinetune::solvers {

struct DerivativeCheckOptions {
  double step = 1e-5;      ///< relative step h (see above); must be > 0
  bool richardson = true;  ///< refine the central difference by Richardson extrapolation
};

/// How far an analytic derivative (gradient or Jacobian, flattened row-major) is from the
/// finite-difference one.
struct DerivativeCheckResult {
  std::vector<double> analytic;
  std::vector<double> numeric;
  int rows = 1;                      ///< 1 for a gradient
  int cols = 0;
  double max_abs_error = 0.0;        ///< max over entries of |analytic - numeric|
  double scale = 0.0;                ///< max over entries of |numeric| (the inf-norm)
  /// max_abs_error / scale (0 when both are 0): the error relative to the derivative's size.
  double relative_error = 0.0;
  /// The worst entry-wise relative error |a - n| / max(|a|, |n|) over the entries whose size is
  /// at least 1e-6 * scale (smaller ones are rounding noise of the difference quotient).
  double worst_entry_relative_error = 0.0;
  int worst_row = -1;                ///< entry with the largest |analytic - numeric|
  int worst_col = -1;
  bool finite = true;                ///< every value evaluated was finite
};

/// Problem::EvaluateWithGradient against differences of Problem::Evaluate (needs HasGradient).
DerivativeCheckResult CheckGradient(const Problem& problem, std::span<const double> x,
                                    const DerivativeCheckOptions& options = {});
/// The residual Jacobian of EvaluateResiduals against differences of its residuals (needs
/// HasResiduals).
DerivativeCheckResult CheckResidualJacobian(const Problem& problem, std::span<const double> x,
                                            const DerivativeCheckOptions& options = {});
/// The constraint Jacobian of EvaluateConstraints against differences of the constraint values
/// (needs HasConstraints).
DerivativeCheckResult CheckConstraintJacobian(const Problem& problem, std::span<const double> x,
                                              const DerivativeCheckOptions& options = {});

}  // namespace kinetune::solvers

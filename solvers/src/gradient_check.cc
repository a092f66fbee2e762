#include "kinetune/solvers/gradient_check.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace kinetune::solvers {

namespace {

// values(x, out) fills `out` (m entries) and returns whether they are finite.
using VectorFunction = std::function<bool(std::span<const double>, std::span<double>)>;

// Column j of the Jacobian of `f` by central differences (and Richardson), into numeric[:, j].
bool DifferenceColumns(const VectorFunction& f, std::span<const double> x0, int m,
                       const DerivativeCheckOptions& o, std::vector<double>* numeric) {
  const int n = static_cast<int>(x0.size());
  std::vector<double> x(x0.begin(), x0.end());
  std::vector<double> plus(m), minus(m), coarse(m);
  bool finite = true;
  auto central = [&](int j, double h, std::vector<double>* out) {
    x[j] = x0[j] + h;
    finite = f(x, plus) && finite;
    x[j] = x0[j] - h;
    finite = f(x, minus) && finite;
    x[j] = x0[j];
    // The step actually taken (x + h may round).
    const double taken = (x0[j] + h) - (x0[j] - h);
    for (int r = 0; r < m; ++r) (*out)[r] = (plus[r] - minus[r]) / taken;
  };
  std::vector<double> fine(m);
  for (int j = 0; j < n; ++j) {
    const double h = o.step * std::max(1.0, std::abs(x0[j]));
    central(j, h, &coarse);
    if (o.richardson) {
      central(j, 0.5 * h, &fine);
      for (int r = 0; r < m; ++r) coarse[r] = (4.0 * fine[r] - coarse[r]) / 3.0;
    }
    for (int r = 0; r < m; ++r) (*numeric)[static_cast<std::size_t>(r) * n + j] = coarse[r];
  }
  return finite;
}

void Compare(DerivativeCheckResult* result) {
  const std::size_t size = result->analytic.size();
  double scale = 0.0;
  for (double v : result->numeric) scale = std::max(scale, std::abs(v));
  result->scale = scale;
  double worst = 0.0;
  double worst_rel = 0.0;
  for (std::size_t i = 0; i < size; ++i) {
    const double a = result->analytic[i];
    const double b = result->numeric[i];
    const double error = std::abs(a - b);
    if (!std::isfinite(a) || !std::isfinite(b)) result->finite = false;
    if (error > worst || result->worst_row < 0) {
      worst = error;
      result->worst_row = static_cast<int>(i) / result->cols;
      result->worst_col = static_cast<int>(i) % result->cols;
    }
    const double size_ab = std::max(std::abs(a), std::abs(b));
    if (size_ab >= 1e-6 * scale && size_ab > 0) worst_rel = std::max(worst_rel, error / size_ab);
  }
  result->max_abs_error = worst;
  result->relative_error = scale > 0 ? worst / scale : (worst > 0 ? INFINITY : 0.0);
  result->worst_entry_relative_error = worst_rel;
}

void CheckOptions(const DerivativeCheckOptions& o) {
  if (!(o.step > 0) || !std::isfinite(o.step)) {
    throw std::invalid_argument("DerivativeCheckOptions::step must be a finite number > 0");
  }
}

}  // namespace

DerivativeCheckResult CheckGradient(const Problem& problem, std::span<const double> x,
                                    const DerivativeCheckOptions& options) {
  CheckOptions(options);
  const int n = problem.Dimension();
  DerivativeCheckResult result;
  result.cols = n;
  result.analytic.resize(n);
  result.numeric.resize(n);
  const double f = problem.EvaluateWithGradient(x, result.analytic);
  result.finite = std::isfinite(f);
  const VectorFunction objective = [&problem](std::span<const double> xx, std::span<double> out) {
    out[0] = problem.Evaluate(xx);
    return std::isfinite(out[0]);
  };
  result.finite = DifferenceColumns(objective, x, 1, options, &result.numeric) && result.finite;
  const bool finite = result.finite;
  Compare(&result);
  result.finite = result.finite && finite;
  return result;
}

DerivativeCheckResult CheckResidualJacobian(const Problem& problem, std::span<const double> x,
                                            const DerivativeCheckOptions& options) {
  CheckOptions(options);
  const int n = problem.Dimension();
  const int m = problem.NumResiduals();
  DerivativeCheckResult result;
  result.rows = m;
  result.cols = n;
  result.analytic.resize(static_cast<std::size_t>(m) * n);
  result.numeric.resize(static_cast<std::size_t>(m) * n);
  std::vector<double> r(m);
  result.finite = problem.EvaluateResiduals(x, r, result.analytic);
  const VectorFunction residuals = [&problem](std::span<const double> xx, std::span<double> out) {
    return problem.EvaluateResiduals(xx, out, {});
  };
  result.finite = DifferenceColumns(residuals, x, m, options, &result.numeric) && result.finite;
  const bool finite = result.finite;
  Compare(&result);
  result.finite = result.finite && finite;
  return result;
}

DerivativeCheckResult CheckConstraintJacobian(const Problem& problem, std::span<const double> x,
                                              const DerivativeCheckOptions& options) {
  CheckOptions(options);
  const int n = problem.Dimension();
  const int m = problem.NumConstraints();
  DerivativeCheckResult result;
  result.rows = m;
  result.cols = n;
  result.analytic.resize(static_cast<std::size_t>(m) * n);
  result.numeric.resize(static_cast<std::size_t>(m) * n);
  std::vector<double> c(m);
  result.finite = problem.EvaluateConstraints(x, c, result.analytic);
  const VectorFunction constraints = [&problem](std::span<const double> xx,
                                                std::span<double> out) {
    return problem.EvaluateConstraints(xx, out, {});
  };
  result.finite = DifferenceColumns(constraints, x, m, options, &result.numeric) && result.finite;
  const bool finite = result.finite;
  Compare(&result);
  result.finite = result.finite && finite;
  return result;
}

}  // namespace kinetune::solvers

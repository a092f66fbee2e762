#pragma once
// Small problems with known minima and derivatives, for the gradient-based solvers' tests.

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinetune/solvers/problem.h"

namespace kinetune::solvers::testing {

/// Chained Rosenbrock f = sum_{i<n-1} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2 as least squares:
/// r_{2i} = 10 (x_{i+1} - x_i^2), r_{2i+1} = 1 - x_i. Minimum f = 0 at x = (1, ..., 1).
class ChainedRosenbrock : public Problem {
 public:
  explicit ChainedRosenbrock(int n, double lo = -2.0, double hi = 2.0,
                             bool residuals = true, bool gradient = true)
      : n_(n), lo_(lo), hi_(hi), residuals_(residuals), gradient_(gradient) {}
  std::string Name() const override { return "chained_rosenbrock"; }
  int Dimension() const override { return n_; }
  Bounds GetBounds() const override {
    return Bounds{std::vector<double>(n_, lo_), std::vector<double>(n_, hi_)};
  }
  double Evaluate(std::span<const double> x) const override {
    double f = 0.0;
    for (int i = 0; i + 1 < n_; ++i) {
      const double a = 10.0 * (x[i + 1] - x[i] * x[i]);
      const double b = 1.0 - x[i];
      f += a * a + b * b;
    }
    return f;
  }
  bool HasGradient() const override { return gradient_; }
  double EvaluateWithGradient(std::span<const double> x, std::span<double> g) const override {
    std::fill(g.begin(), g.end(), 0.0);
    for (int i = 0; i + 1 < n_; ++i) {
      const double a = 10.0 * (x[i + 1] - x[i] * x[i]);
      const double b = 1.0 - x[i];
      g[i] += 2.0 * a * (-20.0 * x[i]) - 2.0 * b;
      g[i + 1] += 2.0 * a * 10.0;
    }
    return Evaluate(x);
  }
  bool HasResiduals() const override { return residuals_; }
  int NumResiduals() const override { return residuals_ ? 2 * (n_ - 1) : 0; }
  bool EvaluateResiduals(std::span<const double> x, std::span<double> r,
                         std::span<double> jac) const override {
    if (!jac.empty()) std::fill(jac.begin(), jac.end(), 0.0);
    for (int i = 0; i + 1 < n_; ++i) {
      r[2 * i] = 10.0 * (x[i + 1] - x[i] * x[i]);
      r[2 * i + 1] = 1.0 - x[i];
      if (!jac.empty()) {
        jac[(2 * i) * n_ + i] = -20.0 * x[i];
        jac[(2 * i) * n_ + i + 1] = 10.0;
        jac[(2 * i + 1) * n_ + i] = -1.0;
      }
    }
    return true;
  }

 private:
  int n_;
  double lo_, hi_;
  bool residuals_, gradient_;
};

/// Forwards every capability of another problem, counts calls by kind and records every point
/// at which anything was evaluated (thread-safe).
class Spy : public Problem {
 public:
  explicit Spy(const Problem& inner) : inner_(inner) {}
  std::string Name() const override { return inner_.Name(); }
  int Dimension() const override { return inner_.Dimension(); }
  Bounds GetBounds() const override { return inner_.GetBounds(); }
  double Evaluate(std::span<const double> x) const override {
    Record(x);
    ++objective;
    return inner_.Evaluate(x);
  }
  bool HasGradient() const override { return inner_.HasGradient(); }
  double EvaluateWithGradient(std::span<const double> x, std::span<double> g) const override {
    Record(x);
    ++gradient;
    return inner_.EvaluateWithGradient(x, g);
  }
  bool HasResiduals() const override { return inner_.HasResiduals(); }
  int NumResiduals() const override { return inner_.NumResiduals(); }
  bool EvaluateResiduals(std::span<const double> x, std::span<double> r,
                         std::span<double> jac) const override {
    Record(x);
    ++(jac.empty() ? residual : jacobian);
    return inner_.EvaluateResiduals(x, r, jac);
  }
  int NumConstraints() const override { return inner_.NumConstraints(); }
  ConstraintBounds GetConstraintBounds() const override { return inner_.GetConstraintBounds(); }
  bool EvaluateConstraints(std::span<const double> x, std::span<double> c,
                           std::span<double> jac) const override {
    Record(x);
    ++(jac.empty() ? constraint : constraint_jacobian);
    return inner_.EvaluateConstraints(x, c, jac);
  }
  std::vector<std::vector<double>> points() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return points_;
  }
  std::int64_t Total() const {
    return objective + gradient + residual + jacobian + constraint + constraint_jacobian;
  }

  mutable std::atomic<std::int64_t> objective{0}, gradient{0}, residual{0}, jacobian{0},
      constraint{0}, constraint_jacobian{0};

 private:
  void Record(std::span<const double> x) const {
    std::lock_guard<std::mutex> lock(mutex_);
    points_.emplace_back(x.begin(), x.end());
  }
  const Problem& inner_;
  mutable std::mutex mutex_;
  mutable std::vector<std::vector<double>> points_;
};

/// Rosenbrock whose objective and residuals are NaN where x_0 > `nan_above`.
class PartlyNaN : public ChainedRosenbrock {
 public:
  PartlyNaN(int n, double nan_above) : ChainedRosenbrock(n), nan_above_(nan_above) {}
  std::string Name() const override { return "partly_nan"; }
  double Evaluate(std::span<const double> x) const override {
    if (x[0] > nan_above_) return std::numeric_limits<double>::quiet_NaN();
    return ChainedRosenbrock::Evaluate(x);
  }
  double EvaluateWithGradient(std::span<const double> x, std::span<double> g) const override {
    const double f = ChainedRosenbrock::EvaluateWithGradient(x, g);
    return x[0] > nan_above_ ? std::numeric_limits<double>::quiet_NaN() : f;
  }
  bool EvaluateResiduals(std::span<const double> x, std::span<double> r,
                         std::span<double> jac) const override {
    ChainedRosenbrock::EvaluateResiduals(x, r, jac);
    if (x[0] > nan_above_) {
      r[0] = std::numeric_limits<double>::quiet_NaN();
      return false;
    }
    return true;
  }

 private:
  double nan_above_;
};

/// Rosenbrock that throws after `after` evaluations of any kind.
class ThrowsLater : public ChainedRosenbrock {
 public:
  ThrowsLater(int n, int after) : ChainedRosenbrock(n), after_(after) {}
  double Evaluate(std::span<const double> x) const override {
    Tick();
    return ChainedRosenbrock::Evaluate(x);
  }
  double EvaluateWithGradient(std::span<const double> x, std::span<double> g) const override {
    Tick();
    return ChainedRosenbrock::EvaluateWithGradient(x, g);
  }
  bool EvaluateResiduals(std::span<const double> x, std::span<double> r,
                         std::span<double> jac) const override {
    Tick();
    return ChainedRosenbrock::EvaluateResiduals(x, r, jac);
  }

 private:
  void Tick() const {
    if (++calls_ > after_) throw std::runtime_error("simulation diverged");
  }
  int after_;
  mutable std::atomic<int> calls_{0};
};

/// min sum (x_i - 2)^2 subject to sum x_i <= 1 and x_0 - x_1 = 0, on [-5, 5]^n: the solution is
/// x_i = 1 / n (f = n (2 - 1/n)^2).
class ConstrainedQuadratic : public Problem {
 public:
  explicit ConstrainedQuadratic(int n) : n_(n) {}
  std::string Name() const override { return "constrained_quadratic"; }
  int Dimension() const override { return n_; }
  Bounds GetBounds() const override {
    return Bounds{std::vector<double>(n_, -5.0), std::vector<double>(n_, 5.0)};
  }
  double Evaluate(std::span<const double> x) const override {
    double f = 0;
    for (double v : x) f += (v - 2) * (v - 2);
    return f;
  }
  bool HasGradient() const override { return true; }
  double EvaluateWithGradient(std::span<const double> x, std::span<double> g) const override {
    for (int i = 0; i < n_; ++i) g[i] = 2 * (x[i] - 2);
    return Evaluate(x);
  }
  int NumConstraints() const override { return 2; }
  ConstraintBounds GetConstraintBounds() const override {
    return {{-std::numeric_limits<double>::infinity(), 0.0}, {1.0, 0.0}};
  }
  bool EvaluateConstraints(std::span<const double> x, std::span<double> c,
                           std::span<double> jac) const override {
    c[0] = 0;
    for (double v : x) c[0] += v;
    c[1] = x[0] - x[1];
    if (!jac.empty()) {
      for (int i = 0; i < n_; ++i) {
        jac[i] = 1.0;
        jac[n_ + i] = i == 0 ? 1.0 : (i == 1 ? -1.0 : 0.0);
      }
    }
    return true;
  }
  double Solution() const { return n_ * (2 - 1.0 / n_) * (2 - 1.0 / n_); }

 private:
  int n_;
};

}  // namespace kinetune::solvers::testing

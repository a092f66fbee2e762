#pragma once
// Small problems for the solver tests.

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinetune/solvers/problem.h"

namespace kinetune::solvers::testing {

/// sum (x_i - c)^2 on [lo, hi]^n. With c outside the box the optimum sits on the boundary,
/// which pushes every move against the bounds.
class ShiftedSphere : public Problem {
 public:
  ShiftedSphere(int n, double c, double lo, double hi, double offset = 0.0)
      : n_(n), c_(c), lo_(lo), hi_(hi), offset_(offset) {}
  std::string Name() const override { return "shifted_sphere"; }
  int Dimension() const override { return n_; }
  Bounds GetBounds() const override {
    return Bounds{std::vector<double>(n_, lo_), std::vector<double>(n_, hi_)};
  }
  double Evaluate(std::span<const double> x) const override {
    double s = offset_;
    for (double v : x) s += (v - c_) * (v - c_);
    return s;
  }

 private:
  int n_;
  double c_, lo_, hi_, offset_;
};

/// Records every evaluated point (thread-safe) and counts calls, around another problem.
class RecordingProblem : public Problem {
 public:
  explicit RecordingProblem(const Problem& inner) : inner_(inner) {}
  std::string Name() const override { return inner_.Name(); }
  int Dimension() const override { return inner_.Dimension(); }
  Bounds GetBounds() const override { return inner_.GetBounds(); }
  double Evaluate(std::span<const double> x) const override {
    calls_.fetch_add(1);
    std::lock_guard<std::mutex> lock(mutex_);
    points_.emplace_back(x.begin(), x.end());
    return inner_.Evaluate(x);
  }
  std::int64_t calls() const { return calls_.load(); }
  std::vector<std::vector<double>> points() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return points_;
  }

 private:
  const Problem& inner_;
  mutable std::atomic<std::int64_t> calls_{0};
  mutable std::mutex mutex_;
  mutable std::vector<std::vector<double>> points_;
};

/// f(x) = value everywhere on [-1, 1]^n (a plateau).
class ConstantProblem : public Problem {
 public:
  ConstantProblem(int n, double value) : n_(n), value_(value) {}
  std::string Name() const override { return "constant"; }
  int Dimension() const override { return n_; }
  Bounds GetBounds() const override {
    return Bounds{std::vector<double>(n_, -1.0), std::vector<double>(n_, 1.0)};
  }
  double Evaluate(std::span<const double>) const override { return value_; }

 private:
  int n_;
  double value_;
};

/// A problem whose bounds are given verbatim (to test rejection of invalid boxes).
class BoxProblem : public Problem {
 public:
  BoxProblem(Bounds bounds, int dimension) : bounds_(std::move(bounds)), dimension_(dimension) {}
  std::string Name() const override { return "box"; }
  int Dimension() const override { return dimension_; }
  Bounds GetBounds() const override { return bounds_; }
  double Evaluate(std::span<const double> x) const override {
    double s = 0.0;
    for (double v : x) s += v * v;
    return s;
  }

 private:
  Bounds bounds_;
  int dimension_;
};

/// NaN on half of the box (x_0 > 0), sphere elsewhere.
class HalfNaNProblem : public Problem {
 public:
  explicit HalfNaNProblem(int n) : n_(n) {}
  std::string Name() const override { return "half_nan"; }
  int Dimension() const override { return n_; }
  Bounds GetBounds() const override {
    return Bounds{std::vector<double>(n_, -1.0), std::vector<double>(n_, 1.0)};
  }
  double Evaluate(std::span<const double> x) const override {
    if (x[0] > 0.0) return std::numeric_limits<double>::quiet_NaN();
    double s = 0.0;
    for (double v : x) s += v * v;
    return s;
  }

 private:
  int n_;
};

/// Throws on every evaluation.
class ThrowingProblem : public Problem {
 public:
  std::string Name() const override { return "throwing"; }
  int Dimension() const override { return 2; }
  Bounds GetBounds() const override { return Bounds{{-1, -1}, {1, 1}}; }
  double Evaluate(std::span<const double>) const override {
    throw std::runtime_error("simulation diverged");
  }
};

}  // namespace kinetune::solvers::testing

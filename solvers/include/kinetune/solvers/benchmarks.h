#pragma once
// Standard benchmark functions (paper Table 2) on the Problem interface.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "kinetune/solvers/problem.h"

namespace kinetune::solvers {

/// A benchmark with a box, a known minimum value and a known minimiser.
class BenchmarkProblem : public Problem {
 public:
  BenchmarkProblem(int dimension, double half_width);
  int Dimension() const override { return dimension_; }
  Bounds GetBounds() const override;
  virtual double KnownMinimum() const { return 0.0; }
  virtual std::vector<double> KnownMinimizer() const;

 protected:
  int dimension_;
  double half_width_;
};

/// F1: sum x_i^2, box [-100, 100]^n.
class Sphere final : public BenchmarkProblem {
 public:
  explicit Sphere(int dimension, double half_width = 100.0)
      : BenchmarkProblem(dimension, half_width) {}
  std::string Name() const override { return "sphere"; }
  double Evaluate(std::span<const double> x) const override;
};

/// F2: sum_{i<n} 100 (x_{i+1} - x_i^2)^2 + (x_i - 1)^2, box [-30, 30]^n, minimum at (1, ..., 1).
class Rosenbrock final : public BenchmarkProblem {
 public:
  explicit Rosenbrock(int dimension, double half_width = 30.0)
      : BenchmarkProblem(dimension, half_width) {}
  std::string Name() const override { return "rosenbrock"; }
  double Evaluate(std::span<const double> x) const override;
  std::vector<double> KnownMinimizer() const override;
};

/// F3: sum x_i^2 - 10 cos(2 pi x_i) + 10, box [-5.12, 5.12]^n.
class Rastrigin final : public BenchmarkProblem {
 public:
  explicit Rastrigin(int dimension, double half_width = 5.12)
      : BenchmarkProblem(dimension, half_width) {}
  std::string Name() const override { return "rastrigin"; }
  double Evaluate(std::span<const double> x) const override;
};

/// F4: sum x_i^2 / 4000 - prod_{i=1..n} cos(x_i / sqrt(i)) + 1, box [-600, 600]^n. The cosine
/// takes radians (a widely copied ABC code uses degrees, which is another function).
class Griewank final : public BenchmarkProblem {
 public:
  explicit Griewank(int dimension, double half_width = 600.0)
      : BenchmarkProblem(dimension, half_width) {}
  std::string Name() const override { return "griewank"; }
  double Evaluate(std::span<const double> x) const override;
};

/// F5: 20 + e - 20 exp(-0.2 sqrt(mean x_i^2)) - exp(mean cos(2 pi x_i)), box [-32, 32]^n.
class Ackley final : public BenchmarkProblem {
 public:
  explicit Ackley(int dimension, double half_width = 32.0)
      : BenchmarkProblem(dimension, half_width) {}
  std::string Name() const override { return "ackley"; }
  double Evaluate(std::span<const double> x) const override;
};

/// "sphere", "rosenbrock", "rastrigin", "griewank", "ackley".
std::vector<std::string> BenchmarkNames();
/// The benchmark on its classic box; nullptr with *error (listing valid names) if unknown or
/// dimension < 1 (Rosenbrock needs 2).
std::unique_ptr<BenchmarkProblem> MakeBenchmark(std::string_view name, int dimension,
                                                std::string* error = nullptr);

}  // namespace kinetune::solvers

#include "kinetune/solvers/benchmarks.h"

#include <cmath>
#include <numbers>

namespace kinetune::solvers {

BenchmarkProblem::BenchmarkProblem(int dimension, double half_width)
    : dimension_(dimension), half_width_(half_width) {}

Bounds BenchmarkProblem::GetBounds() const {
  return Bounds{std::vector<double>(dimension_, -half_width_),
                std::vector<double>(dimension_, half_width_)};
}

std::vector<double> BenchmarkProblem::KnownMinimizer() const {
  return std::vector<double>(dimension_, 0.0);
}

double Sphere::Evaluate(std::span<const double> x) const {
  double s = 0.0;
  for (double v : x) s += v * v;
  return s;
}

double Rosenbrock::Evaluate(std::span<const double> x) const {
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = x[i] - 1.0;
    s += 100.0 * a * a + b * b;
  }
  return s;
}

std::vector<double> Rosenbrock::KnownMinimizer() const {
  return std::vector<double>(dimension_, 1.0);
}

double Rastrigin::Evaluate(std::span<const double> x) const {
  double s = 0.0;
  for (double v : x) s += v * v - 10.0 * std::cos(2.0 * std::numbers::pi * v) + 10.0;
  return s;
}

double Griewank::Evaluate(std::span<const double> x) const {
  double sum = 0.0;
  double product = 1.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sum += x[i] * x[i] / 4000.0;
    product *= std::cos(x[i] / std::sqrt(static_cast<double>(i + 1)));  // radians, i from 1
  }
  return sum - product + 1.0;
}

double Ackley::Evaluate(std::span<const double> x) const {
  const double n = static_cast<double>(x.size());
  double squares = 0.0;
  double cosines = 0.0;
  for (double v : x) {
    squares += v * v;
    cosines += std::cos(2.0 * std::numbers::pi * v);
  }
  return 20.0 + std::numbers::e - 20.0 * std::exp(-0.2 * std::sqrt(squares / n)) -
         std::exp(cosines / n);
}

std::vector<std::string> BenchmarkNames() {
  return {"sphere", "rosenbrock", "rastrigin", "griewank", "ackley"};
}

std::unique_ptr<BenchmarkProblem> MakeBenchmark(std::string_view name, int dimension,
                                                std::string* error) {
  auto fail = [&](std::string message) -> std::unique_ptr<BenchmarkProblem> {
    if (error != nullptr) *error = std::move(message);
    return nullptr;
  };
  const int min_dimension = name == "rosenbrock" ? 2 : 1;
  if (dimension < min_dimension) {
    return fail("benchmark '" + std::string(name) + "': dimension " + std::to_string(dimension) +
                "; must be >= " + std::to_string(min_dimension));
  }
  if (name == "sphere") return std::make_unique<Sphere>(dimension);
  if (name == "rosenbrock") return std::make_unique<Rosenbrock>(dimension);
  if (name == "rastrigin") return std::make_unique<Rastrigin>(dimension);
  if (name == "griewank") return std::make_unique<Griewank>(dimension);
  if (name == "ackley") return std::make_unique<Ackley>(dimension);
  std::string list;
  for (const std::string& n : BenchmarkNames()) list += (list.empty() ? "" : ", ") + n;
  return fail("unknown benchmark '" + std::string(name) + "'; valid benchmarks: " + list);
}

}  // namespace kinetune::solvers

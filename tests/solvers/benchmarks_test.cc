// Table 2 benchmark functions against their known minima and hand-computed points.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kinetune/solvers/benchmarks.h"

namespace kinetune::solvers {
namespace {

double At(const Problem& p, std::vector<double> x) { return p.Evaluate(x); }

TEST(Benchmarks, KnownMinimaAndBoxes) {
  struct Case {
    const char* name;
    double half_width;
  };
  for (const Case& c : {Case{"sphere", 100}, Case{"rosenbrock", 30}, Case{"rastrigin", 5.12},
                        Case{"griewank", 600}, Case{"ackley", 32}}) {
    for (int n : {2, 10, 30}) {
      std::string error;
      const auto p = MakeBenchmark(c.name, n, &error);
      ASSERT_NE(p, nullptr) << error;
      EXPECT_EQ(p->Name(), c.name);
      EXPECT_EQ(p->Dimension(), n);
      const Bounds b = p->GetBounds();
      ASSERT_TRUE(b.IsValid(nullptr));
      EXPECT_EQ(b.Dimension(), n);
      EXPECT_EQ(b.lower[0], -c.half_width);
      EXPECT_EQ(b.upper[n - 1], c.half_width);
      EXPECT_NEAR(p->Evaluate(p->KnownMinimizer()), p->KnownMinimum(), 1e-12) << c.name;
      // A point near the minimiser is worse than the minimum.
      std::vector<double> x = p->KnownMinimizer();
      x[0] += 0.01;
      EXPECT_GT(p->Evaluate(x), p->KnownMinimum()) << c.name;
    }
  }
}

TEST(Benchmarks, HandComputedPoints) {
  EXPECT_DOUBLE_EQ(At(Sphere(3), {1, 2, 3}), 14.0);
  // 100 (0 - 0)^2 + (0 - 1)^2 = 1; at (-1, 1): 100 (1 - 1)^2 + (-2)^2 = 4.
  EXPECT_DOUBLE_EQ(At(Rosenbrock(2), {0, 0}), 1.0);
  EXPECT_DOUBLE_EQ(At(Rosenbrock(2), {-1, 1}), 4.0);
  // x = (1, 2, 4): [100 (2 - 1)^2 + 0^2] + [100 (4 - 4)^2 + 1^2] = 101.
  EXPECT_DOUBLE_EQ(At(Rosenbrock(3), {1, 2, 4}), 100.0 * 1 + 0 + 100.0 * 0 + 1.0);
  // 0.25 - 10 cos(pi) + 10 = 20.25 per coordinate.
  EXPECT_NEAR(At(Rastrigin(2), {0.5, 0.5}), 40.5, 1e-12);
  EXPECT_NEAR(At(Rastrigin(1), {1.0}), 1.0, 1e-12);
  // Radians: pi^2 / 4000 - cos(pi / 1) cos(0 / sqrt 2) + 1 = pi^2 / 4000 + 2.
  const double pi = std::numbers::pi;
  EXPECT_NEAR(At(Griewank(2), {pi, 0.0}), pi * pi / 4000.0 + 2.0, 1e-12);
  // The index starts at 1: the second coordinate is divided by sqrt(2).
  EXPECT_NEAR(At(Griewank(2), {0.0, pi * std::sqrt(2.0)}), 2.0 * pi * pi / 4000.0 + 2.0, 1e-12);
  // 20 + e - 20 exp(-0.2) - exp(cos 2 pi) = 20 (1 - exp(-0.2)).
  EXPECT_NEAR(At(Ackley(1), {1.0}), 20.0 * (1.0 - std::exp(-0.2)), 1e-12);
}

TEST(Benchmarks, RegistryErrors) {
  std::string error;
  EXPECT_EQ(MakeBenchmark("spehre", 3, &error), nullptr);
  EXPECT_NE(error.find("spehre"), std::string::npos);
  EXPECT_NE(error.find("sphere, rosenbrock, rastrigin, griewank, ackley"), std::string::npos);
  EXPECT_EQ(MakeBenchmark("rosenbrock", 1, &error), nullptr);
  EXPECT_NE(error.find(">= 2"), std::string::npos);
  EXPECT_EQ(MakeBenchmark("sphere", 0, &error), nullptr);
  EXPECT_EQ(BenchmarkNames().size(), 5u);
}

}  // namespace
}  // namespace kinetune::solvers

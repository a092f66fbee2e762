#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "test_vectors.h"

namespace kinetune::toolbox {
namespace {

TEST(TrackingProblem, IsTheRolloutsJ) {
  const CaseConfig c = PresetCase("paper-circle");
  const TrackingProblem problem(c);
  EXPECT_EQ(problem.Dimension(), 189);
  EXPECT_EQ(problem.Name(), "paper-circle");
  const auto w = testing::TestVector();
  EXPECT_EQ(problem.Evaluate(w), TrackingCost<double>(*BuildClosedLoop<double>(c), w));
  const solvers::Bounds b = problem.GetBounds();
  std::string error;
  EXPECT_TRUE(b.IsValid(&error)) << error;
  EXPECT_EQ(b.lower, std::vector<double>(189, -1.0));
  EXPECT_EQ(b.upper, std::vector<double>(189, 1.0));
}

TEST(TrackingProblem, NonFiniteWeightsAndDivergenceGiveInfinity) {
  const TrackingProblem problem(PresetCase("paper-lemniscate"));
  const double inf = std::numeric_limits<double>::infinity();
  auto w = testing::ZeroVector();
  w[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(problem.Evaluate(w), inf);
  w[5] = inf;
  EXPECT_EQ(problem.Evaluate(w), inf);
  // Output biases of 1e300 m/s: poses overflow within a few steps.
  w = testing::ZeroVector();
  w[187] = 1e300;
  w[188] = -1e300;
  EXPECT_EQ(problem.Evaluate(w), inf);
}

TEST(TrackingProblem, WrongDimensionIsAnError) {
  const TrackingProblem problem(PresetCase("paper-circle"));
  EXPECT_THROW(problem.Evaluate(std::vector<double>(188, 0.0)), std::invalid_argument);
}

TEST(TrackingProblem, WeightedMeanOverCases) {
  const CaseConfig circle = PresetCase("paper-circle");
  const CaseConfig lemniscate = PresetCase("paper-lemniscate");
  const TrackingProblem both({{"c", BuildClosedLoop<double>(circle), 1.0},
                              {"l", BuildClosedLoop<double>(lemniscate), 3.0}});
  const auto w = testing::TestVector();
  const double jc = TrackingProblem(circle).Evaluate(w);
  const double jl = TrackingProblem(lemniscate).Evaluate(w);
  EXPECT_NEAR(both.Evaluate(w), (jc + 3 * jl) / 4, 1e-14 * jc);
  EXPECT_EQ(both.Name(), "c+l");
  CaseConfig kanayama = circle;
  kanayama.controller.kind = KanayamaKind{};
  EXPECT_THROW(TrackingProblem({{"c", BuildClosedLoop<double>(circle), 1.0},
                                {"k", BuildClosedLoop<double>(kanayama), 1.0}}),
               std::invalid_argument);
  EXPECT_THROW(TrackingProblem({{"c", BuildClosedLoop<double>(circle), 0.0}}),
               std::invalid_argument);
}

TEST(TrackingProblem, ConcurrentEvaluationGivesTheSerialResults) {
  const TrackingProblem problem(PresetCase("paper-circle"));
  std::vector<std::vector<double>> points;
  for (int p = 0; p < 16; ++p) {
    std::vector<double> w(189);
    for (int i = 0; i < 189; ++i) w[i] = 0.1 * std::sin(0.7 * i + p);
    points.push_back(w);
  }
  std::vector<double> serial(points.size()), parallel(points.size());
  for (std::size_t p = 0; p < points.size(); ++p) serial[p] = problem.Evaluate(points[p]);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t p = t; p < points.size(); p += 4) parallel[p] = problem.Evaluate(points[p]);
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(serial, parallel);
}

TEST(TrackingProblem, KanayamaBaselineIsTunableThroughTheSameInterface) {
  CaseConfig c = PresetCase("paper-circle");
  c.controller.kind = KanayamaKind{};
  const TrackingProblem problem(c);
  EXPECT_EQ(problem.Dimension(), 3);
  const double good = problem.Evaluate(std::vector<double>{1.0, 4.0, 2.0});
  const double still = problem.Evaluate(std::vector<double>{0.0, 0.0, 0.0});
  EXPECT_LT(good, 0.05);
  EXPECT_GT(still, good);
}

}  // namespace
}  // namespace kinetune::toolbox

// The rollout's hot path allocates nothing: one objective evaluation, after the problem is
// built, must not call operator new. Counted by replacing the global operator new in this
// test binary (the count is only read here).

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "common/counting_new.h"

#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "test_vectors.h"

using kinetune::test_support::Allocations;

namespace kinetune::toolbox {
namespace {

TEST(HotPath, EvaluateAllocatesNothing) {
  for (const std::string integrator : {"euler", "exact_zoh"}) {
    for (const std::string name : {"paper-circle", "paper-lemniscate"}) {
      CaseConfig config = PresetCase(name);
      config.integrator = integrator;
      const TrackingProblem problem(config);
      const auto w = testing::TestVector();
      const double first = problem.Evaluate(w);
      const long before = Allocations();
      double again = 0;
      for (int i = 0; i < 10; ++i) again = problem.Evaluate(w);
      EXPECT_EQ(Allocations() - before, 0) << name << " " << integrator;
      EXPECT_EQ(again, first);  // and it is the same number every time
    }
  }
  CaseConfig kanayama = PresetCase("paper-circle");
  kanayama.controller.kind = KanayamaKind{};
  const TrackingProblem problem(kanayama);
  const std::vector<double> gains = {1.0, 4.0, 2.0};
  problem.Evaluate(gains);
  const long before = Allocations();
  problem.Evaluate(gains);
  EXPECT_EQ(Allocations() - before, 0) << "kanayama";
}

TEST(HotPath, PerturbedRolloutAllocatesNothing) {  // kinetune robustness's runs
  const CaseConfig config = PresetCase("paper-circle");
  const auto loop = BuildClosedLoop<double>(config);
  const auto w = testing::TestVector();
  std::vector<double> pose(3 * config.timing.horizon, 0.001);
  std::vector<double> wheels(2 * config.timing.horizon, -0.002);
  models::LoopPerturbation perturbation;
  perturbation.wheel_speed_gain = {1.02, 0.97};
  perturbation.pose_noise = pose;
  perturbation.wheel_speed_noise = wheels;
  double sum = 0;
  const auto add = [&sum](const models::StepRecord<double>& s) { sum += s.error.x; };
  loop->Run(std::span<const double>(w), perturbation, add);
  const long before = Allocations();
  loop->Run(std::span<const double>(w), perturbation, add);
  EXPECT_EQ(Allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(HotPath, RecedingHorizonAllocatesNothing) {  // its optimiser's matrices are on the stack
  CaseConfig config = PresetCase("paper-circle");
  config.timing.horizon = 40;
  config.actuators.max_wheel_speed_mps = 0.5;
  config.controller.receding_horizon = {.steps = 20, .rate_weight = 5.0, .max_iterations = 30};
  const TrackingProblem problem(config);
  const auto w = testing::TestVector();
  const double first = problem.Evaluate(w);
  const long before = Allocations();
  const double again = problem.Evaluate(w);
  EXPECT_EQ(Allocations() - before, 0);
  EXPECT_EQ(again, first);
}

TEST(HotPath, CounterSeesAllocations) {  // the oracle itself works
  const long before = Allocations();
  // Calls of the allocation functions themselves: unlike a new-expression's (and
  // std::allocator's), which the compiler may merge or omit, they are always made.
  void* a = ::operator new(64);
  void* b = ::operator new(128);
  ::operator delete(a);
  ::operator delete(b);
  EXPECT_EQ(Allocations() - before, 2);
  // And a container's, however they are merged.
  auto* p = new std::vector<double>(100);
  [[maybe_unused]] volatile const void* escaped = p->data();
  delete p;
  EXPECT_GE(Allocations() - before, 3);
}

}  // namespace
}  // namespace kinetune::toolbox

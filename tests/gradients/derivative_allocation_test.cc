// The derivative passes allocate nothing once the calling thread's workspace has grown: the
// gradient, the residuals and their Jacobian, the wheel-speed constraints. Counted by replacing
// the global operator new in this test binary (the count is only read here).

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "common/counting_new.h"

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

using kinetune::test_support::Allocations;

namespace kinetune::toolbox {
namespace {

TEST(DerivativeHotPath, AllocatesNothingOnceWarm) {
  for (const char* integrator : {"euler", "exact_zoh"}) {
    for (const char* name : {"paper-circle", "paper-lemniscate"}) {
      CaseConfig config = PresetCase(name);
      config.integrator = integrator;
      const TrackingProblem problem(config, {.wheel_speed_constraint_mps = 0.5});
      std::vector<double> w(189);
      for (int i = 0; i < 189; ++i) w[i] = 0.5 * std::sin(0.37 * i + 0.1);
      std::vector<double> g(189), r(problem.NumResiduals()), jac(r.size() * 189);
      std::vector<double> c(problem.NumConstraints()), cjac(c.size() * 189);
      // Warm up: the thread's workspace grows to the largest pass.
      problem.EvaluateWithGradient(w, g);
      problem.EvaluateResiduals(w, r, jac);
      problem.EvaluateConstraints(w, c, cjac);
      const long before = Allocations();
      for (int i = 0; i < 5; ++i) {
        problem.EvaluateWithGradient(w, g);
        problem.EvaluateResiduals(w, r, jac);
        problem.EvaluateResiduals(w, r, {});
        problem.EvaluateConstraints(w, c, cjac);
      }
      EXPECT_EQ(Allocations() - before, 0) << name << " " << integrator;
    }
  }
}

TEST(DerivativeHotPath, CounterSeesAllocations) {  // the oracle itself works
  const long before = Allocations();
  auto* p = new std::vector<double>(100);
  delete p;
  EXPECT_GE(Allocations() - before, 2);
}

}  // namespace
}  // namespace kinetune::toolbox

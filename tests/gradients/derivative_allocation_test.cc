// The derivative passes allocate nothing once the calling thread's workspace has grown: the
// gradient, the residuals and their Jacobian, the wheel-speed constraints. Counted by replacing
// the global operator new in this test binary (the count is only read here).

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "kinetune/toolbox/case_config.h"
#include "kinetune/toolbox/tracking_problem.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// The nothrow form too (std::stable_sort's buffer uses it): otherwise a sanitizer's own
// nothrow new meets the free() above (alloc-dealloc mismatch under scripts/sanitize).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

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
      const long before = g_allocations.load();
      for (int i = 0; i < 5; ++i) {
        problem.EvaluateWithGradient(w, g);
        problem.EvaluateResiduals(w, r, jac);
        problem.EvaluateResiduals(w, r, {});
        problem.EvaluateConstraints(w, c, cjac);
      }
      EXPECT_EQ(g_allocations.load() - before, 0) << name << " " << integrator;
    }
  }
}

TEST(DerivativeHotPath, CounterSeesAllocations) {  // the oracle itself works
  const long before = g_allocations.load();
  auto* p = new std::vector<double>(100);
  delete p;
  EXPECT_GE(g_allocations.load() - before, 2);
}

}  // namespace
}  // namespace kinetune::toolbox

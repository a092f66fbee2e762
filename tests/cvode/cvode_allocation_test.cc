// After warm-up an objective evaluation with the CVODE integrator allocates nothing: no
// operator new and no malloc/calloc/realloc either (SUNDIALS is C). Counted by replacing the
// C allocation functions in this binary (ELF interposition: the SUNDIALS shared libraries
// call these too); they forward to glibc's implementations.

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <memory>
#include <thread>
#include <vector>

#include "kinetune/models/cvode_integrator.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
}

namespace kinetune::toolbox {
namespace {

std::vector<double> ScaledTestVector() {
  std::vector<double> w(189);
  for (int i = 0; i < 189; ++i) w[i] = 0.1 * std::sin(0.37 * i + 0.1);
  return w;
}

TEST(CvodeHotPath, CounterSeesCAllocations) {  // the oracle itself works
  const long before = g_allocations.load();
  void* p = std::malloc(64);
  std::free(p);
  auto q = std::make_unique<double[]>(8);
  EXPECT_GE(g_allocations.load() - before, 2);
}

TEST(CvodeHotPath, CounterSeesSundialsSetup) {
  // Building an integrator creates a CVODE workspace: SUNDIALS mallocs, and we see it.
  const long before = g_allocations.load();
  const models::CvodeIntegrator cvode;
  EXPECT_GE(g_allocations.load() - before, 5);
}

TEST(CvodeHotPath, EvaluateAllocatesNothingAfterWarmUp) {
  for (const std::string method : {"adams", "bdf"}) {
    for (const std::string name : {"paper-circle", "paper-lemniscate"}) {
      CaseConfig c = PresetCase(name);
      models::CvodeOptions options;
      options.method = method;
      const TrackingProblem problem({{name,
                                      BuildClosedLoop<double>(
                                          c, nullptr,
                                          {.integrator =
                                               std::make_shared<models::CvodeIntegrator>(options)}),
                                      1.0}});
      const auto w = ScaledTestVector();
      const double first = problem.Evaluate(w);
      const long before = g_allocations.load();
      double again = 0;
      for (int i = 0; i < 5; ++i) again = problem.Evaluate(w);
      EXPECT_EQ(g_allocations.load() - before, 0) << name << " " << method;
      EXPECT_EQ(again, first);
    }
  }
}

TEST(CvodeHotPath, SensitivitiesAllocateNothingAfterWarmUp) {
  for (const std::string method : {"adams", "bdf"}) {
    models::CvodeOptions options;
    options.method = method;
    const models::CvodeIntegrator cvode(options);
    models::StepJacobian j;
    cvode.AdvanceWithJacobian({0.1, 0.2, 0.3}, {0.3, 0.4}, 0.5, &j);  // makes its workspace
    const long before = g_allocations.load();
    for (int k = 0; k < 50; ++k) {
      cvode.AdvanceWithJacobian({0.1, 0.2, 0.01 * k}, {0.3, 0.4 - 0.01 * k}, 0.5, &j);
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << method;
  }
}

TEST(CvodeHotPath, GradientAndResidualJacobianAllocateNothingAfterWarmUp) {
  // The exact continuous-time derivatives (CVODES sensitivities per sample): after the first
  // call has grown the thread's tape and made the sensitivity workspace, nothing more.
  for (const std::string name : {"paper-circle", "paper-lemniscate"}) {
    CaseConfig c = PresetCase(name);
    c.integrator = "cvode";
    const TrackingProblem problem(c);
    const auto w = ScaledTestVector();
    std::vector<double> g(w.size());
    std::vector<double> r(problem.NumResiduals());
    std::vector<double> jac(r.size() * w.size());
    const double first = problem.EvaluateWithGradient(w, g);
    ASSERT_TRUE(problem.EvaluateResiduals(w, r, jac));
    const long before = g_allocations.load();
    double again = 0;
    for (int i = 0; i < 3; ++i) {
      again = problem.EvaluateWithGradient(w, g);
      problem.EvaluateResiduals(w, r, jac);
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << name;
    EXPECT_EQ(again, first);
  }
}

TEST(CvodeHotPath, FailurePathAllocatesNothingEither) {
  // A diverging rollout (every sample after the first is non-finite input) must not allocate
  // per step: an optimiser meets such points all the time.
  CaseConfig c = PresetCase("paper-lemniscate");
  c.integrator = "cvode";
  const TrackingProblem problem(c);
  std::vector<double> w(189, 0.0);
  w[187] = 1e300;
  w[188] = -1e300;
  problem.Evaluate(w);
  const long before = g_allocations.load();
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isinf(problem.Evaluate(w)));
  EXPECT_EQ(g_allocations.load() - before, 0);
  // And a CVODE error return (CV_TOO_MUCH_WORK), whose message CVODE formats.
  models::CvodeOptions starved;
  starved.max_steps = 1;
  const models::CvodeIntegrator cvode(starved);
  cvode.Advance({0, 0, 0}, {0.3, 0.4}, 0.5);
  const long before_error = g_allocations.load();
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isnan(cvode.Advance({0, 0, 0}, {0.3, 0.4}, 0.5).x));
  EXPECT_EQ(g_allocations.load() - before_error, 0);
}

TEST(CvodeHotPath, ReservedWorkspacesServeTwoThreadsWithoutAllocating) {
  // Warm-up is per concurrent thread; Reserve(2) does it up front, after which evaluations
  // from two threads at once allocate nothing but what starting a std::thread costs.
  CaseConfig c = PresetCase("paper-circle");
  c.integrator = "cvode";
  const TrackingProblem problem(c);
  const auto& cvode =
      dynamic_cast<const models::CvodeIntegrator&>(problem.cases().front().loop->integrator());
  cvode.Reserve(2);
  EXPECT_EQ(cvode.Stats().workspaces, 2);
  const auto w = ScaledTestVector();
  const double serial = problem.Evaluate(w);
  long thread_cost = 0;
  {
    const long before = g_allocations.load();
    std::thread idle([] {});
    idle.join();
    thread_cost = g_allocations.load() - before;
  }
  for (int i = 0; i < 3; ++i) {
    double a = 0, b = 0;
    const long before = g_allocations.load();
    std::thread other([&] { a = problem.Evaluate(w); });
    b = problem.Evaluate(w);
    other.join();
    EXPECT_LE(g_allocations.load() - before, thread_cost);
    EXPECT_EQ(a, serial);
    EXPECT_EQ(b, serial);
  }
  EXPECT_EQ(cvode.Stats().workspaces, 2);
}

}  // namespace
}  // namespace kinetune::toolbox

// One objective evaluation (one closed-loop rollout and its J) per benchmark iteration, for
// both paper cases and both integrators. Reports ns per evaluation and ns per control step.
//   build/bench/rollout_bench [--benchmark_filter=...]

#include <cmath>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "kinetune/toolbox/case_builder.h"
#include "kinetune/toolbox/tracking_problem.h"

namespace {

using kinetune::toolbox::PresetCase;
using kinetune::toolbox::TrackingProblem;

// The reference data's test vector: w[i] = 0.5 sin(0.37 i + 0.1).
std::vector<double> TestVector(int n) {
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = 0.5 * std::sin(0.37 * i + 0.1);
  return w;
}

void BM_Evaluate(benchmark::State& state, const std::string& case_name,
                 const std::string& integrator) {
  auto config = PresetCase(case_name);
  config.integrator = integrator;
  const TrackingProblem problem(config);
  const std::vector<double> w = TestVector(problem.Dimension());
  for (auto _ : state) benchmark::DoNotOptimize(problem.Evaluate(w));
  const double steps = config.timing.horizon;
  state.counters["ns_per_step"] = benchmark::Counter(
      steps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["ns_per_step"] = state.counters["ns_per_step"] * 1e9;
}

BENCHMARK_CAPTURE(BM_Evaluate, circle_euler, "paper-circle", "euler");
BENCHMARK_CAPTURE(BM_Evaluate, lemniscate_euler, "paper-lemniscate", "euler");
BENCHMARK_CAPTURE(BM_Evaluate, circle_exact_zoh, "paper-circle", "exact_zoh");
BENCHMARK_CAPTURE(BM_Evaluate, lemniscate_exact_zoh, "paper-lemniscate", "exact_zoh");

}  // namespace

BENCHMARK_MAIN();

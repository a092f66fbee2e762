#pragma once
// What the rollout benchmarks share: the weights they run and the figure they report.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

namespace kinetune::bench {

/// The reference data's test vector: w[i] = 0.5 sin(0.37 i + 0.1).
inline std::vector<double> TestVector(int n) {
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = 0.5 * std::sin(0.37 * i + 0.1);
  return w;
}

/// Reports wall time per control step, in nanoseconds, as the counter "ns_per_step", for
/// `steps` control steps per iteration.
inline void SetPerStepCounter(benchmark::State& state, int steps) {
  state.counters["ns_per_step"] = benchmark::Counter(
      1e-9 * static_cast<double>(state.iterations()) * steps,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace kinetune::bench

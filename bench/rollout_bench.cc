// One objective evaluation (one closed-loop rollout and its J) per benchmark iteration, for
// both paper cases and both integrators, and batches of candidates evaluated together
// (EvaluateBatch, SIMD lanes). Reports ns per control step (per candidate for the batches).
//   build/bench/rollout_bench [--benchmark_filter=...]

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_common.h"

#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/models/tracking_error.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace {

using kinetune::toolbox::PresetCase;
using kinetune::toolbox::TrackingProblem;

using kinetune::bench::SetPerStepCounter;
using kinetune::bench::TestVector;

void BM_Evaluate(benchmark::State& state, const std::string& case_name,
                 const std::string& integrator) {
  auto config = PresetCase(case_name);
  config.integrator = integrator;
  const TrackingProblem problem(config);
  const std::vector<double> w = TestVector(problem.Dimension());
  for (auto _ : state) benchmark::DoNotOptimize(problem.Evaluate(w));
  SetPerStepCounter(state, config.timing.horizon);
}

// EvaluateBatch over `size` distinct candidates (the test vector, each entry scaled by
// 1 - 0.01 c for candidate c), the candidates in SIMD lanes (models/batch_rollout.h); ns per
// step per candidate, to compare with BM_Evaluate's ns_per_step.
void BM_EvaluateBatch(benchmark::State& state, const std::string& case_name,
                      const std::string& integrator) {
  auto config = PresetCase(case_name);
  config.integrator = integrator;
  const TrackingProblem problem(config);
  const int size = static_cast<int>(state.range(0));
  std::vector<std::vector<double>> candidates;
  std::vector<const double*> points;
  for (int c = 0; c < size; ++c) {
    candidates.push_back(TestVector(problem.Dimension()));
    for (double& v : candidates.back()) v *= 1.0 - 0.01 * c;
  }
  for (const auto& x : candidates) points.push_back(x.data());
  std::vector<double> values(size);
  for (auto _ : state) {
    problem.EvaluateBatch(points, values);
    benchmark::DoNotOptimize(values.data());
  }
  SetPerStepCounter(state, config.timing.horizon * size);
}

// The same objective as a plain scalar loop (std::exp per node, no prepared layout): the
// baseline the vectorised rollout is measured against. Checked against the library's J.
double PlainScalarJ(const kinetune::toolbox::CaseConfig& c,
                    const std::vector<kinetune::models::ReferenceSample>& ref,
                    const std::vector<double>& w) {
  const int m = 8, h = 17, n = c.timing.horizon;
  const double dt = c.timing.dt_s, axle = c.robot.axle_length_m;
  double x = c.initial_pose.x, y = c.initial_pose.y, th = c.initial_pose.theta;
  double prev[3] = {0, 0, 0}, wheels[2] = {0, 0}, sum = 0;
  for (int k = 0; k < n; ++k) {
    const auto& r = ref[k + 1].pose;
    const double ex = r.x - x, ey = r.y - y;
    const double eth = kinetune::models::WrapAngle(r.theta - th);
    sum += ex * ex + ey * ey + eth * eth;
    const double c0 = std::cos(th), s0 = std::sin(th);
    const double em[3] = {c0 * ex + s0 * ey, c0 * ey - s0 * ex, eth};
    if (k == 0) std::copy(em, em + 3, prev);
    const double in[8] = {em[0], em[1], em[2], prev[0], prev[1], prev[2], wheels[0], wheels[1]};
    double out[2] = {0, 0};
    for (int j = 0; j < h; ++j) {
      double d = 0;
      for (int i = 0; i < m; ++i) d += w[j * m + i] * in[i];
      const double hj = 2.0 / (1.0 + std::exp(-(d - w[h * m + j]))) - 1.0;
      out[0] += w[h * m + h + j] * hj;
      out[1] += w[h * m + 2 * h + j] * hj;
    }
    wheels[0] = out[0] - w[h * m + 3 * h];
    wheels[1] = out[1] - w[h * m + 3 * h + 1];
    const double v = 0.5 * (wheels[0] + wheels[1]), omega = (wheels[0] - wheels[1]) / axle;
    x += v * dt * c0;
    y += v * dt * s0;
    th += omega * dt;
    std::copy(em, em + 3, prev);
  }
  return sum * (0.5 / n);
}

void BM_PlainScalarLoop(benchmark::State& state, const std::string& case_name) {
  const auto config = PresetCase(case_name);
  const auto reference = kinetune::toolbox::SampleCaseReference(config);
  const std::vector<double> w = TestVector(189);
  const double expected = TrackingProblem(config).Evaluate(w);
  if (std::abs(PlainScalarJ(config, *reference, w) - expected) > 1e-9 * expected) {
    state.SkipWithError("the plain loop disagrees with the library's J");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(PlainScalarJ(config, *reference, w));
  SetPerStepCounter(state, config.timing.horizon);
}

BENCHMARK_CAPTURE(BM_Evaluate, circle_euler, "paper-circle", "euler");
BENCHMARK_CAPTURE(BM_Evaluate, lemniscate_euler, "paper-lemniscate", "euler");
BENCHMARK_CAPTURE(BM_Evaluate, circle_exact_zoh, "paper-circle", "exact_zoh");
BENCHMARK_CAPTURE(BM_Evaluate, lemniscate_exact_zoh, "paper-lemniscate", "exact_zoh");
BENCHMARK_CAPTURE(BM_EvaluateBatch, circle_euler, "paper-circle", "euler")
    ->Arg(4)
    ->Arg(8)
    ->Arg(16)
    ->Arg(32);
BENCHMARK_CAPTURE(BM_EvaluateBatch, lemniscate_euler, "paper-lemniscate", "euler")->Arg(8)->Arg(32);
BENCHMARK_CAPTURE(BM_EvaluateBatch, circle_exact_zoh, "paper-circle", "exact_zoh")->Arg(8)->Arg(32);
BENCHMARK_CAPTURE(BM_PlainScalarLoop, circle, "paper-circle");
BENCHMARK_CAPTURE(BM_PlainScalarLoop, lemniscate, "paper-lemniscate");

}  // namespace

BENCHMARK_MAIN();

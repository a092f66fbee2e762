// Cost of the exact derivatives of J (issue 4) against one rollout, both paper cases, both
// integrators, the test weight vector w[i] = 0.5 sin(0.37 i + 0.1):
//   rollout        TrackingProblem::Evaluate (the vectorised double rollout)
//   gradient       TrackingProblem::EvaluateWithGradient (the reverse pass: J and dJ/dw)
//   residuals      TrackingProblem::EvaluateResiduals without Jacobian
//   jacobian       TrackingProblem::EvaluateResiduals with the 3N x 189 Jacobian (forward
//                  sensitivities)
//   jets<K>        the gradient and Jacobian by ceres::Jet<double, K> through the templated
//                  rollout, ceil(189 / K) passes (the alternative the hand-written passes were
//                  chosen over)
// After the runs a table gives each cost as a multiple of the rollout's (CPU time).
//   build/bench/gradient_bench [--benchmark_filter=...]

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_common.h"

#if __has_include(<ceres/jet.h>)
#define KINETUNE_HAVE_JETS 1
#include "../tests/gradients/jet_rollout.h"
#endif
#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace {

using kinetune::toolbox::PresetCase;
using kinetune::toolbox::TrackingProblem;

using kinetune::bench::TestVector;

kinetune::toolbox::CaseConfig Config(const std::string& preset, const std::string& integrator) {
  auto c = PresetCase(preset);
  c.integrator = integrator;
  return c;
}

void BM_Rollout(benchmark::State& state, const std::string& preset, const std::string& integrator) {
  const TrackingProblem problem(Config(preset, integrator));
  const auto w = TestVector(problem.Dimension());
  for (auto _ : state) benchmark::DoNotOptimize(problem.Evaluate(w));
}

void BM_Gradient(benchmark::State& state, const std::string& preset, const std::string& integrator) {
  const TrackingProblem problem(Config(preset, integrator));
  const auto w = TestVector(problem.Dimension());
  std::vector<double> g(w.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(problem.EvaluateWithGradient(w, g));
    benchmark::ClobberMemory();
  }
}

void BM_Residuals(benchmark::State& state, const std::string& preset,
                  const std::string& integrator) {
  const TrackingProblem problem(Config(preset, integrator));
  const auto w = TestVector(problem.Dimension());
  std::vector<double> r(problem.NumResiduals());
  for (auto _ : state) {
    benchmark::DoNotOptimize(problem.EvaluateResiduals(w, r, {}));
    benchmark::ClobberMemory();
  }
}

void BM_Jacobian(benchmark::State& state, const std::string& preset, const std::string& integrator) {
  const TrackingProblem problem(Config(preset, integrator));
  const auto w = TestVector(problem.Dimension());
  std::vector<double> r(problem.NumResiduals());
  std::vector<double> jac(r.size() * w.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(problem.EvaluateResiduals(w, r, jac));
    benchmark::ClobberMemory();
  }
}

#ifdef KINETUNE_HAVE_JETS
template <int kChunk>
void JetBench(benchmark::State& state, const std::string& preset, const std::string& integrator) {
  const auto config = Config(preset, integrator);
  const auto loop = kinetune::toolbox::BuildClosedLoop<ceres::Jet<double, kChunk>>(config);
  const auto w = TestVector(loop->NumParameters());
  for (auto _ : state) {
    benchmark::DoNotOptimize(kinetune::testing::JetDerivatives<kChunk>(*loop, w, true));
  }
}

void BM_Jets8(benchmark::State& s, const std::string& p, const std::string& i) { JetBench<8>(s, p, i); }
void BM_Jets16(benchmark::State& s, const std::string& p, const std::string& i) {
  JetBench<16>(s, p, i);
}

#define KINETUNE_JET_BENCHES(name, preset, integrator)                                       \
  BENCHMARK_CAPTURE(BM_Jets8, name, preset, integrator)->Unit(benchmark::kMicrosecond);      \
  BENCHMARK_CAPTURE(BM_Jets16, name, preset, integrator)->Unit(benchmark::kMicrosecond);
#else
#define KINETUNE_JET_BENCHES(name, preset, integrator)
#endif

#define KINETUNE_GRADIENT_BENCHES(name, preset, integrator)                                  \
  BENCHMARK_CAPTURE(BM_Rollout, name, preset, integrator);                                   \
  BENCHMARK_CAPTURE(BM_Gradient, name, preset, integrator);                                  \
  BENCHMARK_CAPTURE(BM_Residuals, name, preset, integrator);                                 \
  BENCHMARK_CAPTURE(BM_Jacobian, name, preset, integrator);                                  \
  KINETUNE_JET_BENCHES(name, preset, integrator)

KINETUNE_GRADIENT_BENCHES(circle_euler, "paper-circle", "euler")
KINETUNE_GRADIENT_BENCHES(lemniscate_euler, "paper-lemniscate", "euler")
KINETUNE_GRADIENT_BENCHES(circle_exact_zoh, "paper-circle", "exact_zoh")
KINETUNE_GRADIENT_BENCHES(lemniscate_exact_zoh, "paper-lemniscate", "exact_zoh")

// Collects CPU times per (kind, case) for the ratio table.
class RatioReporter final : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.error_occurred) continue;
      const std::string name = run.benchmark_name();
      const auto slash = name.find('/');
      if (slash == std::string::npos) continue;
      const std::string kind = name.substr(3, slash - 3);  // after "BM_"
      const std::string which = name.substr(slash + 1);
      cpu_ns_[which][kind] = run.GetAdjustedCPUTime() *
                             (run.time_unit == benchmark::kMicrosecond ? 1e3 : 1.0);
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nCPU time as a multiple of one rollout (Evaluate):\n");
    std::printf("%-22s %10s %9s %9s %9s %9s %9s\n", "case", "rollout_us", "gradient", "residuals",
                "jacobian", "jets<8>", "jets<16>");
    for (const auto& [which, kinds] : cpu_ns_) {
      auto at = [&](const char* k) {
        auto it = kinds.find(k);
        return it == kinds.end() ? NAN : it->second;
      };
      const double base = at("Rollout");
      std::printf("%-22s %10.2f %9.2f %9.2f %9.2f %9.1f %9.1f\n", which.c_str(), base / 1e3,
                  at("Gradient") / base, at("Residuals") / base, at("Jacobian") / base,
                  at("Jets8") / base, at("Jets16") / base);
    }
  }

 private:
  std::map<std::string, std::map<std::string, double>> cpu_ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

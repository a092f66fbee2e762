// Cost of the exact derivatives of J against one rollout, both paper cases, both
// integrators, the test weight vector w[i] = 0.5 sin(0.37 i + 0.1):
//   rollout        TrackingProblem::Evaluate (the vectorised double rollout)
//   gradient       TrackingProblem::EvaluateWithGradient (the reverse pass: J and dJ/dw)
//   residuals      TrackingProblem::EvaluateResiduals without Jacobian
//   jacobian       TrackingProblem::EvaluateResiduals with the 3N x 189 Jacobian (forward
//                  sensitivities)
//   jets<K>        the gradient and Jacobian by ceres::Jet<double, K> through the templated
//                  rollout, ceil(189 / K) passes (the alternative the hand-written passes were
//                  chosen over)
//   by_case        (the general design's suite only) the reverse pass case by case, every
//                  forward sweep computed alone: what `gradient` was before the sweeps ran in
//                  SIMD lanes, its baseline in the same run; res_by_case the same
//                  for the residuals
// `general_suite` is the built-in design general-2hz's training suite (its cases and structure):
// there Evaluate and the gradient run the cases' rollouts side by side in SIMD lanes.
// After the runs a table gives each cost as a multiple of the rollout's (CPU time).
//   build/bench/gradient_bench [--benchmark_filter=...]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_common.h"

#if __has_include(<ceres/jet.h>)
#define KINETUNE_HAVE_JETS 1
#include "../tests/gradients/jet_rollout.h"
#endif
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/general_design.h"
#include "kinetune/toolbox/config/suite_config.h"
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

// A paper preset's case, or "general-suite": the general design's training suite.
TrackingProblem MakeProblem(const std::string& preset, const std::string& integrator) {
  if (preset != "general-suite") return TrackingProblem(Config(preset, integrator));
  std::vector<kinetune::toolbox::TrackingCase> cases;
  const kinetune::toolbox::DesignConfig design = kinetune::toolbox::GeneralTwoHertzDesign();
  for (auto c : kinetune::toolbox::GenerateSuite(*design.suite)) {
    c.integrator = integrator;
    cases.push_back(kinetune::toolbox::MakeTrackingCase(c));
  }
  return TrackingProblem(cases);
}

void BM_Rollout(benchmark::State& state, const std::string& preset, const std::string& integrator) {
  const TrackingProblem problem = MakeProblem(preset, integrator);
  const auto w = TestVector(problem.Dimension());
  for (auto _ : state) benchmark::DoNotOptimize(problem.Evaluate(w));
}

void BM_Gradient(benchmark::State& state, const std::string& preset,
                 const std::string& integrator) {
  const TrackingProblem problem = MakeProblem(preset, integrator);
  const auto w = TestVector(problem.Dimension());
  std::vector<double> g(w.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(problem.EvaluateWithGradient(w, g));
    benchmark::ClobberMemory();
  }
}

// Each case's derivative passes on their own, each with its own forward sweep (no shared
// SIMD-lane trace): TrackingProblem's former way, kept as the baseline.
std::vector<kinetune::toolbox::RolloutDerivatives> CaseDerivatives(const TrackingProblem& problem) {
  std::vector<kinetune::toolbox::RolloutDerivatives> derivatives;
  for (const auto& c : problem.cases()) derivatives.emplace_back(c.loop, c.terms);
  return derivatives;
}

void BM_GradientByCase(benchmark::State& state, const std::string& preset,
                       const std::string& integrator) {
  const TrackingProblem problem = MakeProblem(preset, integrator);
  const auto derivatives = CaseDerivatives(problem);
  const auto w = TestVector(problem.Dimension());
  std::vector<double> g(w.size());
  kinetune::toolbox::DerivativeWorkspace workspace;
  const double scale = 1.0 / static_cast<double>(derivatives.size());
  for (auto _ : state) {
    std::fill(g.begin(), g.end(), 0.0);
    double j = 0;
    for (const auto& d : derivatives) j += d.CostAndGradient(w, scale, g, &workspace);
    benchmark::DoNotOptimize(j);
    benchmark::ClobberMemory();
  }
}

void BM_ResidualsByCase(benchmark::State& state, const std::string& preset,
                        const std::string& integrator) {
  const TrackingProblem problem = MakeProblem(preset, integrator);
  const auto derivatives = CaseDerivatives(problem);
  const auto w = TestVector(problem.Dimension());
  std::vector<double> r(problem.NumResiduals());
  kinetune::toolbox::DerivativeWorkspace workspace;
  for (auto _ : state) {
    std::size_t row = 0;
    for (const auto& d : derivatives) {
      kinetune::toolbox::RolloutDerivatives::ForwardOutputs out;
      out.residuals = std::span<double>(r).subspan(row, d.NumResiduals());
      benchmark::DoNotOptimize(d.Forward(w, out, &workspace));
      row += d.NumResiduals();
    }
    benchmark::ClobberMemory();
  }
}

void BM_Residuals(benchmark::State& state, const std::string& preset,
                  const std::string& integrator) {
  const TrackingProblem problem = MakeProblem(preset, integrator);
  const auto w = TestVector(problem.Dimension());
  std::vector<double> r(problem.NumResiduals());
  for (auto _ : state) {
    benchmark::DoNotOptimize(problem.EvaluateResiduals(w, r, {}));
    benchmark::ClobberMemory();
  }
}

void BM_Jacobian(benchmark::State& state, const std::string& preset,
                 const std::string& integrator) {
  const TrackingProblem problem = MakeProblem(preset, integrator);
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

void BM_Jets8(benchmark::State& s, const std::string& p, const std::string& i) {
  JetBench<8>(s, p, i);
}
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
BENCHMARK_CAPTURE(BM_Rollout, general_suite, "general-suite", "euler")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Gradient, general_suite, "general-suite", "euler")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_GradientByCase, general_suite, "general-suite", "euler")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ResidualsByCase, general_suite, "general-suite", "euler")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Residuals, general_suite, "general-suite", "euler")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Jacobian, general_suite, "general-suite", "euler")
    ->Unit(benchmark::kMicrosecond);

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
    std::printf("%-22s %10s %9s %9s %9s %11s %9s %9s %9s\n", "case", "rollout_us", "gradient",
                "by_case", "residuals", "res_by_case", "jacobian", "jets<8>", "jets<16>");
    for (const auto& [which, kinds] : cpu_ns_) {
      auto at = [&](const char* k) {
        auto it = kinds.find(k);
        return it == kinds.end() ? NAN : it->second;
      };
      const double base = at("Rollout");
      std::printf("%-22s %10.2f %9.2f %9.2f %9.2f %11.2f %9.2f %9.1f %9.1f\n", which.c_str(),
                  base / 1e3, at("Gradient") / base, at("GradientByCase") / base,
                  at("Residuals") / base, at("ResidualsByCase") / base, at("Jacobian") / base,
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

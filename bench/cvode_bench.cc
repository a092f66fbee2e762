// The price of the continuous robot: one closed-loop rollout (one objective evaluation) with
// CVODE against the same rollout with the paper's Euler update, for both paper cases, and the
// ratio, with the gentle test weights and with weights drawn in the box (what a design
// evaluates). Also the setup cost of a CVODE workspace, a rollout that pays it every time (what
// reusing the solver memory saves), and one sample from one and from two threads sharing one
// integrator (the workspace pool's cost). And the exact continuous-time gradient
// (TrackingProblem::EvaluateWithGradient on cvode: the reverse pass through CVODES step
// Jacobians) and residual Jacobian (forward sensitivities, what Ceres asks for) against one cvode
// rollout and against the same derivatives on euler.
//   build/bench/cvode_bench [--benchmark_filter=...]
// The ratios are printed after the table.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "kinetune/models/cvode_integrator.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace {

using kinetune::models::CvodeIntegrator;
using kinetune::models::CvodeOptions;
using kinetune::toolbox::CaseConfig;
using kinetune::toolbox::PresetCase;
using kinetune::toolbox::TrackingProblem;

// The test vector w[i] = 0.5 sin(0.37 i + 0.1), scaled by 0.2 (a well-conditioned loop, as in
// tests/cvode).
std::vector<double> Weights() {
  std::vector<double> w(189);
  for (int i = 0; i < 189; ++i) w[i] = 0.2 * 0.5 * std::sin(0.37 * i + 0.1);
  return w;
}

// What a design actually evaluates: weights drawn uniformly in the box [-1, 1] (the population
// a metaheuristic starts from), which give far livelier wheel speeds than Weights().
std::vector<double> BoxWeights(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> w(189);
  for (double& v : w) v = u(rng);
  return w;
}

std::shared_ptr<const kinetune::models::Integrator<double>> IntegratorFor(const std::string& name) {
  if (name == "cvode_bdf") {
    CvodeOptions o;
    o.method = "bdf";
    return std::make_shared<CvodeIntegrator>(o);
  }
  return kinetune::models::MakeIntegrator<double>(name);
}

TrackingProblem MakeProblem(const std::string& case_name, const std::string& integrator) {
  const CaseConfig c = PresetCase(case_name);
  return TrackingProblem(
      {{case_name,
        kinetune::toolbox::BuildClosedLoop<double>(c, nullptr,
                                                   {.integrator = IntegratorFor(integrator)}),
        1.0}});
}

// Time per control sample (printed with its unit, e.g. "14.5us").
void SetStepCounter(benchmark::State& state, int horizon) {
  state.counters["per_sample"] = benchmark::Counter(
      static_cast<double>(horizon),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// One objective evaluation: the rollout and its J. `box` = false: the gentle 0.2 w vector;
// true: 16 weight vectors drawn in the box, cycled (the ratio a design sees).
void BM_Rollout(benchmark::State& state, const std::string& case_name,
                const std::string& integrator, bool box = false) {
  const TrackingProblem problem = MakeProblem(case_name, integrator);
  std::vector<std::vector<double>> ws;
  if (box) {
    for (std::uint64_t seed = 1; seed <= 16; ++seed) ws.push_back(BoxWeights(seed));
  } else {
    ws.push_back(Weights());
  }
  for (const auto& w : ws) benchmark::DoNotOptimize(problem.Evaluate(w));  // warm-up
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(problem.Evaluate(ws[i]));
    i = (i + 1) % ws.size();
  }
  SetStepCounter(state, PresetCase(case_name).timing.horizon);
  if (const auto* cvode =
          dynamic_cast<const CvodeIntegrator*>(&problem.cases().front().loop->integrator())) {
    const auto stats = cvode->Stats();
    state.counters["cvode_steps_per_sample"] =
        static_cast<double>(stats.steps) / static_cast<double>(stats.advances);
    state.counters["failures"] = static_cast<double>(stats.failures);
  }
}

BENCHMARK_CAPTURE(BM_Rollout, circle_euler, "paper-circle", "euler");
BENCHMARK_CAPTURE(BM_Rollout, circle_exact_zoh, "paper-circle", "exact_zoh");
BENCHMARK_CAPTURE(BM_Rollout, circle_cvode, "paper-circle", "cvode")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rollout, circle_cvode_bdf, "paper-circle", "cvode_bdf")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rollout, lemniscate_euler, "paper-lemniscate", "euler");
BENCHMARK_CAPTURE(BM_Rollout, lemniscate_exact_zoh, "paper-lemniscate", "exact_zoh");
BENCHMARK_CAPTURE(BM_Rollout, lemniscate_cvode, "paper-lemniscate", "cvode")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rollout, lemniscate_cvode_bdf, "paper-lemniscate", "cvode_bdf")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rollout, circle_box_euler, "paper-circle", "euler", true);
BENCHMARK_CAPTURE(BM_Rollout, circle_box_cvode, "paper-circle", "cvode", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rollout, lemniscate_box_euler, "paper-lemniscate", "euler", true);
BENCHMARK_CAPTURE(BM_Rollout, lemniscate_box_cvode, "paper-lemniscate", "cvode", true)
    ->Unit(benchmark::kMillisecond);

// One exact gradient of J (reverse pass) or one residual Jacobian (3N x 189, forward
// sensitivities), with the gentle weights; after warm-up, so allocation-free.
void BM_Gradient(benchmark::State& state, const std::string& case_name,
                 const std::string& integrator, bool jacobian) {
  const TrackingProblem problem = MakeProblem(case_name, integrator);
  const std::vector<double> w = Weights();
  std::vector<double> g(w.size());
  std::vector<double> r(problem.NumResiduals());
  std::vector<double> jac(r.size() * w.size());
  auto once = [&] {
    if (jacobian) {
      benchmark::DoNotOptimize(problem.EvaluateResiduals(w, r, jac));
    } else {
      benchmark::DoNotOptimize(problem.EvaluateWithGradient(w, g));
    }
  };
  once();  // warm-up: the thread's tape and the sensitivity workspace
  for (auto _ : state) {
    once();
    benchmark::ClobberMemory();
  }
  SetStepCounter(state, PresetCase(case_name).timing.horizon);
}

BENCHMARK_CAPTURE(BM_Gradient, circle_euler, "paper-circle", "euler", false);
BENCHMARK_CAPTURE(BM_Gradient, circle_cvode, "paper-circle", "cvode", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Gradient, lemniscate_euler, "paper-lemniscate", "euler", false);
BENCHMARK_CAPTURE(BM_Gradient, lemniscate_cvode, "paper-lemniscate", "cvode", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Gradient, circle_euler_jacobian, "paper-circle", "euler", true);
BENCHMARK_CAPTURE(BM_Gradient, circle_cvode_jacobian, "paper-circle", "cvode", true)
    ->Unit(benchmark::kMillisecond);

// What one CVODE workspace costs to set up (SUNContext, vector, CVODE memory, solver).
void BM_CvodeSetup(benchmark::State& state) {
  for (auto _ : state) {
    const CvodeIntegrator cvode;
    benchmark::DoNotOptimize(&cvode);
  }
}
BENCHMARK(BM_CvodeSetup)->Unit(benchmark::kMicrosecond);

// The design not taken: a rollout that sets up its CVODE integrator (and workspace) every
// time. Reference and controller are built once, as in BM_Rollout.
void BM_RolloutFreshIntegrator(benchmark::State& state) {
  const CaseConfig c = PresetCase("paper-circle");
  const kinetune::toolbox::LoopBuilder<double> builder(c);
  const std::vector<double> w = Weights();
  for (auto _ : state) {
    const kinetune::models::ClosedLoop<double> loop =
        builder.Build({.integrator = std::make_shared<CvodeIntegrator>()});
    benchmark::DoNotOptimize(kinetune::toolbox::TrackingCost<double>(loop, w));
  }
  SetStepCounter(state, c.timing.horizon);
}
BENCHMARK(BM_RolloutFreshIntegrator)->Unit(benchmark::kMillisecond);

// One sample on one shared integrator, from 1 and 2 threads: the pool's mutex is taken twice
// per sample; with 2 threads the pool holds 2 workspaces.
const CvodeIntegrator& SharedIntegrator() {
  static const CvodeIntegrator cvode;
  return cvode;
}
void BM_CvodeSample(benchmark::State& state) {
  const CvodeIntegrator& cvode = SharedIntegrator();
  kinetune::models::Pose<double> q{1.1, -0.5, 1.5707963267948966};
  const kinetune::models::Twist<double> u{0.12, 0.09};
  for (auto _ : state) {
    q = cvode.Advance(q, u, 0.5);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_CvodeSample)->Unit(benchmark::kMicrosecond)->Threads(1)->Threads(2)->UseRealTime();

// The same sample with its Jacobian by CVODES forward sensitivities (3 parameters).
void BM_CvodeSampleWithJacobian(benchmark::State& state) {
  const CvodeIntegrator& cvode = SharedIntegrator();
  kinetune::models::Pose<double> q{1.1, -0.5, 1.5707963267948966};
  const kinetune::models::Twist<double> u{0.12, 0.09};
  kinetune::models::StepJacobian j;
  for (auto _ : state) {
    q = cvode.AdvanceWithJacobian(q, u, 0.5, &j);
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(j);
  }
}
BENCHMARK(BM_CvodeSampleWithJacobian)->Unit(benchmark::kMicrosecond);

// Keeps every run's time so that the ratios can be printed after the table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Iteration && !run.error_occurred) {
        // Per-iteration real and CPU time, in seconds.
        const double n = static_cast<double>(run.iterations);
        seconds_[run.benchmark_name()] = {run.real_accumulated_time / n,
                                          run.cpu_accumulated_time / n};
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void PrintRatios() const {
    std::printf("\nRatios of one rollout's time (CPU time; real time in brackets):\n");
    for (const std::string c : {"circle", "lemniscate", "circle_box", "lemniscate_box"}) {
      const auto [euler_real, euler] = FindBoth("BM_Rollout/" + c + "_euler");
      for (const std::string other : {"exact_zoh", "cvode", "cvode_bdf"}) {
        const auto [real, t] = FindBoth("BM_Rollout/" + c + "_" + other);
        if (euler > 0 && t > 0) {
          std::printf("  %-14s %-9s / euler = %7.1f [%7.1f]   (%.4g ms vs %.4g us CPU)\n",
                      c.c_str(), other.c_str(), t / euler, real / euler_real, t * 1e3, euler * 1e6);
        }
      }
    }
    const double setup = Find("BM_CvodeSetup");
    const double rollout = Find("BM_Rollout/circle_cvode");
    const double fresh = Find("BM_RolloutFreshIntegrator");
    if (setup > 0 && rollout > 0) {
      std::printf("  one CVODE workspace setup = %.3g us = %.2f%% of one circle rollout\n",
                  setup * 1e6, 100 * setup / rollout);
    }
    if (fresh > 0 && rollout > 0) {
      std::printf("  rollout with a fresh integrator / reused = %.3f\n", fresh / rollout);
    }
    const double sample = Find("BM_CvodeSample/real_time/threads:1");
    const double with_jacobian = Find("BM_CvodeSampleWithJacobian");
    if (sample > 0 && with_jacobian > 0) {
      std::printf("  one sample with its CVODES Jacobian / without = %.2f\n",
                  with_jacobian / sample);
    }
    std::printf("\nThe exact gradient (CPU time):\n");
    for (const std::string c : {"circle", "lemniscate"}) {
      const double cvode_rollout = Find("BM_Rollout/" + c + "_cvode");
      const double euler_rollout = Find("BM_Rollout/" + c + "_euler");
      const double cvode_gradient = Find("BM_Gradient/" + c + "_cvode");
      const double euler_gradient = Find("BM_Gradient/" + c + "_euler");
      if (cvode_gradient > 0 && cvode_rollout > 0) {
        std::printf("  %-10s cvode gradient = %.4g ms = %.2f cvode rollouts", c.c_str(),
                    cvode_gradient * 1e3, cvode_gradient / cvode_rollout);
        if (euler_gradient > 0) {
          std::printf(" = %.0f euler gradients", cvode_gradient / euler_gradient);
        }
        std::printf("\n");
      }
      if (euler_gradient > 0 && euler_rollout > 0) {
        std::printf("  %-10s euler gradient = %.4g us = %.2f euler rollouts\n", c.c_str(),
                    euler_gradient * 1e6, euler_gradient / euler_rollout);
      }
    }
    const double cvode_jacobian = Find("BM_Gradient/circle_cvode_jacobian");
    const double euler_jacobian = Find("BM_Gradient/circle_euler_jacobian");
    const double cvode_rollout = Find("BM_Rollout/circle_cvode");
    if (cvode_jacobian > 0 && cvode_rollout > 0) {
      std::printf(
          "  circle     cvode residual Jacobian (378 x 189) = %.4g ms = %.2f cvode rollouts",
          cvode_jacobian * 1e3, cvode_jacobian / cvode_rollout);
      if (euler_jacobian > 0) std::printf(" = %.0f euler ones", cvode_jacobian / euler_jacobian);
      std::printf("\n");
    }
  }

 private:
  // {real, cpu} seconds per iteration; zeros when the benchmark did not run (filtered out).
  std::pair<double, double> FindBoth(const std::string& name) const {
    const auto it = seconds_.find(name);
    return it == seconds_.end() ? std::pair<double, double>{0.0, 0.0} : it->second;
  }
  double Find(const std::string& name) const { return FindBoth(name).second; }
  std::map<std::string, std::pair<double, double>> seconds_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}

// The robustness Monte Carlo's runs (kinetune robustness: every perturbation on, at its
// default size) one by one through ClosedLoop::Run's perturbed form and side by side in SIMD
// lanes (models/batch_rollout.h), on the same sampled robots; then EvaluateRobustness whole,
// on one thread. Reports ns per control step per run.
//   build/bench/robustness_bench [--benchmark_filter=...]

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_common.h"

#include "kinetune/models/batch_rollout.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/perturbation_sampler.h"
#include "kinetune/toolbox/robustness/robustness_evaluation.h"

namespace {

using namespace kinetune;

using kinetune::bench::SetPerStepCounter;
using kinetune::bench::TestVector;

// `runs` samples of the default robustness options on `case_name`, as EvaluateRobustness
// draws them.
struct SampledRuns {
  SampledRuns(const std::string& case_name, int runs) : config(toolbox::PresetCase(case_name)) {
    const int horizon = config.timing.horizon;
    const toolbox::LoopBuilder<double> builder(config);
    pose_noise.resize(runs, std::vector<double>(3 * horizon));
    wheel_noise.resize(runs, std::vector<double>(2 * horizon));
    perturbations.resize(runs);
    loops.resize(runs);
    for (int i = 0; i < runs; ++i) {
      const std::uint64_t seed = toolbox::SampleSeed(options.seed, i);
      const toolbox::RealRobotSample real =
          toolbox::DrawRealRobot(options, seed, config.robot, config.initial_pose);
      perturbations[i] =
          toolbox::DrawNoise(options, seed, horizon, real, pose_noise[i], wheel_noise[i]);
      loops[i].emplace(
          builder.Parts({.real_robot = real.robot, .initial_pose = real.initial_pose}));
    }
    for (int i = 0; i < runs; ++i) {
      lanes.push_back({&*loops[i], weights.data(), &perturbations[i], options.tube_radius_m});
    }
  }
  toolbox::RobustnessOptions options;
  toolbox::CaseConfig config;
  std::vector<double> weights = TestVector(189);
  std::vector<std::vector<double>> pose_noise, wheel_noise;
  std::vector<models::LoopPerturbation> perturbations;
  std::vector<std::optional<models::ClosedLoop<double>>> loops;
  std::vector<models::BatchLane> lanes;
};

void BM_PerturbedRunsOneByOne(benchmark::State& state, const std::string& case_name) {
  const SampledRuns runs(case_name, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    for (const models::BatchLane& lane : runs.lanes) {
      benchmark::DoNotOptimize(models::RunRolloutSums(lane));
    }
  }
  SetPerStepCounter(state, runs.config.timing.horizon * static_cast<int>(runs.lanes.size()));
}

void BM_PerturbedRunsInLanes(benchmark::State& state, const std::string& case_name) {
  const SampledRuns runs(case_name, static_cast<int>(state.range(0)));
  std::vector<models::RolloutSums> sums(runs.lanes.size());
  for (auto _ : state) {
    models::RunRolloutBatch(runs.lanes, sums);
    benchmark::DoNotOptimize(sums.data());
  }
  SetPerStepCounter(state, runs.config.timing.horizon * static_cast<int>(runs.lanes.size()));
}

// The whole evaluation (sampling, runs, statistics) of 64 samples on both paper paths.
void BM_EvaluateRobustness(benchmark::State& state) {
  const std::vector<toolbox::CaseConfig> cases = {toolbox::PresetCase("paper-circle"),
                                                  toolbox::PresetCase("paper-lemniscate")};
  toolbox::RobustnessOptions options;
  options.samples = 64;
  options.jobs = 1;
  const std::vector<double> weights = TestVector(189);
  for (auto _ : state) {
    benchmark::DoNotOptimize(toolbox::EvaluateRobustness(cases, weights, options).overall);
  }
  int steps = 0;
  for (const auto& c : cases) steps += c.timing.horizon * options.samples;
  SetPerStepCounter(state, steps);
}

}  // namespace

BENCHMARK_CAPTURE(BM_PerturbedRunsOneByOne, circle, "paper-circle")->Arg(16);
BENCHMARK_CAPTURE(BM_PerturbedRunsInLanes, circle, "paper-circle")->Arg(8)->Arg(16);
BENCHMARK_CAPTURE(BM_PerturbedRunsOneByOne, lemniscate, "paper-lemniscate")->Arg(16);
BENCHMARK_CAPTURE(BM_PerturbedRunsInLanes, lemniscate, "paper-lemniscate")->Arg(16);
BENCHMARK(BM_EvaluateRobustness);

BENCHMARK_MAIN();

// A closed-loop rollout on the MuJoCo plant: the paper-preset network on the paper
// circle (tests/data/plant), on the realistic and the stiff plant, beside the same rollout on
// the Euler model. Reports ns per control step ("ns_per_step") and per physics step
// ("ns_per_physics_step": dt_s / physics_step_s = 500 of them per control step).
//   build/bench/plant_bench [--benchmark_filter=...]

#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_common.h"

#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/design/controller_record.h"
#include "kinetune/toolbox/io/weights_io.h"
#include "kinetune/toolbox/plant/case_plant.h"
#include "kinetune/toolbox/plant/plant_rollout.h"

namespace {

using namespace kinetune;

const std::string kDesign =
    std::string(KINETUNE_SOURCE_DIR) + "/tests/data/plant/paper-circle-network.json";

void SetPerPhysicsStepCounter(benchmark::State& state, double steps) {
  state.counters["ns_per_physics_step"] = benchmark::Counter(
      1e-9 * static_cast<double>(state.iterations()) * steps,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_PlantRollout(benchmark::State& state, const std::string& preset) {
  const toolbox::CaseConfig config = toolbox::ReadControllerRecord(kDesign).cases.front().config;
  const std::vector<double> w = toolbox::LoadWeightsFile(kDesign);
  const auto loop = toolbox::BuildClosedLoop<double>(config);
  const toolbox::MujocoPlant plant = toolbox::MakeCasePlant(config, toolbox::PresetPlant(preset));
  const auto session = plant.NewSession();
  for (auto _ : state) {
    benchmark::DoNotOptimize(toolbox::ComputePlantMetrics(*loop, w, *session).tracking.J);
  }
  const int horizon = config.timing.horizon;
  bench::SetPerStepCounter(state, horizon);
  SetPerPhysicsStepCounter(state,
                           static_cast<double>(horizon) * plant.StepsPerPeriod(config.timing.dt_s));
}

void BM_ModelRollout(benchmark::State& state) {
  const toolbox::CaseConfig config = toolbox::ReadControllerRecord(kDesign).cases.front().config;
  const std::vector<double> w = toolbox::LoadWeightsFile(kDesign);
  const auto loop = toolbox::BuildClosedLoop<double>(config);
  for (auto _ : state) benchmark::DoNotOptimize(toolbox::ComputeMetrics(*loop, w).J);
  bench::SetPerStepCounter(state, config.timing.horizon);
}

BENCHMARK_CAPTURE(BM_PlantRollout, realistic, std::string("mujoco"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlantRollout, stiff, std::string("mujoco-stiff"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ModelRollout)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

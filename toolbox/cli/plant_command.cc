#include "plant_command.h"

#include <cmath>

#include "kinetune/toolbox/design/design_output.h"
#include "kinetune/toolbox/io/config_error.h"
#ifdef KINETUNE_WITH_MUJOCO
#include "kinetune/toolbox/plant/case_plant.h"
#include "kinetune/toolbox/plant/plant_rollout.h"
#endif

namespace kinetune::cli {

#ifdef KINETUNE_WITH_MUJOCO

namespace {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

std::vector<toolbox::MujocoPlant> MakePlants(const PlantRun& run,
                                             const toolbox::PlantConfig& config) {
  std::vector<toolbox::MujocoPlant> plants;
  for (const toolbox::WeightedCase& c : run.cases) {
    plants.push_back(toolbox::MakeCasePlant(c.config, config));
  }
  return plants;
}

nlohmann::json PlantFields(const toolbox::PlantMetrics& m) {
  nlohmann::json metrics = toolbox::MetricsJson(m.tracking);
  metrics["torque_saturated_fraction"] = Number(m.torque_saturated_fraction);
  metrics["max_slip_mps"] = Number(m.max_slip_mps);
  metrics["max_mean_torque_nm"] = Number(m.max_mean_torque_nm);
  metrics["physics_ok"] = m.ok;
  return metrics;
}

}  // namespace

nlohmann::json EvaluateOnPlant(const PlantRun& run) {
  const toolbox::PlantConfig config = toolbox::LoadPlantConfig(run.plant);
  const std::vector<toolbox::MujocoPlant> plants = MakePlants(run, config);
  std::vector<toolbox::PlantMetrics> metrics;
  double J = 0, objective = 0, total_weight = 0;
  for (std::size_t i = 0; i < run.cases.size(); ++i) {
    const auto session = plants[i].NewSession();
    metrics.push_back(toolbox::ComputePlantMetrics(*run.loops[i], run.weights, *session,
                                                   run.cases[i].config.objective_terms));
    J += run.cases[i].weight * metrics.back().tracking.J;
    objective += run.cases[i].weight * metrics.back().tracking.objective;
    total_weight += run.cases[i].weight;
  }
  J /= total_weight;
  objective /= total_weight;
  const bool finite = std::isfinite(J) && std::isfinite(objective);
  nlohmann::json out;
  out["integrator"] = "plant";
  out["plant"] = config.name;
  out["plant_config"] = config.ToJson();
  out["J"] = Number(J);
  out["objective"] = finite ? nlohmann::json(objective) : nlohmann::json(nullptr);
  out["finite"] = finite;
  if (run.cases.size() == 1) {
    nlohmann::json fields = PlantFields(metrics.front());
    fields.erase("J");
    fields.erase("objective");
    out.update(fields);
  } else {
    out["cases"] = nlohmann::json::array();
    for (std::size_t i = 0; i < run.cases.size(); ++i) {
      out["cases"].push_back({{"name", run.cases[i].config.name},
                              {"weight", run.cases[i].weight},
                              {"metrics", PlantFields(metrics[i])},
                              {"config", run.cases[i].config.ToJson()}});
    }
  }
  return out;
}

std::string SimulateOnPlantCsv(const PlantRun& run) {
  const toolbox::PlantConfig config = toolbox::LoadPlantConfig(run.plant);
  const std::vector<toolbox::MujocoPlant> plants = MakePlants(run, config);
  const auto session = plants.front().NewSession();
  const toolbox::PlantTimeSeries series =
      toolbox::SimulateOnPlant(*run.loops.front(), run.weights, *session);
  return toolbox::ToCsv(series, run.cases.front().config.timing.dt_s);
}

#else

namespace {
[[noreturn]] void NoPlant() {
  throw toolbox::ConfigError(
      "--plant: this kinetune was built without MuJoCo (install libmujoco-dev, reconfigure)");
}
}  // namespace

nlohmann::json EvaluateOnPlant(const PlantRun&) { NoPlant(); }
std::string SimulateOnPlantCsv(const PlantRun&) { NoPlant(); }

#endif

}  // namespace kinetune::cli

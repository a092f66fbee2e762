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

namespace {

class MujocoRobustnessPlant final : public toolbox::RobustnessPlant {
 public:
  MujocoRobustnessPlant(const std::string& plant, const std::vector<toolbox::CaseConfig>& cases,
                        const toolbox::PlantSpreads& spreads)
      : config_(toolbox::LoadPlantConfig(plant)), cases_(cases), spreads_(spreads) {
    for (const toolbox::CaseConfig& c : cases_) {
      nominal_.push_back(toolbox::MakeCasePlant(c, config_));
    }
    if (!config_.mjcf_file.empty()) return;
    if (config_.servo_time_constant_s == 0 && spreads_.servo_time_constant.size > 0) {
      throw toolbox::ConfigError(
          "--servo-time-constant-spread = " + spreads_.servo_time_constant.Text() +
          "; must be 0 for plant '" + config_.name + "', whose servo is given by its gain");
    }
    // Both ends of every spread must be a plant (each parameter alone; they are independent).
    const char* options[4] = {"--chassis-mass-spread", "--friction-spread",
                              "--servo-time-constant-spread", "--torque-limit-spread"};
    const toolbox::Spread* sizes[4] = {&spreads_.chassis_mass, &spreads_.tyre_friction,
                                       &spreads_.servo_time_constant, &spreads_.torque_limit};
    for (int i = 0; i < 4; ++i) {
      for (const double end : {-1.0, 1.0}) {
        std::array<double, 4> units{0, 0, 0, 0};
        units[i] = end;
        std::string error;
        if (!Drawn(units).IsValid(&error)) {
          throw toolbox::ConfigError(std::string(options[i]) + " = " + sizes[i]->Text() +
                                     "; must keep the plant possible at both ends: " + error);
        }
      }
    }
  }

  std::unique_ptr<models::PlantSession> NewSession(
      std::size_t path, const toolbox::PlantRunDraw& draw) const override {
    // A user's robot file is not perturbed (EvaluateRobustness refuses sizes for it): every
    // sample runs the file's robot.
    if (draw.nominal || !Perturbable()) return nominal_[path].NewSession();
    const toolbox::MujocoPlant plant = toolbox::MakeCasePlant(
        cases_[path], Drawn(draw.units), {draw.axle_length_m, draw.wheel_radius_m});
    return plant.NewSession();  // the session keeps the model alive
  }
  std::string Name() const override { return config_.name; }
  nlohmann::json Describe() const override {
    return {{"name", config_.name}, {"config", config_.ToJson()}};
  }
  bool Perturbable() const override { return config_.mjcf_file.empty(); }

 private:
  toolbox::PlantConfig Drawn(const std::array<double, 4>& u) const {
    toolbox::PlantConfig c = config_;
    c.chassis_mass_kg = spreads_.chassis_mass.Apply(config_.chassis_mass_kg, u[0]);
    c.tyre_friction = spreads_.tyre_friction.Apply(config_.tyre_friction, u[1]);
    if (config_.servo_time_constant_s > 0) {
      c.servo_time_constant_s =
          spreads_.servo_time_constant.Apply(config_.servo_time_constant_s, u[2]);
    }
    c.torque_limit_nm = spreads_.torque_limit.Apply(config_.torque_limit_nm, u[3]);
    return c;
  }

  toolbox::PlantConfig config_;
  std::vector<toolbox::CaseConfig> cases_;
  toolbox::PlantSpreads spreads_;
  std::vector<toolbox::MujocoPlant> nominal_;
};

}  // namespace

std::unique_ptr<toolbox::RobustnessPlant> MakeRobustnessPlant(
    const std::string& plant, const std::vector<toolbox::CaseConfig>& cases,
    const toolbox::PlantSpreads& spreads) {
  return std::make_unique<MujocoRobustnessPlant>(plant, cases, spreads);
}

std::unique_ptr<toolbox::DesignPlant> MakeDesignPlant(
    const std::string& plant, const std::vector<toolbox::WeightedCase>& cases,
    const std::vector<toolbox::CaseConfig>& validation_cases) {
  const toolbox::PlantConfig config = toolbox::LoadPlantConfig(plant);
  auto plants = std::make_shared<std::vector<toolbox::MujocoPlant>>();
  std::vector<toolbox::ObjectiveTerms> terms;
  for (const toolbox::WeightedCase& c : cases) {
    plants->push_back(toolbox::MakeCasePlant(c.config, config));
    terms.push_back(c.config.objective_terms);
  }
  for (const toolbox::CaseConfig& c : validation_cases) {
    plants->push_back(toolbox::MakeCasePlant(c, config));
    terms.push_back(c.objective_terms);
  }
  auto judge = std::make_unique<toolbox::DesignPlant>();
  judge->name = config.name;
  judge->config = config.ToJson();
  judge->evaluate = [plants, terms](std::size_t i, const models::ClosedLoop<double>& loop,
                                    std::span<const double> params) {
    const auto session = (*plants)[i].NewSession();
    const toolbox::PlantMetrics m = toolbox::ComputePlantMetrics(loop, params, *session, terms[i]);
    return toolbox::PlantCaseResult{m.tracking.J, m.torque_saturated_fraction, m.max_slip_mps,
                                    m.ok};
  };
  return judge;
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
std::unique_ptr<toolbox::RobustnessPlant> MakeRobustnessPlant(
    const std::string&, const std::vector<toolbox::CaseConfig>&, const toolbox::PlantSpreads&) {
  NoPlant();
}
std::unique_ptr<toolbox::DesignPlant> MakeDesignPlant(const std::string&,
                                                      const std::vector<toolbox::WeightedCase>&,
                                                      const std::vector<toolbox::CaseConfig>&) {
  NoPlant();
}

#endif

}  // namespace kinetune::cli

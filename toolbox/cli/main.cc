// kinetune: the command-line front end of the toolbox.
//   kinetune cases                                  list the built-in cases
//   kinetune show-case CASE                         print a case as editable JSON
//   kinetune evaluate --case CASE --weights FILE    J and side metrics as one JSON object
//   kinetune simulate --case CASE --weights FILE --output FILE.csv
// Every error is one line on stderr naming the input and what is allowed; exit status 2 for
// bad input, 1 for a failure while running.

#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "kinetune/toolbox/atomic_file.h"
#include "kinetune/toolbox/case_builder.h"
#include "kinetune/toolbox/case_config.h"
#include "kinetune/toolbox/config_error.h"
#include "kinetune/toolbox/time_series.h"
#include "kinetune/toolbox/tracking_metrics.h"
#include "kinetune/toolbox/version.h"
#include "kinetune/toolbox/weights_io.h"

namespace {

using namespace kinetune;
using kinetune::toolbox::ConfigError;

struct RolloutArgs {
  std::string case_name;
  std::string weights_file;
  std::string integrator;  // empty: the case's own
};

void AddRolloutOptions(CLI::App* command, RolloutArgs& args) {
  command->add_option("--case", args.case_name, "preset name (paper-circle, paper-lemniscate) "
                                                "or path of a JSON case file")
      ->required();
  command->add_option("--weights", args.weights_file,
                      "controller parameters: numbers separated by spaces or commas, a JSON "
                      "array, or a controller JSON with a \"weights\" array")
      ->required();
  command->add_option("--integrator", args.integrator, "override the case's integrator")
      ->check(CLI::IsMember(models::IntegratorNames()));
}

struct LoadedRollout {
  toolbox::CaseConfig config;
  std::shared_ptr<const models::ClosedLoop<double>> loop;
  std::vector<double> weights;
};

LoadedRollout Load(const RolloutArgs& args) {
  LoadedRollout r;
  r.config = toolbox::LoadCaseConfig(args.case_name);
  if (!args.integrator.empty()) r.config.integrator = args.integrator;
  r.loop = toolbox::BuildClosedLoop<double>(r.config);
  r.weights = toolbox::LoadWeightsFile(args.weights_file);
  if (static_cast<int>(r.weights.size()) != r.loop->NumParameters()) {
    throw ConfigError(args.weights_file + ": holds " + std::to_string(r.weights.size()) +
                      " numbers; the " + std::string(r.loop->controller().Name()) +
                      " controller of case '" + r.config.name + "' needs " +
                      std::to_string(r.loop->NumParameters()));
  }
  return r;
}

// JSON has no NaN or infinity; a diverged rollout reports null for those fields.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

int Evaluate(const RolloutArgs& args) {
  const LoadedRollout r = Load(args);
  const toolbox::TrackingMetrics m = toolbox::ComputeMetrics(*r.loop, r.weights);
  const bool finite = std::isfinite(m.J);
  nlohmann::json out;
  out["kinetune_version"] = kinetune::kVersion;
  out["case"] = r.config.name;
  out["integrator"] = r.config.integrator;
  out["controller"] = r.config.controller.type;
  out["weights_file"] = args.weights_file;
  // The objective as a solver sees it: +infinity (null here) whenever the rollout diverged.
  out["J"] = finite ? nlohmann::json(m.J) : nlohmann::json(nullptr);
  out["finite"] = finite;
  out["mse_ex"] = Number(m.mse_ex);
  out["mse_ey"] = Number(m.mse_ey);
  out["mse_eth"] = Number(m.mse_eth);
  out["max_pos_err"] = Number(m.max_pos_err);
  out["final_err_pos"] = Number(m.final_err_pos);
  out["effort_mean_sq_wheel"] = Number(m.effort_mean_sq_wheel);
  out["max_wheel_speed"] = Number(m.max_wheel_speed);
  out["mean_linear_speed"] = Number(m.mean_linear_speed);
  out["q_final"] = {Number(m.q_final.x), Number(m.q_final.y), Number(m.q_final.theta)};
  out["config"] = r.config.ToJson();
  std::cout << out.dump(2) << "\n";
  return 0;
}

int Simulate(const RolloutArgs& args, const std::string& output) {
  const LoadedRollout r = Load(args);
  const toolbox::TimeSeries series = toolbox::Simulate(*r.loop, r.weights);
  toolbox::WriteFileAtomically(output, toolbox::ToCsv(series, r.config.timing.dt_s));
  std::cerr << "kinetune: wrote " << series.rows.size() + 1 << " rows to " << output << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kinetune: design and evaluate kinematic controllers for differential-drive "
               "robots (version " + std::string(kinetune::kVersion) + ")"};
  app.set_version_flag("--version", std::string(kinetune::kVersion));
  app.require_subcommand(1);

  auto* cases = app.add_subcommand("cases", "list the built-in cases");
  std::string shown_case;
  auto* show = app.add_subcommand("show-case", "print a case as editable JSON");
  show->add_option("case", shown_case, "preset name or case file")->required();

  RolloutArgs eval_args;
  auto* evaluate = app.add_subcommand("evaluate", "J (eq. 38) and side metrics, as JSON");
  AddRolloutOptions(evaluate, eval_args);

  RolloutArgs sim_args;
  std::string output;
  auto* simulate = app.add_subcommand("simulate", "the rollout's time series as CSV");
  AddRolloutOptions(simulate, sim_args);
  simulate->add_option("--output,-o", output, "CSV file to write")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*cases) {
      for (const auto& name : toolbox::PresetCaseNames()) std::cout << name << "\n";
      return 0;
    }
    if (*show) {
      std::cout << toolbox::LoadCaseConfig(shown_case).ToJson().dump(2) << "\n";
      return 0;
    }
    if (*evaluate) return Evaluate(eval_args);
    if (*simulate) return Simulate(sim_args, output);
  } catch (const ConfigError& e) {
    std::cerr << "kinetune: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "kinetune: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// kinetune: the command-line front end of the toolbox.
//   kinetune cases                                  list the built-in cases
//   kinetune show-case CASE                         print a case as editable JSON
//   kinetune designs                                list the built-in designs
//   kinetune design CONFIG [--output DIR] [--force] [--seed N] [--budget N] [--quiet]
//                          [--no-figures] [--no-bound] [--plant PLANT]
//                                                   design a controller, write an output folder
//                                                   (--plant: each case's J on the plant too)
//   kinetune evaluate [--case CASE | --suite SUITE] --weights FILE [--gradient]
//                                                   J and side metrics as one JSON object (the
//                                                   case may come from a controller.json)
//   kinetune simulate --case CASE --weights FILE --output FILE.csv
//   (evaluate, simulate and robustness: --plant mujoco|mujoco-stiff|PLANT.json|ROBOT.xml runs
//    the loop on the MuJoCo physics plant instead of the model; toolbox/plant)
//   kinetune export CONTROLLER.json --language c|cpp [--precision double|float] --output DIR
//                   [--case CASE] [--force]
//                                                   the controller as self-contained C or C++
//   kinetune robustness CONTROLLER.json [--suite SUITE] [--samples N] [--seed S] [--jobs T]
//                       [--output DIR] [--force] [perturbation sizes]
//                                                   Monte Carlo robustness of a controller
// Every error is one line on stderr naming the input and what is allowed; exit status 2 for
// bad input, 1 for a failure while running, 130 for a design interrupted by SIGINT/SIGTERM
// (its best-so-far controller is written all the same) or a robustness run (nothing written).

#include <signal.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "stop_signal.h"
#include "study_commands.h"
#include "bench_command.h"
#include "suite_command.h"
#include "robustness_command.h"
#include "plant_command.h"
#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/design/controller_record.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/design/design.h"
#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/config/design_overrides.h"
#include "kinetune/toolbox/io/json_reader.h"
#include "kinetune/toolbox/design/design_output.h"
#include "kinetune/toolbox/design/time_series.h"
#include "kinetune/toolbox/export/controller_files.h"
#include "kinetune/toolbox/export/export_folder.h"
#include "kinetune/toolbox/export/export_source.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/io/version.h"
#include "kinetune/toolbox/io/weights_io.h"

namespace {

using namespace kinetune;
using kinetune::toolbox::ConfigError;

constexpr int kExitInterrupted = 130;  // 128 + SIGINT, what shells report for Ctrl-C

struct RolloutArgs {
  std::string case_name;   // empty: the case(s) recorded in a controller JSON
  std::string weights_file;
  std::string integrator;  // empty: the case's own
  std::string suite;       // evaluate: a suite's generated cases instead of --case
  std::string plant;       // empty: the model; else the physics plant (plant_command.h)
};

void AddRolloutOptions(CLI::App* command, RolloutArgs& args) {
  command->add_option("--case", args.case_name,
                      "preset name (paper-circle, paper-lemniscate) or path of a JSON case "
                      "file; optional when --weights is a controller.json written by "
                      "'kinetune design' (its recorded case is used)");
  command->add_option("--weights", args.weights_file,
                      "controller parameters: numbers separated by spaces or commas, a JSON "
                      "array, or a controller JSON with a \"weights\" array")
      ->required();
  command->add_option("--integrator", args.integrator, "override the case's integrator")
      ->check(CLI::IsMember(models::IntegratorNames()));
  command->add_option("--plant", args.plant,
                      "run on the MuJoCo physics plant instead of the model: mujoco (the "
                      "realistic robot), mujoco-stiff (its stiff limit), a plant JSON file or "
                      "the robot's MJCF file (.xml)");
}

struct LoadedRollout {
  std::vector<toolbox::WeightedCase> cases;
  std::vector<std::shared_ptr<const models::ClosedLoop<double>>> loops;
  std::vector<double> weights;
  std::string suite;  // the suite's name when the cases are a suite's
};

LoadedRollout Load(const RolloutArgs& args) {
  LoadedRollout r;
  if (!args.suite.empty()) {
    if (!args.case_name.empty()) throw ConfigError("--suite and --case: give one of them");
    std::optional<toolbox::ControllerRecord> record;
    try {
      record = toolbox::ReadControllerRecord(args.weights_file);
    } catch (const ConfigError&) {
      // Plain weights: the suite's own controller structure, checked against their count below.
    }
    const toolbox::SuiteConfig suite = toolbox::LoadSuiteConfig(args.suite);
    const std::vector<toolbox::CaseConfig> cases =
        record ? toolbox::SuiteCasesForController(suite, args.suite, *record, args.weights_file)
               : toolbox::GenerateSuite(suite);
    for (const toolbox::CaseConfig& c : cases) r.cases.push_back({c, 1.0});
    r.suite = suite.name;
  } else if (!args.case_name.empty()) {
    r.cases.push_back({toolbox::LoadCaseConfig(args.case_name), 1.0});
  } else {
    r.cases = toolbox::ReadControllerRecord(args.weights_file).cases;
  }
  r.weights = toolbox::LoadWeightsFile(args.weights_file);
  for (auto& c : r.cases) {
    if (!args.integrator.empty()) c.config.integrator = args.integrator;
    r.loops.push_back(toolbox::BuildClosedLoop<double>(c.config));
    const auto& loop = *r.loops.back();
    if (static_cast<int>(r.weights.size()) != loop.NumParameters()) {
      throw ConfigError(args.weights_file + ": holds " + std::to_string(r.weights.size()) +
                        " numbers; the " + std::string(loop.controller().Name()) +
                        " controller of case '" + c.config.name + "' needs " +
                        std::to_string(loop.NumParameters()));
    }
  }
  return r;
}

// JSON has no NaN or infinity; a diverged rollout reports null for those fields.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

cli::PlantRun PlantRunOf(const RolloutArgs& args, const LoadedRollout& r) {
  if (!args.integrator.empty()) {
    throw ConfigError("--integrator and --plant: the plant replaces the integrator; give one");
  }
  return {args.plant, r.cases, r.loops, r.weights};
}

std::string CaseNames(const LoadedRollout& r) {
  std::string case_names;
  for (const auto& c : r.cases) case_names += (case_names.empty() ? "" : "+") + c.config.name;
  if (!r.suite.empty()) case_names = toolbox::SuiteLabel(r.suite, r.cases.size());
  return case_names;
}

// evaluate --plant: the same JSON, J and the side metrics measured on the plant, and the
// plant's own metrics.
int EvaluateOnPlant(const RolloutArgs& args, const LoadedRollout& r, bool gradient) {
  if (gradient) throw ConfigError("--gradient and --plant: the plant offers no gradient");
  const nlohmann::json plant = cli::EvaluateOnPlant(PlantRunOf(args, r));
  nlohmann::json out;
  out["kinetune_version"] = kinetune::kVersion;
  out["case"] = CaseNames(r);
  out["controller"] = r.cases.front().config.controller.type();
  out["weights_file"] = args.weights_file;
  out.update(plant);
  if (r.cases.size() == 1) out["config"] = r.cases.front().config.ToJson();
  std::cout << out.dump(2) << "\n";
  return 0;
}

int Evaluate(const RolloutArgs& args, bool gradient) {
  const LoadedRollout r = Load(args);
  if (!args.plant.empty()) return EvaluateOnPlant(args, r, gradient);
  std::vector<toolbox::TrackingCase> tracking;
  for (std::size_t i = 0; i < r.cases.size(); ++i) {
    tracking.push_back({r.cases[i].config.name, r.loops[i], r.cases[i].weight,
                        r.cases[i].config.objective_terms});
  }
  toolbox::TrackingProblem problem(std::move(tracking));
  const std::string case_names = CaseNames(r);
  if (gradient && !problem.HasGradient()) {
    throw ConfigError("--gradient: the objective of case " + case_names +
                      " offers no gradient in this build");
  }
  // The objective exactly as a solver sees it (weighted mean over the cases; +infinity, null
  // here, whenever a rollout diverged): what a design recorded as its objective. J is the
  // tracking error of eq. 38 alone (their weighted mean), what a design recorded as its J;
  // the two are the same number when no case adds objective terms.
  std::vector<double> g;
  double objective = 0;
  if (gradient) {
    g.assign(r.weights.size(), 0.0);
    objective = problem.EvaluateWithGradient(r.weights, g);
  } else {
    objective = problem.Evaluate(r.weights);
  }
  std::vector<toolbox::TrackingMetrics> metrics;
  double J = 0, total_weight = 0;  // Evaluate's sum and order: the same bits
  for (std::size_t i = 0; i < r.cases.size(); ++i) {
    metrics.push_back(toolbox::ComputeMetrics(*r.loops[i], r.weights,
                                              r.cases[i].config.objective_terms));
    J += r.cases[i].weight * metrics.back().J;
    total_weight += r.cases[i].weight;
  }
  J /= total_weight;
  const bool finite = std::isfinite(objective) && std::isfinite(J);
  nlohmann::json out;
  out["kinetune_version"] = kinetune::kVersion;
  out["case"] = case_names;
  out["integrator"] = r.cases.front().config.integrator;
  out["controller"] = r.cases.front().config.controller.type();
  out["weights_file"] = args.weights_file;
  out["J"] = finite ? nlohmann::json(J) : nlohmann::json(nullptr);
  out["objective"] = finite ? nlohmann::json(objective) : nlohmann::json(nullptr);
  out["finite"] = finite;
  if (r.cases.size() == 1) {
    nlohmann::json case_metrics = toolbox::MetricsJson(metrics.front());
    case_metrics.erase("J");
    case_metrics.erase("objective");
    out.update(case_metrics);
    out["config"] = r.cases.front().config.ToJson();
  } else {
    out["cases"] = nlohmann::json::array();
    for (std::size_t i = 0; i < r.cases.size(); ++i) {
      out["cases"].push_back(
          {{"name", r.cases[i].config.name},
           {"weight", r.cases[i].weight},
           {"metrics", toolbox::MetricsJson(metrics[i])},
           {"config", r.cases[i].config.ToJson()}});
    }
  }
  if (gradient) {
    nlohmann::json array = nlohmann::json::array();
    for (double v : g) array.push_back(Number(v));
    out["gradient"] = array;
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

int Simulate(const RolloutArgs& args, const std::string& output) {
  const LoadedRollout r = Load(args);
  if (r.cases.size() != 1) {
    throw ConfigError("simulate: '" + args.weights_file + "' records " +
                      std::to_string(r.cases.size()) + " cases; pick one with --case");
  }
  if (!args.plant.empty()) {
    const std::string csv = cli::SimulateOnPlantCsv(PlantRunOf(args, r));
    toolbox::WriteFileAtomically(output, csv);
    std::cerr << "kinetune: wrote " << r.cases.front().config.timing.horizon + 1
              << " rows (on the plant " << args.plant << ") to " << output << "\n";
    return 0;
  }
  const toolbox::TimeSeries series = toolbox::Simulate(*r.loops.front(), r.weights);
  toolbox::WriteFileAtomically(output,
                               toolbox::ToCsv(series, r.cases.front().config.timing.dt_s));
  std::cerr << "kinetune: wrote " << series.rows.size() + 1 << " rows to " << output << "\n";
  return 0;
}

// ---- design ---------------------------------------------------------------------------------

struct DesignArgs {
  std::string config;
  std::string output;
  bool force = false;
  bool quiet = false;
  bool no_figures = false;
  bool no_bound = false;
  std::string plant;         // empty: no plant; else each case's J on it in the report
  std::int64_t seed = -1;    // < 0: the config's
  std::int64_t budget = -1;  // < 0: the config's
  std::string robot;         // empty: the config's robot
  std::optional<double> rate_hz;  // none: the config's control period
};

int Design(const DesignArgs& args) {
  toolbox::DesignConfig config = toolbox::LoadDesignConfig(args.config);
  if (!args.robot.empty()) {
    const std::optional<nlohmann::json> robot = toolbox::ReadJsonFile(args.robot);
    if (!robot) {
      throw ConfigError("--robot = \"" + args.robot +
                        "\"; must name a readable JSON file of robot fields");
    }
    config = toolbox::WithRobot(config, *robot, args.robot);
  }
  if (args.rate_hz) config = toolbox::WithControlRate(config, *args.rate_hz);
  if (args.seed >= 0) config.seed = static_cast<std::uint64_t>(args.seed);
  if (args.budget >= 0) config.max_evaluations = args.budget;
  if (args.seed >= 0 || args.budget >= 0) {
    toolbox::ValidateDesignSolver(config, "command line (--seed/--budget) with " + args.config);
  }
  std::string output = !args.output.empty() ? args.output : config.output;
  if (output.empty()) output = "out/" + config.name;
  // Refuse an existing folder before the work, not after it.
  toolbox::CheckOutputFolder(output, args.force);
  // A bad plant is bad input before the design runs, not after it.
  const std::unique_ptr<toolbox::DesignPlant> plant =
      args.plant.empty() ? nullptr
                         : kinetune::cli::MakeDesignPlant(args.plant, config.cases,
                                                          config.validation_cases);

  // SIGINT/SIGTERM: the solver stops at the end of its current iteration and the design is
  // written with what it found.
  const std::atomic<bool>& stop_requested = kinetune::cli::InstallStopHandlers();
  toolbox::DesignRunOptions run;
  run.progress = args.quiet ? nullptr : &std::cerr;
  run.stop_flag = &stop_requested;
  run.open_loop_bound = !args.no_bound;
  run.plant = plant.get();
  const toolbox::DesignResult result = toolbox::RunDesign(config, run);
  if (!result.Ok()) {
    std::cerr << "kinetune: error: design '" << config.name << "' failed: "
              << solvers::TerminationReasonName(result.summary.termination) << ": "
              << result.summary.message << "\n";
    return 1;
  }
  toolbox::DesignOutputOptions write;
  write.force = args.force;
  write.figures = !args.no_figures;
  const toolbox::DesignOutputSummary written = toolbox::WriteDesignOutput(result, output, write);
  for (const std::string& w : written.warnings) std::cerr << "kinetune: warning: " << w << "\n";
  std::cout << "design " << config.name << ": J = " << result.J << "  ("
            << result.summary.evaluations << " evaluations, "
            << solvers::TerminationReasonName(result.summary.termination) << ", "
            << result.summary.wall_time_s << " s)\n";
  if (result.open_loop_bound) {
    char gap[32];
    std::snprintf(gap, sizeof gap, "%.1f", 100.0 * (result.J / *result.open_loop_bound - 1.0));
    std::cout << "open-loop bound " << *result.open_loop_bound << ": J is " << gap
              << "% above it (no controller from the same initial pose scores lower)\n";
  }
  if (result.plant_J) {
    std::cout << "on the plant " << result.plant_name << ": J = " << *result.plant_J << "\n";
  }
  std::cout << "wrote " << written.folder << "/report.md\n";
  if (result.UserStopped() && stop_requested.load()) {
    std::cerr << "kinetune: interrupted; the best controller found so far was written\n";
    return kExitInterrupted;
  }
  return 0;
}

// ---- export ---------------------------------------------------------------------------------

struct ExportArgs {
  std::string weights_file;
  std::string case_name;  // empty: the case the controller JSON records
  std::string language;
  std::string precision = "double";
  std::string output;
  bool force = false;
};

int Export(const ExportArgs& args) {
  toolbox::ExportOptions options;
  options.language = toolbox::ExportLanguageFromString(args.language);
  options.precision = toolbox::ExportPrecisionFromString(args.precision);
  toolbox::CheckExportFolder(args.output, args.force);
  const toolbox::ExportSource source = toolbox::LoadExportSource(args.weights_file, args.case_name);
  const std::vector<toolbox::ExportedFile> files = toolbox::ControllerFiles(source, options);
  const std::string folder = toolbox::WriteExportFolder(files, args.output, args.force);
  for (const toolbox::ExportedFile& f : files) {
    std::cout << "wrote " << folder << "/" << f.name << "\n";
  }
  return 0;
}

}  // namespace

// The pagmo solvers' plugin (solvers/pagmo/CMakeLists.txt), loaded only if a pagmo solver is
// asked for: beside this binary (the build tree), else in the install tree's lib/kinetune.
void AddPagmoPlugin() {
#ifdef KINETUNE_PLUGIN_DIR_FROM_BIN
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return;
  for (const std::filesystem::path& dir :
       {self.parent_path(), self.parent_path() / KINETUNE_PLUGIN_DIR_FROM_BIN}) {
    const std::filesystem::path plugin = dir / "kinetune_pagmo.so";
    if (std::filesystem::exists(plugin, error)) {
      kinetune::solvers::AddSolverPlugin(plugin.lexically_normal().string());
      return;
    }
  }
#endif
}

int main(int argc, char** argv) {
  // The optional solvers ceres and ipopt registered themselves before main(): linking their
  // libraries is enough (each target's -u link option, solvers/*/CMakeLists.txt).
  AddPagmoPlugin();
  CLI::App app{"kinetune: design and evaluate kinematic controllers for differential-drive "
               "robots (version " + std::string(kinetune::kVersion) + ")"};
  app.set_version_flag("--version", std::string(kinetune::kVersion));
  app.require_subcommand(1);

  auto* cases = app.add_subcommand("cases", "list the built-in cases");
  std::string shown_case;
  auto* show = app.add_subcommand("show-case", "print a case as editable JSON");
  show->add_option("case", shown_case, "preset name or case file")->required();

  kinetune::cli::ShowSuiteArgs suite_args;
  auto* show_suite = app.add_subcommand(
      "show-suite", "print a training suite's generated cases as plain case JSON");
  show_suite->add_option("suite", suite_args.suite, "suite file, or design file with a suite")
      ->required();
  show_suite->add_option("--paths", suite_args.paths_dir,
                         "also write each case's path as DIR/<case>.csv with DIR/<case>.json");

  auto* designs = app.add_subcommand("designs", "list the built-in designs");
  std::string shown_design;
  auto* show_design = app.add_subcommand("show-design", "print a design config as JSON");
  show_design->add_option("design", shown_design, "design preset name or design file")
      ->required();

  DesignArgs design_args;
  auto* design = app.add_subcommand(
      "design", "design a controller: run the solver, write controller.json, time series, "
                "history, report.md and figures to an output folder");
  design->add_option("config", design_args.config,
                     "design preset (kinetune designs) or path of a JSON design file")
      ->required();
  design->add_option("--output,-o", design_args.output,
                     "output folder (default: the config's \"output\", else out/<name>)");
  design->add_flag("--force", design_args.force,
                   "replace an existing design folder (only once the new one is complete)");
  design->add_option("--seed", design_args.seed, "override the config's seed")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 53));
  design->add_option("--budget", design_args.budget,
                     "override the config's budget (objective evaluations, 0 = no limit)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 53));
  design->add_option("--robot", design_args.robot,
                     "JSON file of robot fields (axle_length_m, wheel_radius_m, "
                     "max_wheel_speed_mps, ...) that replace every case's robot");
  design->add_option("--rate", design_args.rate_hz,
                     "control rate in Hz for every case (dt = 1/rate; durations kept)");
  design->add_flag("--quiet,-q", design_args.quiet, "no progress line on stderr");
  design->add_flag("--no-figures", design_args.no_figures, "do not run gnuplot");
  design->add_flag("--no-bound", design_args.no_bound,
                   "do not compute the cases' open-loop bound (the report's gap column)");
  design->add_option("--plant", design_args.plant,
                     "also run the designed controller on this MuJoCo plant (mujoco, "
                     "mujoco-stiff, PLANT.json, ROBOT.xml): each case's J on it in the report "
                     "and controller.json (about 0.4 s a paper case)");

  RolloutArgs eval_args;
  bool eval_gradient = false;
  auto* evaluate = app.add_subcommand("evaluate", "J (eq. 38) and side metrics, as JSON");
  AddRolloutOptions(evaluate, eval_args);
  evaluate->add_option("--suite", eval_args.suite,
                       "evaluate on this suite's generated cases (suite file, or design file "
                       "with a suite; each case weighted 1) instead of --case or the recorded "
                       "cases");
  evaluate->add_flag("--gradient", eval_gradient,
                     "add the gradient of J with respect to the weights (\"gradient\")");

  RolloutArgs sim_args;
  std::string output;
  auto* simulate = app.add_subcommand("simulate", "the rollout's time series as CSV");
  AddRolloutOptions(simulate, sim_args);
  simulate->add_option("--output,-o", output, "CSV file to write")->required();

  ExportArgs export_args;
  auto* export_command = app.add_subcommand(
      "export", "write the controller as self-contained code for the robot: C99 "
                "(kt_controller.h, kt_controller.c) or a C++17 header (kt_controller.hpp)");
  export_command
      ->add_option("controller", export_args.weights_file,
                   "controller.json written by 'kinetune design' (or any weights file, with "
                   "--case)")
      ->required();
  export_command->add_option("--language", export_args.language, "c or cpp")->required();
  export_command->add_option("--precision", export_args.precision,
                             "double (default: the toolbox's arithmetic) or float");
  export_command->add_option("--output,-o", export_args.output, "output folder")->required();
  export_command->add_option("--case", export_args.case_name,
                             "preset or case file; by default the case the controller JSON "
                             "records");
  export_command->add_flag("--force", export_args.force,
                           "replace an existing export folder (only once the new one is complete)");

  kinetune::cli::StudyArgs study_args;
  auto* study = kinetune::cli::AddStudyCommand(app, study_args);
  kinetune::cli::ReportArgs report_args;
  auto* report = kinetune::cli::AddReportCommand(app, report_args);
  kinetune::cli::RobustnessArgs robustness_args;
  auto* robustness = kinetune::cli::AddRobustnessCommand(app, robustness_args);
  kinetune::cli::BenchArgs bench_args;
  auto* bench = kinetune::cli::AddBenchCommand(app, bench_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here too (CLI11 exits 0 for them); any other parse error is
    // bad input, exit 2 as documented, not CLI11's own codes (105, 106, 109, ...).
    const int cli11_code = app.exit(e);
    return cli11_code == 0 ? 0 : 2;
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
    if (*show_suite) return kinetune::cli::RunShowSuiteCommand(suite_args);
    if (*designs) {
      for (const auto& name : toolbox::DesignPresetNames()) std::cout << name << "\n";
      return 0;
    }
    if (*show_design) {
      std::cout << toolbox::LoadDesignConfig(shown_design).ToJson().dump(2) << "\n";
      return 0;
    }
    if (*design) return Design(design_args);
    if (*evaluate) return Evaluate(eval_args, eval_gradient);
    if (*simulate) return Simulate(sim_args, output);
    if (*export_command) return Export(export_args);
    if (*study) return kinetune::cli::RunStudyCommand(study_args, &argc, &argv);
    if (*report) return kinetune::cli::RunReportCommand(report_args);
    if (*robustness) return kinetune::cli::RunRobustnessCommand(robustness_args);
    if (*bench) return kinetune::cli::RunBenchCommand(bench_args);
  } catch (const ConfigError& e) {
    std::cerr << "kinetune: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "kinetune: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

#include "robustness_command.h"

#include <filesystem>
#include <iostream>

#include "kinetune/toolbox/design/controller_record.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/weights_io.h"
#include "kinetune/toolbox/robustness/robustness_evaluation.h"
#include "kinetune/toolbox/robustness/robustness_output.h"
#include "plant_command.h"
#include "stop_signal.h"

namespace kinetune::cli {

CLI::App* AddRobustnessCommand(CLI::App& app, RobustnessArgs& args) {
  toolbox::RobustnessOptions& o = args.options;
  auto* command = app.add_subcommand(
      "robustness", "Monte Carlo robustness of a designed controller: perturbed start, real "
                    "robot off the model, pose and wheel-speed noise; statistics of J, JSON, "
                    "Markdown and plots");
  command->add_option("controller", args.controller, "controller.json written by 'kinetune design'")
      ->required();
  command->add_option("--suite", args.suite,
                      "evaluate on this suite's generated cases (suite file, or design file "
                      "with a suite) instead of the controller's recorded cases");
  args.samples_option = command->add_option(
      "--samples", o.samples, "Monte Carlo samples per path (default 100; 20 on a --plant)");
  command->add_option("--seed", o.seed, "seed of the samples (default 1)");
  command->add_option("--jobs,-j", o.jobs, "threads (default 0: all cores; never changes results)");
  command->add_option("--output,-o", args.output,
                      "output folder (default out/robustness-<controller file's folder>)");
  command->add_flag("--force", args.force, "replace an existing robustness folder");
  command->add_flag("--quiet,-q", args.quiet, "no progress on stderr");
  command->add_flag("--no-figures", args.no_figures, "do not run gnuplot");
  command->add_option("--position-offset", o.position_offset_m,
                      "start x, y off the case's by U[-this, this] m (default 0.2)");
  command->add_option("--heading-offset", o.heading_offset_rad,
                      "start heading off by U[-this, this] rad (default 0.3)");
  args.axle_option = command->add_option(
      "--axle-error", o.axle_length_error,
      "real axle length off nominal by up to this fraction (default 0.05)");
  args.radius_option = command->add_option(
      "--wheel-radius-error", o.wheel_radius_error,
      "each real wheel radius off nominal by up to this fraction (default 0.05)");
  command->add_option("--pose-noise-position", o.pose_noise_position_m,
                      "sigma of the measured x and y, m (default 0.01)");
  command->add_option("--pose-noise-heading", o.pose_noise_heading_rad,
                      "sigma of the measured heading, rad (default 0.01)");
  command->add_option("--wheel-noise", o.wheel_speed_noise_mps,
                      "sigma of each wheel's speed, m/s (default 0.01)");
  command->add_option("--tube", o.tube_radius_m,
                      "tube radius around the path, m (default 0.3)");
  command->add_option("--plant", args.plant,
                      "run on the MuJoCo physics plant: mujoco, mujoco-stiff, PLANT.json or "
                      "ROBOT.xml (about 0.4 s of CPU a run)");
  command->add_option("--chassis-mass-spread", args.chassis_mass_spread,
                      "on a plant: chassis mass off by U[-s, s], relative (10%, the default) "
                      "or in kg (0.5)");
  command->add_option("--friction-spread", args.friction_spread,
                      "on a plant: tyre friction off by U[-s, s] (default 30%)");
  command->add_option("--servo-time-constant-spread", args.servo_spread,
                      "on a plant: servo time constant off by U[-s, s] (default 20%; or in s)");
  command->add_option("--torque-limit-spread", args.torque_spread,
                      "on a plant: torque limit off by U[-s, s] (default 10%; or in N m)");
  return command;
}

int RunRobustnessCommand(const RobustnessArgs& args) {
  toolbox::RobustnessOptions options = args.options;
  const bool spreads_given = !args.chassis_mass_spread.empty() || !args.friction_spread.empty() ||
                             !args.servo_spread.empty() || !args.torque_spread.empty();
  if (args.plant.empty() && spreads_given) {
    throw toolbox::ConfigError("--chassis-mass-spread, --friction-spread, "
                               "--servo-time-constant-spread, --torque-limit-spread: need "
                               "--plant (the model has no such parameters)");
  }
  if (!args.plant.empty()) {
    if (args.samples_option->count() == 0) options.samples = kPlantDefaultSamples;
    // A user's robot file is the robot: perturbed only where asked (and then refused).
    if (std::filesystem::path(args.plant).extension() == ".xml") {
      options.plant = toolbox::PlantSpreads::None();
      if (args.axle_option->count() == 0) options.axle_length_error = 0;
      if (args.radius_option->count() == 0) options.wheel_radius_error = 0;
    }
    const auto spread = [](const char* option, const std::string& text, toolbox::Spread* s) {
      if (!text.empty()) *s = toolbox::ParseSpread(option, text);
    };
    spread("--chassis-mass-spread", args.chassis_mass_spread, &options.plant.chassis_mass);
    spread("--friction-spread", args.friction_spread, &options.plant.tyre_friction);
    spread("--servo-time-constant-spread", args.servo_spread, &options.plant.servo_time_constant);
    spread("--torque-limit-spread", args.torque_spread, &options.plant.torque_limit);
  }
  options.Validate();
  const toolbox::ControllerRecord record = toolbox::ReadControllerRecord(args.controller);
  const std::vector<double> weights = toolbox::LoadWeightsFile(args.controller);
  std::vector<toolbox::CaseConfig> cases;
  if (args.suite.empty()) {
    for (const toolbox::WeightedCase& c : record.cases) cases.push_back(c.config);
  } else {
    cases = toolbox::SuiteCasesForController(toolbox::LoadSuiteConfig(args.suite), args.suite,
                                             record, args.controller);
  }
  options.ValidateFor(cases.size());
  std::string output = args.output;
  if (output.empty()) {
    const std::string stem = std::filesystem::path(args.controller).parent_path().filename();
    output = "out/robustness-" + (stem.empty() ? std::string("controller") : stem);
  }
  toolbox::CheckRobustnessFolder(output, args.force);
  // Every path's plant is built before the first run: a bad plant is bad input (exit 2).
  const std::unique_ptr<toolbox::RobustnessPlant> plant =
      args.plant.empty() ? nullptr : MakeRobustnessPlant(args.plant, cases, options.plant);
  toolbox::RobustnessOutputOptions write;
  write.force = args.force;
  write.figures = !args.no_figures;
  write.controller_file = args.controller;
  std::vector<std::string> names;
  for (const toolbox::CaseConfig& c : cases) names.push_back(c.name);
  toolbox::RobustnessFolderWriter folder(output, write, names);
  toolbox::RobustnessRunOptions run;
  run.progress = args.quiet ? nullptr : &std::cerr;
  run.runs = &folder.runs();
  run.plant = plant.get();
  run.stop_flag = &InstallStopHandlers();
  toolbox::RobustnessResult result;
  try {
    result = toolbox::EvaluateRobustness(cases, weights, options, run);
  } catch (const toolbox::RobustnessInterrupted&) {
    std::cerr << "kinetune: interrupted; nothing was written\n";
    return 130;  // 128 + SIGINT; the writer removes its temporary folder
  }
  std::string written;
  for (const std::string& w : folder.Finish(result, &written)) {
    std::cerr << "kinetune: warning: " << w << "\n";
  }
  std::cout << "robustness of " << args.controller
            << (plant ? " on plant " + plant->Name() : std::string()) << ": "
            << result.overall.runs << " runs on " << result.paths.size() << " paths in "
            << result.wall_time_s << " s: median J " << result.overall.median_J
            << ", 95th percentile " << result.overall.p95_J << ", worst "
            << result.overall.worst_J << ", diverged " << 100 * result.overall.diverged_fraction
            << " %, left the tube " << 100 * result.overall.left_tube_fraction << " %\n"
            << "wrote " << written << "/robustness.md\n";
  return 0;
}

}  // namespace kinetune::cli

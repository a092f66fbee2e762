#include "robustness_command.h"

#include <filesystem>
#include <iostream>

#include "kinetune/toolbox/design/controller_record.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/weights_io.h"
#include "kinetune/toolbox/robustness/robustness_evaluation.h"
#include "kinetune/toolbox/robustness/robustness_output.h"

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
  command->add_option("--samples", o.samples, "Monte Carlo samples per path (default 100)");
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
  command->add_option("--axle-error", o.axle_length_error,
                      "real axle length off nominal by up to this fraction (default 0.05)");
  command->add_option("--wheel-radius-error", o.wheel_radius_error,
                      "each real wheel radius off nominal by up to this fraction (default 0.05)");
  command->add_option("--pose-noise-position", o.pose_noise_position_m,
                      "sigma of the measured x and y, m (default 0.01)");
  command->add_option("--pose-noise-heading", o.pose_noise_heading_rad,
                      "sigma of the measured heading, rad (default 0.01)");
  command->add_option("--wheel-noise", o.wheel_speed_noise_mps,
                      "sigma of each wheel's speed, m/s (default 0.01)");
  command->add_option("--tube", o.tube_radius_m,
                      "tube radius around the path, m (default 0.3)");
  return command;
}

int RunRobustnessCommand(const RobustnessArgs& args) {
  args.options.Validate();
  const toolbox::ControllerRecord record = toolbox::ReadControllerRecord(args.controller);
  const std::vector<double> weights = toolbox::LoadWeightsFile(args.controller);
  std::vector<toolbox::CaseConfig> cases;
  if (args.suite.empty()) {
    for (const toolbox::WeightedCase& c : record.cases) cases.push_back(c.config);
  } else {
    cases = toolbox::SuiteCasesForController(toolbox::LoadSuiteConfig(args.suite), args.suite,
                                             record, args.controller);
  }
  std::string output = args.output;
  if (output.empty()) {
    const std::string stem = std::filesystem::path(args.controller).parent_path().filename();
    output = "out/robustness-" + (stem.empty() ? std::string("controller") : stem);
  }
  toolbox::CheckRobustnessFolder(output, args.force);
  const toolbox::RobustnessResult result =
      toolbox::EvaluateRobustness(cases, weights, args.options, args.quiet ? nullptr : &std::cerr);
  toolbox::RobustnessOutputOptions write;
  write.force = args.force;
  write.figures = !args.no_figures;
  write.controller_file = args.controller;
  std::string written;
  for (const std::string& w : toolbox::WriteRobustnessOutput(result, output, write, &written)) {
    std::cerr << "kinetune: warning: " << w << "\n";
  }
  std::cout << "robustness of " << args.controller << ": " << result.overall.runs
            << " runs on " << result.paths.size() << " paths in " << result.wall_time_s
            << " s: median J " << result.overall.median_J << ", 95th percentile "
            << result.overall.p95_J << ", worst " << result.overall.worst_J << ", diverged "
            << 100 * result.overall.diverged_fraction << " %, left the tube "
            << 100 * result.overall.left_tube_fraction << " %\n"
            << "wrote " << written << "/robustness.md\n";
  return 0;
}

}  // namespace kinetune::cli

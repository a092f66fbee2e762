#pragma once
// `kinetune robustness CONTROLLER.json [--suite SUITE] [--samples N] [--seed S] [--jobs T]
// [--output DIR] [--force] [--plant PLANT] [perturbation sizes...]`: Monte Carlo robustness of
// a designed controller on the cases it records, or on a suite's generated cases, on their
// model or on a physics plant (with the plant's own perturbations beside the robot's).

#include <string>

#include <CLI/CLI.hpp>

#include "kinetune/toolbox/robustness/robustness_options.h"

namespace kinetune::cli {

struct RobustnessArgs {
  std::string controller;  ///< controller.json written by `kinetune design`
  std::string suite;       ///< empty: the controller's recorded cases
  std::string output;      ///< default out/robustness-<controller's design name>
  bool force = false;
  bool quiet = false;
  bool no_figures = false;
  std::string plant;  ///< --plant: mujoco, mujoco-stiff, PLANT.json, ROBOT.xml; empty: model
  /// The plant's spreads as given ("10%" or "0.5"); empty: the default (none for an MJCF file)
  std::string chassis_mass_spread, friction_spread, servo_spread, torque_spread;
  /// Which options were given (an MJCF file's robot is not perturbed unless asked)
  CLI::Option* samples_option = nullptr;
  CLI::Option* axle_option = nullptr;
  CLI::Option* radius_option = nullptr;
  toolbox::RobustnessOptions options;
};

/// Samples per path on a plant unless --samples says otherwise (a plant run costs ~0.4 s).
inline constexpr int kPlantDefaultSamples = 20;

CLI::App* AddRobustnessCommand(CLI::App& app, RobustnessArgs& args);

/// Exit status 0, or 130 when interrupted (SIGINT, SIGTERM: nothing is written); throws
/// toolbox::ConfigError for bad input.
int RunRobustnessCommand(const RobustnessArgs& args);

}  // namespace kinetune::cli

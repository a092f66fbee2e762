#pragma once
// `kinetune robustness CONTROLLER.json [--suite SUITE] [--samples N] [--seed S] [--jobs T]
// [--output DIR] [--force] [perturbation sizes...]`: Monte Carlo robustness of a designed
// controller on the cases it records, or on a suite's generated cases.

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
  toolbox::RobustnessOptions options;
};

CLI::App* AddRobustnessCommand(CLI::App& app, RobustnessArgs& args);

/// Exit status 0; throws toolbox::ConfigError for bad input.
int RunRobustnessCommand(const RobustnessArgs& args);

}  // namespace kinetune::cli

// The open-loop lower bound: J minimised over the wheel-speed sequence itself for each
// case, with a multi-start gradient solver, beside the paper's targets. No controller started
// from the same pose can score lower (toolbox/open_loop_bound.h).
//
//   build/validation/bound/bound [--case NAME_OR_JSON]... [--integrator euler|exact_zoh]...
//       [--solver ceres|ipopt] [--starts 8] [--seed 1] [--max-iterations 500]
//       [--wheel-bound 5] [--threads 0] [--out validation/results]
// Writes open-loop-bound.md (the table) and open-loop-bound-wheels.csv (the best sequences).

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/problem/open_loop_bound.h"
#include "program.h"

using kinetune::validation::Format;

namespace {

// Paper, section 5 of the preset: J after 100 CFA + 100 ABC iterations (Euler, preset reading).
const std::map<std::string, double> kPaperTargets = {{"paper-circle", 0.0063},
                                                     {"paper-lemniscate", 0.0066}};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Open-loop lower bound of J: the wheel-speed sequence optimised directly"};
  std::vector<std::string> cases = {"paper-circle", "paper-lemniscate"};
  std::vector<std::string> integrators = {"euler", "exact_zoh"};
  kinetune::toolbox::OpenLoopBoundOptions options;
  std::string out_dir = kinetune::validation::DefaultResultsDir();
  app.add_option("--case", cases, "preset name or case JSON (repeatable)");
  app.add_option("--integrator", integrators, "euler or exact_zoh (repeatable)");
  app.add_option("--solver", options.solver, "ceres or ipopt")->capture_default_str();
  app.add_option("--starts", options.starts, "multi-start runs")->capture_default_str();
  app.add_option("--start-scale", options.start_scale,
                 "sampled starts in [-scale b, scale b]")->capture_default_str();
  app.add_option("--seed", options.seed, "seed of the sampled starts")->capture_default_str();
  app.add_option("--max-iterations", options.max_iterations, "per start")->capture_default_str();
  app.add_option("--wheel-bound", options.wheel_speed_bound_mps,
                 "box |VR|, |VL| <= this (m/s) standing for 'unbounded'")->capture_default_str();
  app.add_option("--threads", options.threads, "threads for the starts, 0 = all cores")
      ->capture_default_str();
  app.add_option("--out", out_dir, "folder for the table and the CSV")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::filesystem::create_directories(out_dir);
  std::ofstream table(std::filesystem::path(out_dir) / "open-loop-bound.md");
  std::ofstream wheels(std::filesystem::path(out_dir) / "open-loop-bound-wheels.csv");
  table << "# Open-loop lower bound of J\n\n"
        << "J (eq. 38, preset reading) minimised over the wheel-speed sequence (2N variables) "
           "with `" << options.solver << "`, " << options.starts
        << " starts (the reference's feedforward speeds, then uniform samples of [-"
        << options.start_scale * options.wheel_speed_bound_mps << ", "
        << options.start_scale * options.wheel_speed_bound_mps << "] m/s), seed "
        << options.seed << ", at most " << options.max_iterations
        << " iterations per start, box |VR|, |VL| <= " << options.wheel_speed_bound_mps
        << " m/s. No controller started from the case's initial pose can score below the "
           "bound.\n\nCommand: `";
  for (int i = 0; i < argc; ++i) table << (i ? " " : "") << argv[i];
  table << "`\n\n"
        << "| case | integrator | N | bound J | starts within 1% | median start J | max wheel "
           "speed (m/s) | box active | paper target J | target / bound | wall time (s) |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  wheels << "case,integrator,k,VR,VL\n";
  int failures = 0;
  for (const std::string& name : cases) {
    for (const std::string& integrator : integrators) {
      try {
        kinetune::toolbox::CaseConfig config = kinetune::toolbox::LoadCaseConfig(name);
        config.integrator = integrator;
        const auto t0 = std::chrono::steady_clock::now();
        const kinetune::toolbox::OpenLoopBound b =
            kinetune::toolbox::ComputeOpenLoopBound(config, options);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::vector<double> sorted = b.start_J;
        std::sort(sorted.begin(), sorted.end());
        const double median = sorted.empty() ? NAN : sorted[sorted.size() / 2];
        const auto target = kPaperTargets.find(config.name);
        table << "| " << config.name << " | " << integrator << " | " << config.timing.horizon
              << " | " << Format(b.J) << " | " << b.starts_within_1_percent << " of "
              << b.start_J.size() << " | " << Format(median) << " | "
              << Format(b.max_wheel_speed, "%.3f") << " | " << (b.bound_active ? "yes" : "no")
              << " | "
              << (target != kPaperTargets.end() ? Format(target->second) : std::string("-"))
              << " | "
              << (target != kPaperTargets.end() ? Format(target->second / b.J, "%.2f")
                                                : std::string("-"))
              << " | " << Format(seconds, "%.2f") << " |\n";
        for (int k = 0; k < config.timing.horizon; ++k) {
          wheels << config.name << "," << integrator << "," << k << ","
                 << Format(b.wheels[2 * k], "%.17g") << "," << Format(b.wheels[2 * k + 1], "%.17g")
                 << "\n";
        }
        std::cout << config.name << " / " << integrator << ": bound J = " << Format(b.J) << " ("
                  << b.starts_within_1_percent << " of " << b.start_J.size()
                  << " starts within 1%, max |wheel| " << Format(b.max_wheel_speed, "%.3f")
                  << " m/s, " << Format(seconds, "%.2f") << " s)\n  " << b.summary.message
                  << "\n";
      } catch (const std::exception& e) {
        std::cerr << "bound: " << name << " / " << integrator << ": " << e.what() << "\n";
        ++failures;
      }
    }
  }
  table << "\nbound J: the best over the starts; a start's J is that run's best. The paper's "
           "targets are for its Euler model.\n";
  return failures == 0 ? 0 : 1;
}

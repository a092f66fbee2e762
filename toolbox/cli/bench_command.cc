#include "bench_command.h"

#include <iostream>

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/rollout_speed.h"

namespace kinetune::cli {

CLI::App* AddBenchCommand(CLI::App& app, BenchArgs& args) {
  auto* bench = app.add_subcommand(
      "bench", "time single and batched rollouts of a case on this machine, as JSON");
  bench->add_option("--case", args.case_name, "preset name or case file (default paper-circle)");
  bench->add_option("--batch", args.batch, "batch size to time (repeatable; default 8 16 32)")
      ->check(CLI::Range(1, 4096));
  bench->add_option("--repetitions", args.repetitions,
                    "rounds; every figure is the median over them (default 7)")
      ->check(CLI::Range(1, 1000));
  return bench;
}

int RunBenchCommand(const BenchArgs& args) {
  toolbox::RolloutSpeedOptions options;
  if (!args.batch.empty()) options.batch_sizes = args.batch;
  options.repetitions = args.repetitions;
  std::cout
      << toolbox::MeasureRolloutSpeed(toolbox::LoadCaseConfig(args.case_name), options).dump(2)
      << "\n";
  return 0;
}

}  // namespace kinetune::cli

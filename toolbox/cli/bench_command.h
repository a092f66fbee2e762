#pragma once
// `kinetune bench [--case C] [--batch N]... [--repetitions R]`: how fast this machine rolls out
// the case's controller, single and batched (toolbox/problem/rollout_speed.h), as one JSON
// object: {"case": ..., "single": {"ns_per_step": ...}, "batch": [{"size": N,
// "ns_per_step_per_candidate": ..., "speedup": ...}, ...], "isa": "avx512" | "avx2" | ...}.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace kinetune::cli {

struct BenchArgs {
  std::string case_name = "paper-circle";  ///< preset or case file
  std::vector<int> batch;                  ///< empty: 8, 16 and 32
  int repetitions = 7;
};

CLI::App* AddBenchCommand(CLI::App& app, BenchArgs& args);

/// Prints the JSON on stdout; exit status 0. Throws toolbox::ConfigError for a bad case.
int RunBenchCommand(const BenchArgs& args);

}  // namespace kinetune::cli

#pragma once
// The command-line options every seed-grid study program shares, so that they read and
// default alike: --seeds N (seeds 1..N), --threads T (runs in parallel; results do not depend
// on T), --out-dir DIR (default: the source tree's validation/results).

#include <CLI/CLI.hpp>

#include <string>

#include "study.h"

namespace kinetune::validation {

struct StudyCommandLine {
  int seeds = 15;
  int threads = 2;
  std::string out_dir = DefaultResultsDir();
};

/// Adds the shared options to `app`; `outputs` names the files the program writes (for --help).
inline void AddStudyOptions(CLI::App& app, StudyCommandLine& cli, const std::string& outputs) {
  app.add_option("--seeds", cli.seeds, "seeds 1..N");
  app.add_option("--threads", cli.threads, "worker threads (runs in parallel)");
  app.add_option("--out-dir", cli.out_dir, "where " + outputs + " are written");
}

}  // namespace kinetune::validation

#pragma once
// `kinetune show-suite SUITE [--paths DIR]`: a suite's generated cases as plain case JSON,
// and optionally each case's reference path as a CSV file (t,x,y,theta) with a case file
// that tracks it, so that a suite's paths can be used, inspected or plotted outside kinetune.

#include <string>

namespace kinetune::cli {

struct ShowSuiteArgs {
  std::string suite;      ///< a suite file, or a design file with a "suite"
  std::string paths_dir;  ///< empty: print only
};

/// Prints {"suite": ..., "cases": [...]} on stdout; returns the exit code. Throws ConfigError.
int RunShowSuiteCommand(const ShowSuiteArgs& args);

}  // namespace kinetune::cli

#pragma once
// `kinetune study STUDY` and `kinetune report RESULTS`.

#include <string>

#include <CLI/CLI.hpp>

namespace kinetune::cli {

struct StudyArgs {
  std::string study_file;
  std::string output;  ///< folder of results.jsonl and report/; default out/<study name>
  int jobs = 0;        ///< 0: all cores
  bool force = false;
  bool no_report = false;
  bool quiet = false;
};

struct ReportArgs {
  std::string results_file;
  std::string output;  ///< default: report/ beside the results file
};

CLI::App* AddStudyCommand(CLI::App& app, StudyArgs& args);
CLI::App* AddReportCommand(CLI::App& app, ReportArgs& args);

/// Exit status: 0 done, 130 interrupted (finished runs kept; run again to resume). Throws
/// toolbox::ConfigError for bad input. `argc`/`argv` let an MPI launch initialise MPI.
int RunStudyCommand(const StudyArgs& args, int* argc, char*** argv);
int RunReportCommand(const ReportArgs& args);

}  // namespace kinetune::cli

#pragma once
// What the validation programs share beyond the toolbox's grid engine
// (kinetune/toolbox/study/grid.h, grid_output.h): their command-line options, the results
// folder of the source tree, the paper problems, "key=value" solver options, and the Markdown
// tables and number format of their results files.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "kinetune/solvers/option_table.h"
#include "kinetune/toolbox/study/grid.h"

namespace kinetune::validation {

/// The default results folder: the source tree's validation/results.
std::string DefaultResultsDir();

/// The options every seed-grid program shares, so that they read and default alike:
/// --seeds N (seeds 1..N), --threads T (runs in parallel; results do not depend on T),
/// --out-dir DIR (default: DefaultResultsDir()).
struct StudyCommandLine {
  int seeds = 15;
  int threads = 2;
  std::string out_dir = DefaultResultsDir();
};

/// Adds the shared options to `app`; `outputs` names the files the program writes (for --help).
void AddStudyOptions(CLI::App& app, StudyCommandLine& cli, const std::string& outputs);

/// Every variant of `grid` on every problem for seeds 1..cli.seeds (toolbox::GridRuns), on
/// cli.threads threads, with a progress line per run on stderr unless `quiet`.
std::vector<toolbox::GridRecord> RunOverSeeds(const toolbox::Grid& grid,
                                              const StudyCommandLine& cli, bool quiet = false);

/// The paper problems: the TrackingProblems of the "paper-circle" and "paper-lemniscate" presets.
std::vector<toolbox::NamedProblem> PaperCases();

/// "key=value" -> OptionMap entry: true/false are booleans, numbers are numbers, anything
/// else a string. Throws std::invalid_argument for a missing '='.
void ParseAssignment(const std::string& assignment, solvers::OptionMap* map);

/// "0.00312", "1.23e-05": `significant` digits, fixed or scientific as shorter.
std::string Fmt(double v, int significant = 3);

/// `v` by one printf conversion: "%.6g" (default), "%.3f", "%.17g".
std::string Format(double v, const char* conversion = "%.6g");

/// A Markdown table, the first column left-aligned, the others right-aligned.
class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void AddRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  std::string Markdown() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace kinetune::validation

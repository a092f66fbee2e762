#pragma once
// The results files of a grid (grid.h), as the validation programs write them into
// validation/results/: the CSV of every run, the header and the settings section of a Markdown
// results file, and the folder they go to, every file written atomically.

#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "kinetune/toolbox/study/grid.h"

namespace kinetune::toolbox {

/// The CSV of every run, in record order: variant, solver, problem, seed, best_f (17 digits),
/// evaluations, iterations, wall time, termination, stage evaluations and stage bests, the
/// counters. With `header`, first a "# kinetune VERSION" line and the column names (without:
/// rows to append to another grid's CSV).
std::string RunsCsv(const Grid& grid, const std::vector<GridRecord>& records, bool header = true);

/// The settings section of a results file: for each variant, every option of its solver as
/// built (Solver::GetOptions, so that a preset's defaults are spelled out).
std::string SettingsMarkdown(const std::vector<SolverVariant>& variants);

/// The head of a results file: the title, the kinetune version, the command line (argv, the
/// program without its folder), the seeds and the worker threads.
std::string HeaderMarkdown(const std::string& title, std::span<char* const> argv,
                           const std::vector<std::uint64_t>& seeds, int threads);

/// The folder a program writes its results to.
class ResultsFolder {
 public:
  /// Creates the folder if needed and checks that it is writable, before any work is done
  /// (PrepareOutputFolder: ConfigError otherwise). Each written path is reported on `log`
  /// ("wrote PATH"), unless null.
  explicit ResultsFolder(std::string folder, std::ostream* log = nullptr);

  const std::string& folder() const { return folder_; }
  /// folder/name.
  std::string Path(const std::string& name) const;
  /// Writes `content` to folder/name atomically (WriteFileAtomically); returns the path.
  std::string Write(const std::string& name, const std::string& content) const;

 private:
  std::string folder_;
  std::ostream* log_;
};

}  // namespace kinetune::toolbox

#pragma once
// Runs a study on the grid engine (grid.h), appending each finished run to the results file.
// Runs already in the file are skipped, so running a study again resumes it. A study is a grid:
// a solver variant per solver entry (its budget as max_evaluations), a TrackingProblem per
// (case, integrator), and one grid run per study run with the run's own derived seed
// (study_config.h), so a run's record does not depend on the number of jobs or on which runs
// share the machine.

#include <atomic>
#include <memory>
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/study_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "kinetune/toolbox/study/grid.h"
#include "kinetune/toolbox/study/study_results.h"

namespace kinetune::toolbox {

struct StudyRunOptions {
  int jobs = 0;                             ///< worker threads; 0: all cores
  std::ostream* progress = nullptr;         ///< progress lines (stderr in the CLI); null: quiet
  const std::atomic<bool>* stop = nullptr;  ///< set it to stop; runs in flight are dropped
};

struct StudyRunCount {
  int total = 0;    ///< runs in the study
  int skipped = 0;  ///< already in the results file
  int done = 0;     ///< finished and recorded now
  bool interrupted = false;
  /// Under MPI: the runs each rank ran now (index = rank); empty on the thread path.
  std::vector<int> runs_by_rank;
};

/// A study's runs as a grid.
struct StudyGrid {
  /// Variant i is solver entry i (label, name, options, "max_evaluations" = its budget);
  /// problem k is the k-th (case, integrator) of the runs, named "case/integrator".
  Grid grid;
  std::vector<std::shared_ptr<const TrackingProblem>> tracking;  ///< grid.problems, typed
  /// The open-loop bound of each problem (J minimised over the wheel speeds themselves, one
  /// Ceres or Ipopt start from the feedforward speeds, as a design computes it): the lower
  /// reference of the report's profiles. NaN where it cannot be computed (no gradient solver
  /// built, an integrator without derivatives).
  std::vector<double> open_loop_bounds;
  std::vector<GridRun> runs;  ///< runs[i] is the i-th study run given to MakeStudyGrid
};

/// The grid of `runs` (runs of `study`). Throws ConfigError for a case that cannot be built.
StudyGrid MakeStudyGrid(const StudyConfig& study, const std::vector<StudyRun>& runs);

/// The results-file record of a finished run: `record` is the grid record of `run`, `problem`
/// its TrackingProblem (for J and the side metrics of the best controller), `open_loop_bound`
/// its problem's (recorded when finite).
nlohmann::json StudyRecord(const StudyConfig& study, const StudyRun& run, const GridRecord& record,
                           const TrackingProblem& problem, double open_loop_bound);

/// Runs every run not yet in `results`. Throws ConfigError for a solver entry the registry
/// refuses, before any run.
StudyRunCount RunStudy(const StudyConfig& study, StudyResultsFile& results,
                       const StudyRunOptions& options = {});

/// An OptionMap as a JSON object (booleans, numbers, strings).
nlohmann::json OptionMapJson(const solvers::OptionMap& options);

}  // namespace kinetune::toolbox

#pragma once
// Runs a study's runs on a pool of threads, appending each finished run to the results file.
// Runs already in the file are skipped, so running a study again resumes it. Every run is a
// design (RunDesign) with its own derived seed and serial population evaluation, so a run's
// record does not depend on the number of jobs or on which runs share the machine.

#include <atomic>
#include <ostream>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/design.h"
#include "kinetune/toolbox/study_config.h"
#include "kinetune/toolbox/study_results.h"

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
};

/// The design one run of the study performs.
DesignConfig RunDesignConfig(const StudyConfig& study, const StudyRun& run);

/// The results-file record of a finished run.
nlohmann::json RunRecord(const StudyConfig& study, const StudyRun& run, const DesignResult& result);

/// Runs every run not yet in `results`. Throws ConfigError for a run whose design is invalid.
StudyRunCount RunStudy(const StudyConfig& study, StudyResultsFile& results,
                       const StudyRunOptions& options = {});

/// An OptionMap as a JSON object (booleans, numbers, strings).
nlohmann::json OptionMapJson(const solvers::OptionMap& options);

}  // namespace kinetune::toolbox

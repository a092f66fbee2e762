#pragma once
// The output folder of a design, written atomically: it is built in a temporary sibling
// folder and renamed into place only when complete, so a reader (or a crash) never sees a
// half-written design. An existing folder is never silently overwritten: it is replaced only
// with `force`, only when it looks like a design folder (or is empty), and only after the new
// one is complete (the two are swapped in one rename where the system allows it).
//
//   controller.json   weights (flat, preset layout), J, side metrics, full case config(s),
//                     solver name and options, seed, evaluations, termination, wall time,
//                     kinetune version: enough to re-simulate the controller anywhere
//   timeseries.csv    the rollout of the designed controller (toolbox::ToCsv)
//   history.csv       best-so-far J vs evaluations, every iteration
//   report.md         J and side metrics beside the paper's values, settings, figures
//   *.png, figures.gp the figures and the gnuplot script that drew them

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/design/design.h"

namespace kinetune::toolbox {

/// The paper's reported J for a case that is exactly one of the paper's presets
/// (0.0063 for paper-circle, 0.0066 for paper-lemniscate, eq. 38 after 100 CFA + 100 ABC
/// iterations); 0 when the case is not (or no longer) the paper's.
double PaperJ(const CaseConfig& config);

/// J and the side metrics of one rollout as JSON (non-finite values as null).
nlohmann::json MetricsJson(const TrackingMetrics& metrics);
/// The controller file: see the header comment. Non-finite numbers are written as null.
nlohmann::json ControllerJson(const DesignResult& result);
/// iteration,stage,evaluations,best_f,elapsed_s; iteration 0 is the initial population.
std::string HistoryCsv(const DesignResult& result);
/// The Markdown report; `figures` / `figure_titles` are embedded, `warnings` listed.
std::string ReportMarkdown(const DesignResult& result, const std::vector<std::string>& figures,
                           const std::vector<std::string>& figure_titles,
                           const std::vector<std::string>& warnings);

struct DesignOutputOptions {
  bool force = false;     ///< replace an existing design folder
  bool figures = true;    ///< run gnuplot
  std::string gnuplot = "gnuplot";
};

struct DesignOutputSummary {
  std::string folder;
  std::vector<std::string> files;     ///< names inside the folder
  std::vector<std::string> warnings;  ///< e.g. figures skipped
};

/// Checks, before a design runs, that `folder` can be written: ConfigError when it exists
/// and `force` is false, when it exists but is not a design folder (no controller.json) and
/// not empty, or when its parent cannot be created. Creates the parent folders.
void CheckOutputFolder(const std::string& folder, bool force);

/// Writes the folder. Throws ConfigError (exists, see CheckOutputFolder) or
/// std::runtime_error (disk); no temporary folder is left behind either way.
/// `result` must be Ok().
DesignOutputSummary WriteDesignOutput(const DesignResult& result, const std::string& folder,
                                      const DesignOutputOptions& options = {});

}  // namespace kinetune::toolbox

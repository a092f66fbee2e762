#pragma once
// The folder of a robustness evaluation: robustness.json (options, seed, samples, version,
// the plant when there is one, the cases' configs, per-path and overall statistics),
// robustness.md, runs.csv (every run, written as the runs finish) and the ECDF and box plots
// of J (PNG and SVG, by gnuplot; robustness.gp stays to restyle them). Written through a
// StagedFolder: complete or not at all.

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/robustness/robustness_evaluation.h"

namespace kinetune::toolbox {

struct RobustnessOutputOptions {
  bool force = false;    ///< replace an existing robustness folder
  bool figures = true;   ///< run gnuplot
  std::string controller_file;  ///< recorded in the JSON and the report
};

/// ConfigError (before any work) when `folder` exists and cannot be replaced.
void CheckRobustnessFolder(const std::string& folder, bool force);

nlohmann::json RobustnessJson(const RobustnessResult& result, const std::string& controller_file);
std::string RobustnessMarkdown(const RobustnessResult& result, const std::string& controller_file,
                               const std::vector<std::string>& figures);

/// At most this many points per path in the figures' data (evenly spaced order statistics of
/// its J beyond it): the figures of a million runs stay small.
inline constexpr std::size_t kMaxPlotPoints = 5000;

/// The robustness folder while its evaluation runs: its temporary folder (StagedFolder) is
/// made first, runs.csv streams into it through runs() as the runs finish, and Finish writes
/// the rest and renames it into place. Destroyed without Finish (an error, an interrupt), it
/// removes itself: the folder is complete or absent.
class RobustnessFolderWriter {
 public:
  /// `path_names`: the cases' names, for runs.csv. ConfigError as CheckRobustnessFolder.
  RobustnessFolderWriter(const std::string& folder, const RobustnessOutputOptions& options,
                         std::vector<std::string> path_names);
  ~RobustnessFolderWriter();
  RobustnessFolderWriter(const RobustnessFolderWriter&) = delete;
  RobustnessFolderWriter& operator=(const RobustnessFolderWriter&) = delete;

  RunSink& runs();
  /// Writes the figures, robustness.json and robustness.md and commits the folder; returns
  /// warnings (e.g. gnuplot missing). The final path in `*written`.
  std::vector<std::string> Finish(const RobustnessResult& result, std::string* written = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kinetune::toolbox

#pragma once
// The folder of a robustness evaluation: robustness.json (options, seed, samples, version,
// the cases' configs, per-path and overall statistics), robustness.md, runs.csv (every run)
// and the ECDF and box plots of J (PNG and SVG, by gnuplot; robustness.gp stays to restyle
// them). Written through a StagedFolder: complete or not at all.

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

/// Writes the folder; returns warnings (e.g. gnuplot missing). The final path in `*written`.
std::vector<std::string> WriteRobustnessOutput(const RobustnessResult& result,
                                               const std::string& folder,
                                               const RobustnessOutputOptions& options,
                                               std::string* written = nullptr);

}  // namespace kinetune::toolbox

#pragma once
// What `kinetune export` exports: one controller (the robot, control period and controller
// structure of its case, and its parameters) and where it came from, for the exported code's
// comment block.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kinetune/toolbox/config/case_config.h"

namespace kinetune::toolbox {

struct ExportSource {
  CaseConfig config;               ///< the case the controller runs in (the first, if several)
  std::vector<std::string> cases;  ///< the names of every case it was designed for
  std::vector<double> parameters;  ///< finite, as many as the controller needs
  std::string file;                ///< the controller.json or weights file read
  nlohmann::json record;           ///< the controller.json; null when the case was given

  /// Lines saying where the controller came from: the file, design, case(s), solver, seed,
  /// evaluations, J and the kinetune version that designed it ("not recorded" when absent).
  std::vector<std::string> Provenance() const;
};

/// Reads a controller.json written by `kinetune design` (its recorded case), or any weights
/// file with `case_name` (a preset or a case file; it also overrides a controller.json's own).
/// ConfigError naming the file and field: unreadable or invalid files, a weighted design whose
/// cases differ in robot, control period or controller, a parameter count that does not fit
/// the controller, non-finite parameters.
ExportSource LoadExportSource(const std::string& file, const std::string& case_name = "");

}  // namespace kinetune::toolbox

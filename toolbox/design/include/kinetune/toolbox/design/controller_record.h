#pragma once
// Reading back a controller file (`kinetune design`'s controller.json, see ControllerJson): the
// case or cases it records, to re-run or export the controller without being told its case
// again, and the whole record (solver, seed, J, version) for whoever reports where a
// controller came from. Its weights are read by LoadWeightsFile.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/config/suite_config.h"

namespace kinetune::toolbox {

struct ControllerRecord {
  std::vector<WeightedCase> cases;  ///< "case" (one, weight 1) or "cases" (a weighted design)
  nlohmann::json json;              ///< the whole file
};

/// Reads `file`. ConfigError when it cannot be read, is not valid JSON, or is not a
/// controller JSON recording its case ("--case is required: ..."), or when a recorded case is
/// invalid (naming the file and the case).
ControllerRecord ReadControllerRecord(const std::string& file);

/// The cases of `suite` (read from `suite_file`), to run the controller recorded in
/// `controller_file` on: ConfigError unless every case carries the controller structure the
/// record was designed with.
std::vector<CaseConfig> SuiteCasesForController(const SuiteConfig& suite,
                                                const std::string& suite_file,
                                                const ControllerRecord& record,
                                                const std::string& controller_file);

}  // namespace kinetune::toolbox

#pragma once
// Fuzzes LoadCaseConfig (the JSON case files users write by hand). Promise under test: any
// input is either a CaseConfig or a ConfigError (exit 2 in the CLI) -- never another exception,
// a crash or undefined behaviour -- and an accepted case survives its documented exact round
// trip through ToJson.

#include <exception>

#include "fuzz_contract.h"
#include "kinetune/toolbox/config/case_config.h"

namespace kinetune::fuzz {

/// Throws ContractViolation when the input breaks a promise; returns otherwise.
inline void CheckCaseConfigInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteInput(data, size, ".case.json");
  toolbox::CaseConfig config;
  try {
    config = toolbox::LoadCaseConfig(path);
  } catch (const toolbox::ConfigError&) {
    return;
  } catch (const std::exception& e) {
    Violation(std::string("LoadCaseConfig threw a non-ConfigError: ") + e.what());
  }
  const nlohmann::json once = config.ToJson();
  nlohmann::json twice;
  try {
    twice = toolbox::ParseCaseConfig(once, "round trip").ToJson();
  } catch (const std::exception& e) {
    Violation(std::string("an accepted case is refused after ToJson: ") + e.what());
  }
  if (once != twice) Violation("ToJson round trip differs: " + once.dump());
}

}  // namespace kinetune::fuzz

#pragma once
// Fuzzes LoadDesignConfig (design files: cases, solver name and options, seed, budget).
// Promise under test: a DesignConfig or a ConfigError, nothing else, and an accepted design
// reads back from its own ToJson to the same JSON.

#include <exception>

#include "fuzz_contract.h"
#include "kinetune/toolbox/config/design_config.h"

namespace kinetune::fuzz {

/// Throws ContractViolation when the input breaks a promise; returns otherwise.
inline void CheckDesignConfigInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteInput(data, size, ".design.json");
  toolbox::DesignConfig config;
  try {
    config = toolbox::LoadDesignConfig(path);
  } catch (const toolbox::ConfigError&) {
    return;
  } catch (const std::exception& e) {
    Violation(std::string("LoadDesignConfig threw a non-ConfigError: ") + e.what());
  }
  const nlohmann::json once = config.ToJson();
  nlohmann::json twice;
  try {
    twice = toolbox::ParseDesignConfig(once, "round trip").ToJson();
  } catch (const std::exception& e) {
    Violation(std::string("an accepted design is refused after ToJson: ") + e.what());
  }
  if (once != twice) Violation("ToJson round trip differs: " + once.dump());
}

}  // namespace kinetune::fuzz

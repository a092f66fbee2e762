#pragma once
// Fuzzes LoadStudyConfig (study files: cases x integrators x solvers x seeds). Promise under
// test: a StudyConfig or a ConfigError, nothing else; an accepted study enumerates exactly
// cases x integrators x solvers x seeds runs with distinct keys and seeds below 2^53 (so that
// a seed survives the JSON results file).

#include <exception>
#include <set>

#include "fuzz_contract.h"
#include "kinetune/toolbox/config/study_config.h"

namespace kinetune::fuzz {

/// Throws ContractViolation when the input breaks a promise; returns otherwise.
inline void CheckStudyConfigInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteInput(data, size, ".study.json");
  toolbox::StudyConfig study;
  try {
    study = toolbox::LoadStudyConfig(path);
  } catch (const toolbox::ConfigError&) {
    return;
  } catch (const std::exception& e) {
    Violation(std::string("LoadStudyConfig threw a non-ConfigError: ") + e.what());
  }
  // Keeps one input's work bounded: 100000 seeds is legal but not worth enumerating here.
  if (study.seeds > 1000) return;
  const auto runs = toolbox::EnumerateRuns(study);
  std::size_t expected = 0;
  for (const auto& c : study.cases) {
    (void)c;
    expected += (study.integrators.empty() ? 1 : study.integrators.size()) *
                study.solvers.size() * static_cast<std::size_t>(study.seeds);
  }
  if (runs.size() != expected) Violation("EnumerateRuns gives the wrong run count");
  std::set<std::string> keys;
  for (const auto& run : runs) {
    if (!keys.insert(run.key).second) Violation("two runs share the key " + run.key);
    if (run.seed >= (std::uint64_t{1} << 53)) Violation("a run seed is >= 2^53");
  }
}

}  // namespace kinetune::fuzz

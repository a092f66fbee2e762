#pragma once
// "cfa_abc_then_<local>": the paper's CFA-ABC, then a local solver from its best point (a
// PolishSolver), as the gradient adapters register it ("cfa_abc_then_ceres",
// "cfa_abc_then_ipopt"). Options: "preset" picks CFA-ABC's, "cfa_abc.<option>" and
// "<local>.<option>" go to the stages, the rest (first_share, ...) to the composite.

#include <memory>
#include <string>
#include <vector>

#include "kinetune/solvers/cfa_abc.h"
#include "kinetune/solvers/composite.h"
#include "kinetune/solvers/registry_helpers.h"

namespace kinetune::solvers {

/// The hybrid of CFA-ABC and `Local` (a Solver built from `LocalOptions`); null with a message
/// in `error` for a bad option. `options_struct` names LocalOptions in messages.
template <class LocalOptions, class Local>
std::unique_ptr<Solver> MakeCfaAbcThen(const std::string& local_name, const char* options_struct,
                                       const OptionMap& options, std::string* error) {
  using registry_helpers::Configure;
  const std::string name = "cfa_abc_then_" + local_name;
  OptionMap rest = options;
  std::string preset;
  if (!registry_helpers::PresetOf(rest, name, &preset, error)) return nullptr;
  rest.erase("preset");
  const OptionMap first_map = registry_helpers::TakePrefixed(&rest, "cfa_abc");
  const OptionMap second_map = registry_helpers::TakePrefixed(&rest, local_name);
  using registry_helpers::ConfigureStage;
  CfaAbcOptions first = preset == "kinetune" ? CfaAbcOptions::Kinetune() : CfaAbcOptions::Paper();
  if (!ConfigureStage(&first, "CfaAbcOptions", first_map, error)) return nullptr;
  LocalOptions second;
  if (!ConfigureStage(&second, options_struct, second_map, error)) return nullptr;
  PolishOptions composite;
  if (!Configure(&composite, "PolishOptions", rest, error)) return nullptr;
  // The stages as they will run, under their share of the composite's budget (a stage whose
  // iteration cap a budget lifted is bounded by that share).
  auto solver = std::make_unique<PolishSolver>(
      name, "cfa_abc",
      [first](const StageLimits& limits) {
        CfaAbcOptions o = first;
        ApplyStageLimits(limits, &o);
        return std::make_unique<CfaAbcSolver>(o);
      },
      local_name,
      [second](const StageLimits& limits) {
        LocalOptions o = second;
        ApplyStageLimits(limits, &o);
        return std::make_unique<Local>(o);
      },
      composite);
  std::string why;
  if (!solver->IsValid(&why)) {
    registry_helpers::Fail(error, why);
    return nullptr;
  }
  return solver;
}

/// The iteration caps a budget lifts in the hybrid (BudgetBoundCaps, registry.h): ABC's, the
/// last of the CFA-ABC stage, and the local solver's; CFA's stays the paper's hand-over point.
inline std::vector<std::string> CfaAbcThenBudgetCaps(const std::string& local_name) {
  return {"cfa_abc.abc.max_iterations", local_name + ".max_iterations"};
}

/// The hybrid's option docs. Safe before main(): CfaAbcOptions' table (which reads globals of
/// another translation unit, maybe not yet initialised) is only referred to, not read.
template <class LocalOptions>
std::vector<OptionDoc> CfaAbcThenDocs(const std::string& local_name) {
  std::vector<OptionDoc> docs = registry_helpers::Docs(PolishOptions{});
  docs.push_back(OptionDoc{"cfa_abc.<option>",
                           "any option of cfa_abc (SolverOptionDocs(\"cfa_abc\")), for the first "
                           "stage; \"preset\" picks its preset",
                           std::string("the paper preset")});
  for (auto& d : registry_helpers::Docs(LocalOptions{}, local_name + ".")) docs.push_back(d);
  return docs;
}

}  // namespace kinetune::solvers

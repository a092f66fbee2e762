#pragma once
// Helpers for solvers registered from outside the core library (RegisterSolver): reading an
// OptionMap into an Options struct with its table, nested "stage.key" options of composites,
// option docs.

#include <string>
#include <vector>

#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/registry.h"

namespace kinetune::solvers::registry_helpers {

inline bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

/// Removes the "prefix.key" entries from `map` and returns them as "key".
inline OptionMap TakePrefixed(OptionMap* map, const std::string& prefix) {
  OptionMap out;
  for (auto it = map->begin(); it != map->end();) {
    if (it->first.rfind(prefix + ".", 0) == 0) {
      out[it->first.substr(prefix.size() + 1)] = it->second;
      it = map->erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

/// The "preset" entry ("paper" by default, or "kinetune"); false with a message otherwise.
inline bool PresetOf(const OptionMap& map, const std::string& solver, std::string* preset,
                     std::string* error) {
  *preset = "paper";
  if (auto it = map.find("preset"); it != map.end()) {
    const std::string* s = std::get_if<std::string>(&it->second);
    if (s == nullptr || (*s != "paper" && *s != "kinetune")) {
      return Fail(error, "solver '" + solver + "': preset " + FormatOptionValue(it->second) +
                             "; valid presets: kinetune, paper");
    }
    *preset = *s;
  }
  return true;
}

/// Sets the map's fields (except "preset") on `options` and validates them.
template <class O>
bool Configure(O* options, const char* struct_name, OptionMap map, std::string* error) {
  map.erase("preset");
  std::string why;
  if (!SetOptionFields(options, O::Table(), struct_name, map, &why)) return Fail(error, why);
  if (!options->IsValid(&why)) return Fail(error, why);
  return true;
}

/// Sets the map's fields (except "preset") and checks each field's rule, but not the options
/// as a whole: for a stage whose budget its composite gives it (the composite's IsValid then
/// checks the stage as it will run).
template <class O>
bool ConfigureStage(O* options, const char* struct_name, OptionMap map, std::string* error) {
  map.erase("preset");
  std::string why;
  if (!SetOptionFields(options, O::Table(), struct_name, map, &why)) return Fail(error, why);
  if (!CheckOptionFields(*options, O::Table(), struct_name, &why)) return Fail(error, why);
  return true;
}

template <class O>
std::vector<OptionDoc> Docs(const O& defaults, const std::string& prefix = "") {
  std::vector<OptionDoc> docs;
  for (const auto& field : O::Table()) {
    docs.push_back(OptionDoc{prefix + field.name, field.doc, field.get(defaults)});
  }
  return docs;
}

}  // namespace kinetune::solvers::registry_helpers

#pragma once
// Solvers by name ("firefly", "cfa", "abc", "cfa_abc"), configured from a key/value map.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::solvers {

/// The registered solver names, sorted.
std::vector<std::string> SolverNames();
/// "paper", "kinetune".
std::vector<std::string> PresetNames();

/// Builds a solver. `options` may hold "preset" ("paper" by default, or "kinetune"), applied
/// first, then every other key (see SolverOptionDocs). Returns nullptr and fills *error (if
/// given) for an unknown name (the message lists the valid ones), an unknown preset or key,
/// a value of the wrong type, or a value that fails the options' IsValid.
std::unique_ptr<Solver> MakeSolver(std::string_view name, const OptionMap& options = {},
                                   std::string* error = nullptr);

struct OptionDoc {
  std::string name;
  std::string doc;
  OptionValue default_value;  ///< In the "paper" preset.
};
/// The keys a solver accepts, with documentation (empty for an unknown name).
std::vector<OptionDoc> SolverOptionDocs(std::string_view name);

/// Builds a registered solver from its options (the whole map, "preset" included); returns
/// nullptr and fills *error on bad options.
using SolverFactory =
    std::function<std::unique_ptr<Solver>(const OptionMap& options, std::string* error)>;

/// Adds a solver built outside this library (an optional adapter such as "ceres") to the
/// registry, so that MakeSolver, SolverNames and SolverOptionDocs know it. Thread-safe.
/// Returns false (and changes nothing) when the name is taken.
bool RegisterSolver(const std::string& name, SolverFactory factory,
                    std::vector<OptionDoc> docs = {});

}  // namespace kinetune::solvers

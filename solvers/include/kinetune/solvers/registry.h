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

/// The registered solver names, sorted (the pending plugins loaded first).
std::vector<std::string> SolverNames();
/// True when `name` is a solver; the pending plugins are loaded only if it is not (yet).
bool HasSolver(std::string_view name);

/// A shared library that registers solvers when it is loaded (RegisterSolver from a static
/// initialiser, as the adapters do), loaded on first need: SolverNames(), or a lookup of a
/// name that is not registered (MakeSolver, HasSolver, SolverOptionDocs, BudgetBoundCaps).
/// For adapters whose dependencies are slow to load: libpagmo's static initialisers cost
/// about 60 ms, which every kinetune command paid while the CLI linked pagmo in. Each plugin
/// is tried once; a failure is named by MakeSolver's error for an unknown solver.
void AddSolverPlugin(std::string path);
/// "paper", "kinetune".
std::vector<std::string> PresetNames();

/// Builds a solver. `options` may hold "preset" ("paper" by default, or "kinetune"), applied
/// first, then every other key (see SolverOptionDocs). Returns nullptr and fills *error (if
/// given) for an unknown name (the message lists the valid ones), an unknown preset or key,
/// a value of the wrong type, or a value that fails the options' IsValid.
///
/// A budget binds: when `options` give the run a budget (HasBudget) the solver's default
/// iteration caps (BudgetBoundCaps: the paper's 100 iterations, pagmo's 100 generations,
/// Ceres' 100 and Ipopt's 1000 iterations) are lifted, so that the run ends when the budget is
/// spent or for a reason of its own (converged, target reached). A cap the map sets itself,
/// even to its default value, is kept: an explicit option wins.
std::unique_ptr<Solver> MakeSolver(std::string_view name, const OptionMap& options = {},
                                   std::string* error = nullptr);

/// True when `options` set max_evaluations > 0 or time_limit_s > 0.
bool HasBudget(const OptionMap& options);
/// The iteration-cap keys of `name` that a budget lifts (empty for an unknown name): the
/// solver's own "max_iterations"; for a composite the cap of its last stage only
/// ("abc.max_iterations" of cfa_abc: CFA's 100 iterations stay the paper's hand-over point).
std::vector<std::string> BudgetBoundCaps(std::string_view name);
/// `options` with every BudgetBoundCaps key it does not set set to 0, when HasBudget(options);
/// unchanged otherwise. MakeSolver applies it.
OptionMap LiftDefaultIterationCaps(std::string_view name, OptionMap options);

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
/// Returns false (and changes nothing) when the name is taken. `budget_bound_caps` are its
/// iteration-cap keys a budget lifts (see BudgetBoundCaps).
bool RegisterSolver(const std::string& name, SolverFactory factory,
                    std::vector<OptionDoc> docs = {},
                    std::vector<std::string> budget_bound_caps = {"max_iterations"});

}  // namespace kinetune::solvers

#pragma once
// A controller design as users write it: which case(s) to track, which solver with which
// options, the seed, the evaluation budget and where the results go. Read from JSON strictly
// (unknown keys, wrong types and impossible values are ConfigErrors naming the field path), or
// taken from a built-in preset such as "paper-circle-cfa-abc".
//
//   {
//     "name": "paper-circle",
//     "case": "paper-circle",              // preset name, path of a case file, or an object
//     "solver": {"name": "cfa_abc", "options": {"preset": "paper"}},
//     "seed": 1,                            // optional: the solver preset's seed otherwise
//     "budget": 23000,                      // optional: max objective evaluations
//     "integrator": "exact_zoh",            // optional: overrides every case's integrator
//     "output": "out/paper-circle"          // optional: the CLI's --output wins
//   }
//
// Instead of "case", "cases": [{"case": ..., "weight": 1.0}, ...] designs one controller for
// the weighted mean of several cases' J (TrackingProblem with several cases), and
// "suite": {...} (suite_config.h) designs it for the equal-weight mean over a generated
// training suite. "validation_suite": {...} names cases the design never optimises over,
// evaluated and reported beside the training cases.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/solvers/option_table.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/suite_config.h"
#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

struct WeightedCase {
  CaseConfig config;
  double weight = 1.0;  ///< finite, > 0
};

struct DesignConfig {
  std::string name = "design";
  std::vector<WeightedCase> cases;  ///< at least one; all with the same controller dimension
  std::optional<SuiteConfig> suite;  ///< when set, `cases` are its generated cases
  std::optional<SuiteConfig> validation_suite;
  std::vector<CaseConfig> validation_cases;  ///< validation_suite's cases; never optimised
  std::string solver = "cfa_abc";   ///< a registry name (solvers::SolverNames())
  /// Passed to solvers::MakeSolver; never holds "seed" or "max_evaluations" (see below).
  solvers::OptionMap solver_options;
  std::optional<std::uint64_t> seed;             ///< absent: the solver preset's seed
  std::optional<std::int64_t> max_evaluations;   ///< absent: the solver preset's budget
  std::string integrator;  ///< empty: each case's own (already applied to `cases`)
  std::string output;      ///< empty: none configured
  /// "open_loop_bound": false skips the report's open-loop bounds (an optimisation over every
  /// case's wheel speeds: at 10 Hz about 40 s of CPU for a 60 s path), as --no-bound does.
  bool open_loop_bound = true;

  /// The options given to MakeSolver: solver_options plus seed and max_evaluations.
  solvers::OptionMap SolverOptionMap() const;
  /// The config as JSON, in the form ParseDesignConfig reads (cases written inline).
  nlohmann::json ToJson() const;
};

/// Built-in designs: "paper-circle-cfa-abc", "paper-lemniscate-cfa-abc" (the paper's CFA-ABC
/// at Table 3 settings), "...-cfa-abc-kinetune" (the enhanced preset, same budget) and
/// "general" (general_design.h: the recipe for a controller to put on a robot).
std::vector<std::string> DesignPresetNames();
/// A built-in design; ConfigError listing the valid names otherwise.
DesignConfig PresetDesign(const std::string& name);

/// Reads a design from JSON. `source` names the input in messages; `base_dir` resolves case
/// file paths given relative to the design file. Checks the solver name and options by
/// building the solver once, so that an invalid option is reported before any work. Throws
/// ConfigError.
DesignConfig ParseDesignConfig(const nlohmann::json& json, const std::string& source,
                               const std::string& base_dir = ".");

/// A design preset name or the path of a JSON design file. Throws ConfigError.
DesignConfig LoadDesignConfig(const std::string& name_or_path);

/// Checks the solver name and options of `config` (MakeSolver); ConfigError naming `source`
/// and the "solver" field otherwise. Used again after command-line overrides.
void ValidateDesignSolver(const DesignConfig& config, const std::string& source);

}  // namespace kinetune::toolbox

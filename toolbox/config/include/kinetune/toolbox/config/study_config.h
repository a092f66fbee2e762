#pragma once
// A research study as one file: cases x integrators x solvers x seeds, every run with the same
// evaluation budget unless a solver entry says otherwise. Each run's seed derives from the
// study seed and the run's key, so a run is reproducible alone, in any order, on any machine.
//
//   {
//     "name": "paper-optimisers",
//     "seed": 2016,
//     "seeds": 15,                         // runs per (case, integrator, solver)
//     "budget": 23000,                     // objective evaluations per run (see below)
//     "time_limit_s": 60,                  // optional: wall-clock seconds per run (equal time)
//     "cases": ["paper-circle", "paper-lemniscate"],   // presets, paths, case objects or
//                                          // {"suite": {...}}: one problem over a suite
//     "integrators": ["euler"],            // optional; default: each case's own
//     "solvers": [
//       {"label": "cfa_abc", "name": "cfa_abc", "options": {"preset": "paper"}},
//       {"label": "abc-44k", "name": "abc", "budget": 44000},
//       {"label": "ceres", "name": "ceres", "restarts": "fill_budget"}
//     ],
//     "targets": {"paper-circle": 0.0063}  // optional; success threshold per case
//   }
//
// The budget binds (docs/studies.md): a run ends when its evaluations (or its time_limit_s)
// are spent, unless it stops for a reason of its own that its record states (converged,
// target reached, a stall or iteration rule the entry's options set). Default iteration caps
// are lifted (solvers::LiftDefaultIterationCaps); "restarts": "fill_budget" makes a local
// solver spend what its converged runs leave in restarts from new seeded points. At least one
// of "budget" and "time_limit_s" is required; a time limit makes the runs depend on the
// machine, whose description the results file records.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/solvers/option_table.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/suite_config.h"

namespace kinetune::toolbox {

struct StudySolver {
  std::string label;  ///< unique within the study
  std::string name;   ///< registry name
  solvers::OptionMap options;  ///< "restarts" included when the entry sets it
  std::int64_t budget = 0;     ///< evaluations per run; 0: none (a time limit then)
  double time_limit_s = 0;     ///< wall-clock seconds per run; 0: none
};

struct StudyConfig {
  std::string name;
  std::uint64_t seed = 0;
  int seeds = 1;
  std::vector<CaseConfig> cases;
  /// A "cases" entry {"suite": {...}} is one problem, the mean objective over the suite's
  /// generated cases (as a design over the suite): here by its name, which its entry of `cases`
  /// carries (with the first generated case's integrator).
  std::map<std::string, std::vector<CaseConfig>> suites;
  /// A suite's perturbations (robust design's copies of its cases), by the suite's name.
  std::map<std::string, SuitePerturbations> suite_perturbations;
  std::vector<std::string> integrators;  ///< empty: each case's own
  std::vector<StudySolver> solvers;
  std::map<std::string, double> targets;  ///< by case name; paper cases default to the paper
  nlohmann::json source;                  ///< the file as read, for the results' header

  /// Hash of the study's content (not its formatting): a results file of another study, or
  /// of an edited one, is detected by it.
  std::string Fingerprint() const;
};

/// One run of the cartesian product.
struct StudyRun {
  std::string key;  ///< "<case>/<integrator>/<label>/<seed index>"
  int case_index;
  std::string integrator;
  int solver_index;
  int seed_index;
  std::uint64_t seed;
};

/// Reads a study strictly: unknown keys, wrong types, an unknown solver or option, a duplicated
/// label, a budget or seed count below 1, neither a budget nor a time limit, "restarts" for a
/// solver without restarts give a ConfigError naming the field.
StudyConfig ParseStudyConfig(const nlohmann::json& json, const std::string& source,
                             const std::string& base_dir = ".");
StudyConfig LoadStudyConfig(const std::string& path);

/// Every run, in a fixed order (case, integrator, solver, seed).
std::vector<StudyRun> EnumerateRuns(const StudyConfig& study);

/// The paper's reported J for its cases (0.0063 circle, 0.0066 lemniscate); 0 otherwise.
double PaperTarget(const std::string& case_name);

}  // namespace kinetune::toolbox

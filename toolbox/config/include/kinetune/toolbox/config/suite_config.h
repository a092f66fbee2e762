#pragma once
// A training (or validation) suite: a seeded, reproducible set of tracking cases over
// generated reference paths, written in a config as
//
//   "suite": {
//     "seed": 1,
//     "counts": {"circle": 6, "figure_eight": 4, "weave": 4, "lane_change": 3,
//                "curve": 12, "straight": 1},
//     "speed_mps": [0.03, 0.2],        // reference speed range
//     "max_turn_rate_radps": 1.0,      // |w_ref| bound
//     "max_curvature_1pm": 15.0,       // |w_ref| / v_ref bound (the paper's figure-eight: 14.1)
//     "horizon_s": [60, 90],
//     "offset": {"position_m": 0.5, "heading_rad": 1.0},  // initial pose off the path
//     "case": "paper-circle",          // what every case is otherwise: robot, dt, integrator,
//                                      // controller, objective (preset, file or object)
//     "case_weights": "uniform",       // or "kanayama": see SuiteConfig::case_weights
//     "perturbations": {"samples": 4, "seed": 1, "axle_length_error": 0.05, ...}
//                                      // robust design: see SuitePerturbations
//   }
//
// The same config and seed give the same cases, bit for bit, on every machine (the draws use
// solvers/random.h's portable mappings). Each generated case is a plain CaseConfig:
// `kinetune show-suite` prints them, and a design records them in its controller.json.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/perturbation_sizes.h"

namespace kinetune::toolbox {

struct SuiteRange {
  double lo = 0.0;
  double hi = 0.0;
};

/// Robust design: a design over the suite minimises its mean objective over `samples` perturbed
/// copies of every case, each a real robot drawn within `sizes` (perturbation_sizes.h: start,
/// axle length, wheel radii, pose and wheel-speed noise) as a robustness evaluation draws them
/// (toolbox/problem/case_perturbation.h). The copies of case i are drawn from `seed` and i
/// alone: the same suite and seed give the same real robots on every machine and thread count.
/// The suite's own cases (GenerateSuite, show-suite) stay nominal.
struct SuitePerturbations {
  int samples = 0;  ///< copies per case; 0: the cases as they are (no perturbation)
  std::uint64_t seed = 1;
  PerturbationSizes sizes;

  bool Any() const { return samples > 0; }
  /// {"samples", "seed", the sizes' fields}: the form the "perturbations" field reads.
  nlohmann::json ToJson() const;
};

struct SuiteConfig {
  std::string name = "suite";
  std::uint64_t seed = 1;
  /// Cases per path family; families: circle, figure_eight, weave, lane_change, curve,
  /// straight.
  std::map<std::string, int> counts = {{"circle", 6}, {"figure_eight", 4}, {"weave", 4},
                                       {"lane_change", 3}, {"curve", 12}, {"straight", 1}};
  SuiteRange speed_mps{0.03, 0.2};
  double max_turn_rate_radps = 1.0;
  double max_curvature_1pm = 15.0;
  SuiteRange horizon_s{60.0, 90.0};
  double position_offset_m = 0.5;
  double heading_offset_rad = 1.0;
  CaseConfig base;  ///< robot, timing dt, integrator, controller and objective of every case
  /// How a design weights the suite's cases in its objective: "uniform" (every case 1), or
  /// "kanayama": each case by 1 / J of Kanayama's law tuned on that case alone (normalised to
  /// a mean weight of 1; computed by the design pipeline, design.h), so that the design
  /// minimises its J relative to a per-path-tuned law's rather than being led by the cases
  /// with the largest J.
  std::string case_weights = "uniform";
  SuitePerturbations perturbations;  ///< none unless "perturbations" is given

  /// The config as JSON, in the form ParseSuiteConfig reads (base written inline).
  nlohmann::json ToJson() const;
};

/// The path families a suite can draw from, in generation order.
std::vector<std::string> SuiteFamilies();

/// Reads "suite": {...}. `source` names the input in messages, `path` is the field path
/// ("suite"), `base_dir` resolves a case file named by "case". Throws ConfigError.
SuiteConfig ParseSuiteConfig(const nlohmann::json& json, const std::string& source,
                             const std::string& path, const std::string& base_dir);

/// A suite file: a JSON object that is a suite, or a design whose "suite" it reads. Throws
/// ConfigError.
SuiteConfig LoadSuiteConfig(const std::string& path);

/// The suite's cases, family by family in SuiteFamilies() order, named
/// "<suite name>-<family>-<i>". Deterministic in the config.
std::vector<CaseConfig> GenerateSuite(const SuiteConfig& suite);

/// "suite <name> (<cases> cases)": how a problem over a suite's cases is named in progress lines
/// and reports, rather than by its cases' names one after another.
std::string SuiteLabel(const std::string& suite_name, std::size_t cases);

}  // namespace kinetune::toolbox

#pragma once
// Monte Carlo robustness of a designed controller: every path (case) is run `samples` times
// on a real robot that differs from the design's model (robustness_options.h,
// perturbation_sampler.h), or on a physics plant the caller provides (RobustnessPlant). The
// controller keeps the case's nominal robot (its twist-to-wheel conversion, its limits); the
// kinematics, or the plant, use the sample's. Runs go to threads in blocks, in any order, and
// a block's runs go side by side in SIMD lanes (models/batch_rollout.h, each lane with the bits
// of its run alone), but every run depends on (path, sample index, seed) alone: the numbers
// are the same bits whatever the thread count and the machine's vector width.
//
// Memory is bounded: the runs are handed, in order, to the caller's RunSink as they finish
// (runs.csv is written that way), in chunks of a fixed size; the evaluation itself keeps
// only each run's J (8 bytes) for exact quantiles, and refuses more than
// RobustnessOptions::kMaxRuns runs before it starts.

#include <array>
#include <atomic>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/models/plant.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/robustness/robustness_options.h"
#include "kinetune/toolbox/robustness/robustness_statistics.h"

namespace kinetune::toolbox {

/// What one run's plant is: the real robot's geometry and the unit draws of the plant's own
/// parameters (perturbation_sampler.h's DrawPlantUnits; all 0 for the nominal run).
struct PlantRunDraw {
  double axle_length_m = 0;
  std::array<double, 2> wheel_radius_m{0, 0};  ///< right, left
  std::array<double, 4> units{0, 0, 0, 0};     ///< mass, friction, servo time constant, torque
  bool nominal = true;                         ///< the case's own robot and plant
};

/// The physics plant of a robustness evaluation, as a hook: the robustness room knows no
/// physics engine, the caller (the CLI, which links toolbox/plant) implements it.
class RobustnessPlant {
 public:
  virtual ~RobustnessPlant() = default;
  /// A session of path `path`'s plant as `draw` makes it. Called from every worker thread at
  /// once. ConfigError when the drawn plant is impossible.
  virtual std::unique_ptr<models::PlantSession> NewSession(std::size_t path,
                                                           const PlantRunDraw& draw) const = 0;
  /// The plant's name and config, for robustness.json and the report.
  virtual std::string Name() const = 0;
  virtual nlohmann::json Describe() const = 0;
  /// Whether the plant's parameters can be perturbed (a generated robot, not a user's MJCF).
  virtual bool Perturbable() const = 0;
};

/// Receives every run of an evaluation once, in order (path by path, sample by sample), from
/// the thread that called EvaluateRobustness.
class RunSink {
 public:
  virtual ~RunSink() = default;
  virtual void Add(std::size_t path, int sample, const RunOutcome& run) = 0;
};

/// A sink that keeps every run in memory: for tests and callers who know the size.
class RunCollector final : public RunSink {
 public:
  void Add(std::size_t path, int sample, const RunOutcome& run) override;
  /// runs()[path][sample]
  const std::vector<std::vector<RunOutcome>>& runs() const { return runs_; }

 private:
  std::vector<std::vector<RunOutcome>> runs_;
};

/// EvaluateRobustness stopped by its stop flag (nothing complete to report).
class RobustnessInterrupted : public std::runtime_error {
 public:
  RobustnessInterrupted() : std::runtime_error("robustness evaluation interrupted") {}
};

struct RobustnessRunOptions {
  std::ostream* progress = nullptr;  ///< a line on it at most once a second (null: quiet)
  RunSink* runs = nullptr;           ///< every run, in order (null: none)
  /// Null: the case's model. Otherwise every run (and each path's nominal run) is on it.
  const RobustnessPlant* plant = nullptr;
  /// Set (e.g. by SIGINT): the runs in flight finish, then RobustnessInterrupted is thrown.
  const std::atomic<bool>* stop_flag = nullptr;
};

struct PathRobustness {
  CaseConfig config;
  /// The case itself, unperturbed (as `evaluate` reports it), on the model or the plant.
  double nominal_J = 0;
  /// On a plant: the case's J on its model (as `evaluate` without --plant reports it).
  double model_J = 0;
  RunOutcome nominal;  ///< the unperturbed run's outcome (does it keep the tube?)
  RunStatistics stats;
};

struct RobustnessResult {
  RobustnessOptions options;
  std::vector<PathRobustness> paths;
  RunStatistics overall;  ///< over every run of every path
  /// Every run's J, path by path (samples each), each path's sorted ascending (diverged runs,
  /// +infinity, last): what the figures are drawn from.
  std::vector<double> sorted_J;
  double wall_time_s = 0;
  /// The plant the runs were on: its name and config (Describe()); null on the model.
  nlohmann::json plant;
};

/// Runs the evaluation of `weights` on `cases` (all of the same controller structure).
/// ConfigError for bad options (too many runs included), weights that do not fit a case's
/// controller, or a plant that cannot be perturbed as asked; RobustnessInterrupted.
RobustnessResult EvaluateRobustness(const std::vector<CaseConfig>& cases,
                                    const std::vector<double>& weights,
                                    const RobustnessOptions& options,
                                    const RobustnessRunOptions& run);

/// The same with only a progress stream, on the model.
RobustnessResult EvaluateRobustness(const std::vector<CaseConfig>& cases,
                                    const std::vector<double>& weights,
                                    const RobustnessOptions& options,
                                    std::ostream* progress = nullptr);

}  // namespace kinetune::toolbox

#pragma once
// The design pipeline: a DesignConfig in, a designed controller and everything needed to judge
// it out. Builds the TrackingProblem of the config's case(s) (J of paper eq. 38, or the
// weighted mean of several cases' J), runs the named solver (paper section 3.2.4: CFA-ABC by
// default) and re-simulates the best controller for the side metrics and the time series.
// Nothing is printed except the optional progress line; nothing is written (see
// design_output.h).

#include <atomic>
#include <functional>
#include <optional>
#include <span>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/models/closed_loop.h"
#include "kinetune/solvers/observer.h"
#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/summary.h"
#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/design/time_series.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {

/// What a physics plant measured of one case's designed controller.
struct PlantCaseResult {
  double J = 0;                          ///< eq. 38 of the plant's measured poses
  double torque_saturated_fraction = 0;  ///< share of physics steps with a motor at its limit
  double max_slip_mps = 0;               ///< the wheels' largest slip speed at the floor
  bool ok = true;                        ///< false when the physics failed (J is then NaN)
};

/// A physics plant that judges the designed controller beside its model: a hook the caller
/// sets (the CLI makes it from toolbox/plant), so that the design room needs no plant.
struct DesignPlant {
  std::string name;       ///< for the report: "mujoco", a plant file, an MJCF file
  nlohmann::json config;  ///< the plant's config, recorded in controller.json
  /// The plant's run of case `case_index` (DesignConfig::cases' order, then its
  /// validation_cases') with its loop (the case as configured, receding horizon included) and
  /// the designed parameters.
  std::function<PlantCaseResult(std::size_t case_index, const models::ClosedLoop<double>& loop,
                                std::span<const double> params)>
      evaluate;
};

struct DesignRunOptions {
  /// Where solvers::ProgressObserver prints (stderr in the CLI); null = quiet.
  std::ostream* progress = nullptr;
  double progress_interval_s = 1.0;
  /// Watched by solvers::UserStopObserver: set it (e.g. from a SIGINT handler) to stop the run
  /// at the end of the current iteration; the best-so-far is kept. May be null.
  const std::atomic<bool>* stop_flag = nullptr;
  /// Further observers, fired after the built-in ones.
  std::vector<solvers::Observer*> observers;
  /// After the run, compute each case's open-loop lower bound (ComputeOpenLoopBound, one start:
  /// the reference's feedforward speeds) so that the report shows the design's gap to it.
  /// About 0.1-0.3 s per paper case with Ceres; needs the ceres or ipopt adapter linked and an
  /// euler or exact_zoh case (otherwise DesignCaseResult::bound_note says why there is none).
  bool open_loop_bound = true;
  /// Threads for the cases' bounds (each case's bound is one single-threaded run, so the
  /// values do not depend on this); 0 = the machine's hardware threads.
  int bound_threads = 0;
  /// After the run, each case's J on this plant beside its model's (null: none). Its cost is
  /// a plant rollout a case (about 0.4 s for a paper case).
  const DesignPlant* plant = nullptr;
};

/// The best controller on one case of the design.
struct DesignCaseResult {
  std::string name;
  double weight = 1.0;
  CaseConfig config;
  TrackingMetrics metrics;  ///< metrics.J is this case's J
  TimeSeries series;
  /// The case's open-loop lower bound: no controller started from the case's initial pose
  /// scores below it (open_loop_bound.h). Absent when not computed; bound_note says why, or
  /// how it was computed.
  std::optional<double> open_loop_bound;
  std::string bound_note;
  /// The case on DesignRunOptions::plant, when one was given.
  std::optional<PlantCaseResult> plant;
};

struct DesignResult {
  DesignConfig config;
  solvers::Summary summary;
  /// Every option of the solver that ran (Solver::GetOptions), seed and budget included.
  solvers::OptionMap solver_options;
  /// The tracking error at summary.best_x: the weighted mean of the cases' J (eq. 38).
  double J = 0;
  /// The objective at summary.best_x, evaluated again after the run: equals summary.best_f
  /// (a check that the solver reports the objective it was given). J plus the cases' objective
  /// terms (case_config.h ObjectiveTerms); J, bit for bit, when no case has any.
  double objective = 0;
  std::vector<DesignCaseResult> cases;
  /// The config's validation cases (never optimised over), at summary.best_x: name, config
  /// and metrics only (no series, no bound).
  std::vector<DesignCaseResult> validation;
  /// The mean of the validation cases' J (0 when there are none).
  double validation_J = 0;
  /// The weighted mean of the cases' open-loop bounds (a lower bound of J, which is their
  /// weighted mean of the cases' J), when every case has one.
  std::optional<double> open_loop_bound;
  /// The weighted mean of the cases' J on the plant (DesignRunOptions::plant), its name and
  /// config; absent without a plant.
  std::optional<double> plant_J;
  std::string plant_name;
  nlohmann::json plant_config;
  /// The stage ("cfa", "abc", or the solver's name) that ran each iteration, indexed by
  /// iteration number; entry 0 (the initial population) is the first stage.
  std::vector<std::string> iteration_stage;

  /// The run happened and produced a finite controller.
  bool Ok() const { return summary.Ok() && !summary.best_x.empty(); }
  /// Interrupted by the stop flag (or another observer).
  bool UserStopped() const {
    return summary.termination == solvers::TerminationReason::kUserStop;
  }
};

/// Kanayama's law tuned on `cases` (their robot, limits and objective; the controller replaced by
/// the law, gains in [0, 20]) with CFA-ABC (kinetune preset) then Ceres on `budget`
/// evaluations: the per-path baseline of validation/bound/generalisation and of
/// "case_weights": "kanayama". The seed is the caller's.
DesignConfig KanayamaTuningDesign(std::vector<CaseConfig> cases, std::int64_t budget);

/// Sets the weights of a suite design's cases when its suite asks for it
/// (SuiteConfig::case_weights "kanayama": tunes Kanayama's law on each case, about 0.1 s a
/// case); otherwise leaves them. RunDesign calls it; DesignResult::config holds the weights.
void ApplySuiteCaseWeights(DesignConfig* config);

/// Whether a case's controller runs under a receding horizon (receding_horizon.h).
bool HasRecedingHorizon(const DesignConfig& config);

/// The TrackingProblem of the config's cases, their controllers without a receding horizon
/// (what a solver tunes). Throws ConfigError (e.g. unreadable path file).
TrackingProblem MakeDesignProblem(const DesignConfig& config);

/// Runs the design. Throws ConfigError for an invalid solver name or options; a solver
/// failure (for example an exception in the objective) comes back in summary (Ok() false).
DesignResult RunDesign(const DesignConfig& config, const DesignRunOptions& options = {});

}  // namespace kinetune::toolbox

#pragma once
// A grid of runs: solver variants x named problems x seeds, run on a pool of threads. The one
// engine under `kinetune study` (study_runner.h builds the grid of a study file) and under the
// validation programs (which build theirs in code). A run's solver gets the run's seed and,
// unless its variant sets it, parallel = false: runs are the unit of parallelism and each is
// serial inside. A run's record therefore depends only on its variant, problem and seed, and
// records are stored by run index, never in finishing order, so they do not depend on the
// number of threads or on timing (wall times aside).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/problem.h"
#include "kinetune/solvers/solver.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/study/statistics.h"

namespace kinetune::toolbox {

/// A problem under the name tables and records use ("paper-circle", "rastrigin-30").
struct NamedProblem {
  std::string name;
  std::shared_ptr<const solvers::Problem> problem;
};

/// The TrackingProblem of one case (J of paper eq. 38), under the case's name.
NamedProblem CaseProblem(const CaseConfig& config);

/// A solver configuration: registry name and options (a "preset" key included; "seed" is the
/// run's).
struct SolverVariant {
  std::string label;
  std::string solver;
  solvers::OptionMap options;
  std::string note;  ///< What the variant changes, for tables.
};

struct Grid {
  std::vector<SolverVariant> variants;
  std::vector<NamedProblem> problems;
};

/// One run of a grid: a variant on a problem with a seed.
struct GridRun {
  int variant = 0;
  int problem = 0;
  std::uint64_t seed = 0;
};

/// Seeds first .. first + count - 1.
std::vector<std::uint64_t> SeedRange(int count, std::uint64_t first = 1);

/// Every variant on every problem for every seed, variant by variant, then problem by problem,
/// then seed by seed. The same seeds for every variant: common random numbers.
std::vector<GridRun> GridRuns(const Grid& grid, const std::vector<std::uint64_t>& seeds);

/// The solver of a run: the variant's options with "seed" = `seed` and, unless the variant
/// sets it, "parallel" = false. Throws ConfigError naming the variant when the registry
/// refuses the name or the options.
std::unique_ptr<solvers::Solver> MakeRunSolver(const SolverVariant& variant, std::uint64_t seed);

/// What one run left behind.
struct GridRecord : GridRun {
  /// The run ended by itself. False for a run stopped (GridOptions::stop) before or while it ran.
  bool finished = false;
  bool ok = false;  ///< Summary::Ok(): the run produced a finite best point
  std::string message;
  double best_f = 0;
  std::vector<double> best_x;  ///< The best point (the designed controller).
  std::int64_t evaluations = 0;
  int iterations = 0;
  double wall_time_s = 0;
  std::string termination;
  std::map<std::string, std::int64_t> counters;
  /// Best-so-far against evaluations (the Summary's history, iteration by iteration).
  std::vector<std::pair<std::int64_t, double>> history;
  std::vector<std::int64_t> stage_evaluations;  ///< Per stage of a composite (empty otherwise).
  std::vector<double> stage_best_f;             ///< Best objective of each stage.
  /// Spread of each stage's final population (PopulationSpread; 0 = collapsed).
  std::vector<double> stage_spread;
  solvers::OptionMap options;  ///< Every option of the solver that ran (Solver::GetOptions).
};

/// Runs one run of the grid on the calling thread. With `stop`, the run ends at its next
/// iteration once *stop is set (the record is then not finished). Throws ConfigError for a
/// variant the registry refuses.
GridRecord RunOne(const Grid& grid, const GridRun& run, const std::atomic<bool>* stop = nullptr);

struct GridOptions {
  int threads = 2;                   ///< Worker threads, 0: all cores. Records do not depend on it.
  std::ostream* progress = nullptr;  ///< One line per finished run; null: quiet.
  /// Set it to stop: no run starts after, runs in flight end at their next iteration; neither
  /// is finished.
  const std::atomic<bool>* stop = nullptr;
  /// Called with each finished run's index and record as soon as it finishes, on the thread
  /// that ran it, so possibly on several threads at once. An exception it throws stops the grid
  /// and is rethrown by RunGrid.
  std::function<void(std::size_t, const GridRecord&)> on_record = nullptr;
};

/// Runs `runs` (any list: GridRuns, or runs of one's own) on `options.threads` threads, the
/// calling thread one of them; record i is of runs[i] (an unfinished one names its run only).
/// Every variant is built once before any run, so that a bad option fails first
/// (ConfigError). The first exception of a run or of on_record is rethrown once the runs in
/// flight have ended.
std::vector<GridRecord> RunGrid(const Grid& grid, const std::vector<GridRun>& runs,
                                const GridOptions& options = {});

/// The finished records of one (variant, problem) cell, in seed order.
std::vector<const GridRecord*> Cell(const std::vector<GridRecord>& records, int variant,
                                    int problem);

/// Order statistics over a cell: of the runs' best objectives (OrderStatistics: median, q1, q3,
/// min = the best run, max = the worst), of their evaluations and wall times.
struct CellStats : OrderStatistics {
  int count = 0;
  int failures = 0;  ///< runs that are not ok
  double median_evaluations = 0, max_evaluations = 0;
  double median_wall_s = 0, total_wall_s = 0;
};
/// All zero for an empty cell.
CellStats Summarize(const std::vector<const GridRecord*>& cell);

/// Median over the cell of the best-so-far after `evaluations` evaluations (each run's last
/// history record at or before that count; inf before its first). Throws
/// std::invalid_argument for an empty cell.
double MedianBestAt(const std::vector<const GridRecord*>& cell, std::int64_t evaluations);

/// Mean over coordinates of the standard deviation across individuals, as a fraction of the
/// box width (0 for fewer than two individuals).
double PopulationSpread(const std::vector<std::vector<double>>& population,
                        const solvers::Bounds& bounds);

}  // namespace kinetune::toolbox

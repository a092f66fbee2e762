#pragma once
// The shared machinery of the validation programs: a grid of runs (variant x problem x seed)
// executed on a few worker threads with deterministic per-run seeds, order statistics over the
// seeds, Markdown tables and the CSV of every run, and the header every results file carries
// (kinetune version, command, settings). Results depend only on the seeds, never on the number
// of worker threads or on timing: each run is serial inside (parallel = false) and its record
// is stored by index.

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/problem.h"
#include "kinetune/solvers/summary.h"

namespace kinetune::validation {

/// A problem with the name the tables use ("paper-circle", "rastrigin-30").
struct NamedProblem {
  std::string name;
  std::shared_ptr<const solvers::Problem> problem;
};

/// A solver configuration: registry name and options (the "preset" key included).
struct Variant {
  std::string label;
  std::string solver;
  solvers::OptionMap options;
  std::string note;  ///< What the variant changes, for the table.
};

/// What one run left behind.
struct RunRecord {
  int variant = 0;
  int problem = 0;
  std::uint64_t seed = 0;
  double best_f = 0;
  std::int64_t evaluations = 0;
  int iterations = 0;
  double wall_time_s = 0;
  std::string termination;
  std::map<std::string, std::int64_t> counters;
  std::vector<std::int64_t> stage_evaluations;  ///< Per stage of a composite (empty otherwise).
  std::vector<double> stage_best_f;             ///< Best objective of each stage.
  /// Spread of each stage's final population: the mean over coordinates of the standard
  /// deviation across individuals, as a fraction of the box width (0 = collapsed).
  std::vector<double> stage_spread;
  std::vector<double> best_x;                   ///< The best point (the designed controller).
  /// Best-so-far against evaluations (the Summary's history, iteration by iteration).
  std::vector<std::pair<std::int64_t, double>> history;
  bool ok = false;
  std::string message;
};

/// The paper problems: TrackingProblem of the "paper-circle" and "paper-lemniscate" presets.
std::vector<NamedProblem> PaperCases();
/// One paper case by preset name.
NamedProblem PaperCase(const std::string& name);

/// Seeds 1..count (the same seeds for every variant: common random numbers).
std::vector<std::uint64_t> Seeds(int count, std::uint64_t first = 1);

struct GridOptions {
  int threads = 2;        ///< Worker threads (runs in parallel; each run is serial inside).
  bool progress = true;   ///< One line per finished run on stderr.
};

/// Runs every variant on every problem for every seed. The option map of each run is the
/// variant's, with "seed" set and "parallel" = false. Throws std::runtime_error when a variant
/// cannot be built (bad option), naming the variant and the registry's message.
std::vector<RunRecord> RunGrid(const std::vector<Variant>& variants,
                               const std::vector<NamedProblem>& problems,
                               const std::vector<std::uint64_t>& seeds,
                               const GridOptions& options = {});

/// The records of one (variant, problem) cell, in seed order.
std::vector<const RunRecord*> Cell(const std::vector<RunRecord>& records, int variant,
                                   int problem);

/// Order statistics over a cell.
struct Stats {
  int count = 0;
  double median = 0, best = 0, worst = 0, q1 = 0, q3 = 0;
  double median_evaluations = 0, max_evaluations = 0;
  double median_wall_s = 0, total_wall_s = 0;
  int failures = 0;
};
Stats Summarize(const std::vector<const RunRecord*>& cell);
/// Median over the cell of the best-so-far after `evaluations` evaluations (each run's last
/// history record at or before that count).
double MedianBestAt(const std::vector<const RunRecord*>& cell, std::int64_t evaluations);
/// Mean per-coordinate standard deviation of a population, relative to the box width.
double PopulationSpread(const std::vector<std::vector<double>>& population,
                        const solvers::Bounds& bounds);
/// Median of the values (mean of the two middle ones for an even count); 0 for none.
double Median(std::vector<double> values);
/// Linear-interpolation quantile, q in [0, 1].
double Quantile(std::vector<double> values, double q);

/// "0.00312", "1.23e-05": 3 significant digits, fixed or scientific as shorter.
std::string Fmt(double v, int significant = 3);

/// A Markdown table.
class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void AddRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  std::string Markdown() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// The CSV of every run: variant, solver, problem, seed, best_f (17 digits), evaluations,
/// iterations, wall time, termination, stage evaluations and the counters.
std::string RunsCsv(const std::vector<RunRecord>& records, const std::vector<Variant>& variants,
                    const std::vector<NamedProblem>& problems);

/// The settings section of a results file: for each variant, every option of the solver as
/// built (registry GetOptions(), so defaults of the preset are spelled out).
std::string SettingsMarkdown(const std::vector<Variant>& variants);

/// "kinetune 0.1.0", the command line, the seeds, the worker threads.
std::string HeaderMarkdown(const std::string& title, std::span<char*> argv,
                           const std::vector<std::uint64_t>& seeds, int threads);

/// Writes `content` atomically to `directory/name`, creating the directory; prints the path.
void WriteResult(const std::string& directory, const std::string& name,
                 const std::string& content);

/// "key=value" -> OptionMap entry: true/false are booleans, numbers are numbers, anything
/// else a string. Throws std::invalid_argument for a missing '='.
void ParseAssignment(const std::string& assignment, solvers::OptionMap* map);

/// The default results folder: the source tree's validation/results.
std::string DefaultResultsDir();

}  // namespace kinetune::validation

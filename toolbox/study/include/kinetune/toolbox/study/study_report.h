#pragma once
// The report of a study's results file: per (case, integrator, solver) the median, quartiles,
// best and worst J, success rate against a target (the paper's J by default), median
// evaluations and wall time; the runs that ended under budget and why; the anytime table
// (median best-so-far J at 10, 25, 50 and 100% of the budget); pairwise solver comparisons
// (two-sided Wilcoxon rank-sum with Holm's correction per case and integrator, Vargha-Delaney
// A12); performance and data profiles over the study's problems (profiles.h); and figures
// (best-so-far J vs evaluations with a median line and an IQR band, ECDF of final J, box plots,
// the profiles), PNG and SVG, embedded in a Markdown report. Figure labels are names, never
// gnuplot markup (noenhanced text).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/study/profiles.h"
#include "kinetune/toolbox/study/statistics.h"

namespace kinetune::toolbox {

/// The order statistics (OrderStatistics: median, q1, q3, min = best, max = worst) of a cell's
/// final J, and the rest of its row.
struct CellStatistics : OrderStatistics {
  std::string case_name, integrator, label;
  int runs = 0;
  int finite_runs = 0;
  double target = 0;        ///< 0: none
  double success_rate = 0;  ///< fraction of runs with J <= target
  double median_evaluations = 0;
  double median_wall_time_s = 0;
  std::int64_t budget = 0;  ///< evaluations per run (0: a time limit only)
  double time_limit_s = 0;  ///< wall-clock seconds per run (0: none)
  /// Runs that ended with budget left, for a reason of their own (not budget_exhausted nor
  /// time_limit), by termination name, and the message of the first of them.
  int under_budget = 0;
  std::map<std::string, int> under_budget_reasons;
  std::string under_budget_message;
  /// Median best-so-far J at kAnytimeFractions of the budget (NaN without a budget).
  std::vector<double> anytime;
};

/// The fractions of the budget of the anytime table: 10%, 25%, 50%, 100%.
inline const std::vector<double> kAnytimeFractions = {0.1, 0.25, 0.5, 1.0};

/// The profile tables of a study (profiles.h), one per tolerance: a problem is a (case,
/// integrator, seed index); f_0 is the median over the problem's (case, integrator) runs of
/// their first best-so-far J, f_L the open-loop bound the runs recorded ("open_loop_bound"),
/// or, without one, the lowest J any run found there.
std::vector<ProfileTable> StudyProfileTables(const std::vector<nlohmann::json>& records,
                                             const std::vector<double>& tolerances);

struct PairComparison {
  std::string case_name, integrator, label_a, label_b;
  double p_value = 1;       ///< two-sided rank-sum
  double p_holm = 1;        ///< Holm-adjusted within (case, integrator)
  double a12 = 0.5;         ///< P(J_a > J_b) + P(=)/2: below 0.5, label_a tends to be better
};

struct StudyStatistics {
  std::vector<CellStatistics> cells;
  std::vector<PairComparison> pairs;
};

/// Statistics of run records (the lines of a results file). `targets` by case name; a case
/// without one gets the paper's J for paper cases. Non-finite J count as failures and rank last.
StudyStatistics ComputeStudyStatistics(const std::vector<nlohmann::json>& records,
                                       const std::map<std::string, double>& targets = {});

/// Writes report.md, the statistics as CSV and the figures into `folder` (created if needed);
/// files are written atomically. Figures need gnuplot; without it the report says so.
/// Returns the report's path. Throws ConfigError for an unreadable results file.
std::string WriteStudyReport(const std::string& results_path, const std::string& folder,
                             const std::map<std::string, double>& targets = {});

}  // namespace kinetune::toolbox

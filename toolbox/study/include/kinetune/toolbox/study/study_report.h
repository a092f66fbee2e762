#pragma once
// The report of a study's results file: per (case, integrator, solver) the median, quartiles,
// best and worst J, success rate against a target (the paper's J by default), median
// evaluations and wall time; pairwise solver comparisons (two-sided Wilcoxon rank-sum with
// Holm's correction per case and integrator, Vargha-Delaney A12); and figures (best-so-far J
// vs evaluations with a median line and an IQR band, ECDF of final J, box plots), PNG and SVG,
// embedded in a Markdown report.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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
};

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

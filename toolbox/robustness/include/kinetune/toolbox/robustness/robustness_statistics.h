#pragma once
// What a robustness evaluation reports of a set of Monte Carlo runs: order statistics of J
// (a diverged run's J is +infinity, so it weighs in the upper quantiles and the worst case
// instead of vanishing) and the fractions of runs that diverged or left the tube.

#include <span>

#include <nlohmann/json.hpp>

namespace kinetune::toolbox {

/// One Monte Carlo run.
struct RunOutcome {
  double J = 0;                   ///< eq. 38 of the true pose; +infinity when diverged
  double max_position_error = 0;  ///< max over k of |(ex, ey)| (m); +infinity when diverged
  bool diverged = false;          ///< a non-finite pose or error on the way
  bool left_tube = false;         ///< diverged, or left the tube once in it, or never in it
};

struct RunStatistics {
  int runs = 0;
  double median_J = 0;
  double p95_J = 0;     ///< 95th percentile (linear interpolation, R's type 7)
  double worst_J = 0;   ///< the largest J
  double diverged_fraction = 0;
  double left_tube_fraction = 0;  ///< diverged runs included
};

/// Throws std::invalid_argument for no runs.
RunStatistics Summarise(std::span<const RunOutcome> runs);

/// The same statistics from the runs' J sorted ascending and the counts of diverged runs and
/// of runs that left the tube: the same bits as Summarise of those runs.
RunStatistics SummariseSorted(std::span<const double> sorted_J, int diverged, int left_tube);

/// The statistics as JSON; infinite J are null (JSON has no infinity).
nlohmann::json ToJson(const RunStatistics& stats);

}  // namespace kinetune::toolbox

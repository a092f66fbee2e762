#include "kinetune/toolbox/robustness/robustness_statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "kinetune/toolbox/study/statistics.h"

namespace kinetune::toolbox {

RunStatistics Summarise(std::span<const RunOutcome> runs) {
  if (runs.empty()) throw std::invalid_argument("Summarise: no runs");
  std::vector<double> J;
  J.reserve(runs.size());
  int diverged = 0, left = 0;
  for (const RunOutcome& r : runs) {
    J.push_back(r.J);
    diverged += r.diverged ? 1 : 0;
    left += r.left_tube ? 1 : 0;
  }
  std::sort(J.begin(), J.end());
  return SummariseSorted(J, diverged, left);
}

RunStatistics SummariseSorted(std::span<const double> sorted_J, int diverged, int left_tube) {
  if (sorted_J.empty()) throw std::invalid_argument("Summarise: no runs");
  RunStatistics s;
  s.runs = static_cast<int>(sorted_J.size());
  const auto quantile = [&](double q) {
    const QuantileRanks r = RanksOfQuantile(sorted_J.size(), q);
    return QuantileOf(sorted_J[r.lo], sorted_J[r.hi], r.w);
  };
  s.median_J = quantile(0.5);
  s.p95_J = quantile(0.95);
  s.worst_J = sorted_J.back();
  s.diverged_fraction = static_cast<double>(diverged) / s.runs;
  s.left_tube_fraction = static_cast<double>(left_tube) / s.runs;
  return s;
}

nlohmann::json ToJson(const RunStatistics& s) {
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"runs", s.runs},
          {"median_J", number(s.median_J)},
          {"p95_J", number(s.p95_J)},
          {"worst_J", number(s.worst_J)},
          {"diverged_fraction", s.diverged_fraction},
          {"left_tube_fraction", s.left_tube_fraction}};
}

}  // namespace kinetune::toolbox

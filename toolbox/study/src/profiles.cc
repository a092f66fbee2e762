#include "kinetune/toolbox/study/profiles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace kinetune::toolbox {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void Check(const ProfileTable& table, int solver) {
  if (table.problems.empty() || table.cost.size() != table.problems.size()) {
    throw std::invalid_argument("profile: a table of " + std::to_string(table.problems.size()) +
                                " problems and " + std::to_string(table.cost.size()) +
                                " cost rows; needs one row per problem, at least one");
  }
  if (solver < 0 || solver >= static_cast<int>(table.solvers.size())) {
    throw std::invalid_argument("profile: solver " + std::to_string(solver) + " of " +
                                std::to_string(table.solvers.size()));
  }
}

double BestCost(const std::vector<double>& row) {
  return row.empty() ? kInf : *std::min_element(row.begin(), row.end());
}

}  // namespace

double ConvergenceThreshold(double f0, double f_low, double tolerance) {
  return f_low + tolerance * (f0 - f_low);
}

double EvaluationsToSolve(const ProfileHistory& history, double threshold) {
  for (const auto& [evaluations, best_f] : history) {
    if (best_f <= threshold) return evaluations;
  }
  return kInf;
}

double PerformanceProfile(const ProfileTable& table, int solver, double tau) {
  Check(table, solver);
  int solved = 0;
  for (const std::vector<double>& row : table.cost) {
    const double best = BestCost(row);
    const double t = row.at(solver);
    // A cost of 0 (solved at the start) is best for every solver that also has 0.
    if (std::isfinite(t) && (t == best || t <= tau * best)) ++solved;
  }
  return static_cast<double>(solved) / static_cast<double>(table.cost.size());
}

double DataProfile(const ProfileTable& table, int solver, double kappa) {
  Check(table, solver);
  int solved = 0;
  for (const std::vector<double>& row : table.cost) {
    const double t = row.at(solver);
    if (std::isfinite(t) && t <= kappa) ++solved;
  }
  return static_cast<double>(solved) / static_cast<double>(table.cost.size());
}

std::vector<double> PerformanceRatios(const ProfileTable& table, int solver) {
  Check(table, solver);
  std::vector<double> ratios;
  for (const std::vector<double>& row : table.cost) {
    const double t = row.at(solver);
    if (!std::isfinite(t)) continue;
    const double best = BestCost(row);
    ratios.push_back(t == best ? 1.0 : t / best);
  }
  std::sort(ratios.begin(), ratios.end());
  return ratios;
}

}  // namespace kinetune::toolbox

#pragma once
// Performance profiles (Dolan and Moré, "Benchmarking optimization software with performance
// profiles", Math. Program. 91, 2002) and data profiles (Moré and Wild, "Benchmarking
// derivative-free optimization algorithms", SIAM J. Optim. 20(1), 2009) over the problems of a
// study. A problem is solved by a run once its best-so-far objective passes the convergence
// test of Moré and Wild (eq. 2.2):
//     f <= f_L + tolerance (f_0 - f_L),
// f_0 the problem's starting value, f_L its lower reference (an open-loop bound, or the best
// any solver found). The cost t_{p,s} is the evaluations run s needed on problem p (infinite
// when it never passed). Then
//     performance profile  rho_s(tau)  = |{p : t_{p,s} <= tau min_s' t_{p,s'}}| / |P|,
//     data profile         d_s(kappa)  = |{p : t_{p,s} <= kappa}| / |P|
// (kappa in evaluations: the problems' dimensions are equal within a study, so the 1/(n_p + 1)
// of Moré and Wild only rescales the axis). A problem no solver solves counts for none.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace kinetune::toolbox {

/// Best-so-far objective against evaluations, in increasing evaluations.
using ProfileHistory = std::vector<std::pair<double, double>>;

/// f_L + tolerance (f_0 - f_L).
double ConvergenceThreshold(double f0, double f_low, double tolerance);

/// The evaluations at the first record whose best-so-far is <= threshold; +inf when none is.
double EvaluationsToSolve(const ProfileHistory& history, double threshold);

/// cost[p][s]: evaluations solver s needed on problem p (+inf: not solved).
struct ProfileTable {
  std::vector<std::string> solvers;
  std::vector<std::string> problems;
  std::vector<std::vector<double>> cost;
};

/// rho_s(tau) for tau >= 1. Throws std::invalid_argument for a solver index out of range or a
/// table without problems.
double PerformanceProfile(const ProfileTable& table, int solver, double tau);
/// d_s(kappa) for kappa >= 0 evaluations; same errors.
double DataProfile(const ProfileTable& table, int solver, double kappa);
/// The ratios t_{p,s} / min_s' t_{p,s'} of the solved problems of `solver`, sorted: where
/// rho_s steps up.
std::vector<double> PerformanceRatios(const ProfileTable& table, int solver);

}  // namespace kinetune::toolbox

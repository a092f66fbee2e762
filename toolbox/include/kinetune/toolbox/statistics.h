#pragma once
// Statistics for comparing solvers over many seeds: order statistics, the two-sided Wilcoxon
// rank-sum (Mann-Whitney U) test, Holm's step-down correction and the Vargha-Delaney A12
// effect size (Vargha and Delaney, J. Educ. Behav. Stat. 25(2), 2000).

#include <span>
#include <vector>

namespace kinetune::toolbox {

/// The q-quantile (0 <= q <= 1) by linear interpolation between order statistics (R's type 7,
/// numpy's default). Throws std::invalid_argument for an empty sample or q outside [0, 1].
double Quantile(std::span<const double> sample, double q);
double Median(std::span<const double> sample);

struct RankSumResult {
  double u = 0;        ///< Mann-Whitney U of the first sample (pairs a > b, ties count 1/2)
  double p_value = 1;  ///< two-sided
  bool exact = false;  ///< exact null distribution (small samples without ties)
};

/// Two-sided Wilcoxon rank-sum test of "a and b come from the same distribution". Exact
/// permutation distribution when both samples have at most 30 values and there are no ties;
/// otherwise the normal approximation with tie and continuity corrections.
/// Throws std::invalid_argument for an empty sample.
RankSumResult RankSumTest(std::span<const double> a, std::span<const double> b);

/// Holm's step-down adjusted p-values, in the input's order (each min(1, ...), monotone).
std::vector<double> HolmAdjust(std::span<const double> p_values);

/// A12 = P(A > B) + P(A = B) / 2 for a random value A of `a` and B of `b`. For objectives to
/// minimise, A12 < 0.5 means `a` tends to be better. Throws for an empty sample.
double VarghaDelaneyA12(std::span<const double> a, std::span<const double> b);

}  // namespace kinetune::toolbox

#pragma once
// Statistics for comparing solvers over many seeds: order statistics, the two-sided Wilcoxon
// rank-sum (Mann-Whitney U) test, Holm's step-down correction and the Vargha-Delaney A12
// effect size (Vargha and Delaney, J. Educ. Behav. Stat. 25(2), 2000).

#include <cstddef>
#include <span>
#include <vector>

namespace kinetune::toolbox {

/// The q-quantile (0 <= q <= 1) by linear interpolation between order statistics (R's type 7,
/// numpy's default): (1 - w) x_(j) + w x_(j+1), exactly x_(j) when w = 0, so that infinite
/// values (failed runs) give inf, never NaN. Throws std::invalid_argument for an empty sample
/// or q outside [0, 1].
double Quantile(std::span<const double> sample, double q);
/// Where Quantile(sample, q) reads a sorted sample of n values: it interpolates between the
/// order statistics x_(lo) and x_(hi) (0-based) with weight w, as QuantileOf does.
struct QuantileRanks {
  std::size_t lo = 0, hi = 0;
  double w = 0;
};
/// Throws std::invalid_argument for n = 0 or q outside [0, 1].
QuantileRanks RanksOfQuantile(std::size_t n, double q);
/// Quantile's value from its two order statistics: the same bits as Quantile.
double QuantileOf(double x_lo, double x_hi, double w);
/// Quantile(sample, 0.5): the mean of the two middle values for an even count.
double Median(std::span<const double> sample);

/// The order statistics of a sample, as the tables report them.
struct OrderStatistics {
  double median = 0, q1 = 0, q3 = 0;  ///< Quantile 0.5, 0.25, 0.75
  double min = 0, max = 0;
};
/// Throws std::invalid_argument for an empty sample.
OrderStatistics Describe(std::span<const double> sample);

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

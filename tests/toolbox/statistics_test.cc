// Statistics against hand-checked values and against a brute-force permutation oracle.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "kinetune/toolbox/study/statistics.h"

namespace kinetune::toolbox {
namespace {

// Two-sided exact p-value by enumerating every split of the pooled values (the oracle).
double BruteForceRankSumP(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> pooled = a;
  pooled.insert(pooled.end(), b.begin(), b.end());
  const int m = static_cast<int>(a.size()), n = static_cast<int>(pooled.size());
  auto u_of = [&](const std::vector<bool>& in_a) {
    double u = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (in_a[i] && !in_a[j])
          u += pooled[i] > pooled[j] ? 1 : (pooled[i] == pooled[j] ? 0.5 : 0);
    return u;
  };
  std::vector<bool> mask(n, false);
  std::fill(mask.begin(), mask.begin() + m, true);
  const double observed = u_of(mask);
  const double mean = 0.5 * m * (n - m);
  double extreme = 0, total = 0;
  std::vector<bool> split(n, false);
  std::fill(split.end() - m, split.end(), true);
  do {
    ++total;
    if (std::abs(u_of(split) - mean) >= std::abs(observed - mean) - 1e-12) ++extreme;
  } while (std::next_permutation(split.begin(), split.end()));
  return extreme / total;
}

TEST(Statistics, QuantilesAreRType7) {
  const std::vector<double> x = {3, 1, 4, 1, 5, 9, 2, 6};
  EXPECT_DOUBLE_EQ(Median(x), 3.5);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.25), 1.75);  // R: quantile(x, 0.25) = 1.75
  EXPECT_DOUBLE_EQ(Quantile(x, 0.75), 5.25);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(x, 1.0), 9.0);
  EXPECT_THROW(Median(std::vector<double>{}), std::invalid_argument);
  EXPECT_THROW(Quantile(x, 1.5), std::invalid_argument);
}

TEST(Statistics, QuantilesOfFailedRunsAreInfiniteNotNaN) {
  // Failed runs score inf. x_(j) + w (x_(j+1) - x_(j)) would give NaN at w = 0 next to an inf
  // and between two infs; (1 - w) x_(j) + w x_(j+1), exactly x_(j) at w = 0, does not.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Median(std::vector<double>{1, 2, inf}), 2.0);
  EXPECT_EQ(Median(std::vector<double>{1, inf, inf}), inf);
  EXPECT_EQ(Median(std::vector<double>{inf, inf}), inf);
  EXPECT_EQ(Quantile(std::vector<double>{1, 2, inf}, 0.75), inf);
  EXPECT_EQ(Quantile(std::vector<double>{1, 2, inf}, 0.25), 1.5);
}

TEST(Statistics, DescribeByHand) {
  // Sorted 1, 2, 4, 8, 16: median 4; quartiles at positions 1 and 3: 2 and 8.
  const OrderStatistics o = Describe(std::vector<double>{8, 1, 16, 4, 2});
  EXPECT_EQ(o.median, 4.0);
  EXPECT_EQ(o.q1, 2.0);
  EXPECT_EQ(o.q3, 8.0);
  EXPECT_EQ(o.min, 1.0);
  EXPECT_EQ(o.max, 16.0);
  EXPECT_THROW(Describe(std::vector<double>{}), std::invalid_argument);
}

TEST(Statistics, RankSumByHand) {
  // Completely separated samples of 3: U = 0; P(U = 0) = 1 / C(6, 3) = 1/20, two-sided 0.1
  // (R: wilcox.test(c(1,2,3), c(4,5,6))$p.value = 0.1).
  const RankSumResult r = RankSumTest(std::vector<double>{1, 2, 3}, std::vector<double>{4, 5, 6});
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.u, 0.0);
  EXPECT_DOUBLE_EQ(r.p_value, 0.1);
  const RankSumResult same = RankSumTest(std::vector<double>{1, 3}, std::vector<double>{2, 4});
  // U = 1 (3 > 2). The 6 splits of 4 values give U = 0, 1, 2, 2, 3, 4: P(U <= 1) = 2/6,
  // two-sided p = 2 * 2/6.
  EXPECT_EQ(same.u, 1.0);
  EXPECT_DOUBLE_EQ(same.p_value, 2.0 / 3.0);
}

TEST(Statistics, ExactRankSumMatchesPermutationOracle) {
  const std::vector<double> a = {0.8, 2.2, 3.1, 4.7, 0.3};
  const std::vector<double> b = {2.5, 3.6, 5.5, 6.1, 7.9, 1.4};
  const RankSumResult r = RankSumTest(a, b);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p_value, BruteForceRankSumP(a, b), 1e-12);
}

TEST(Statistics, NormalApproximationWithTiesIsCloseToPermutation) {
  const std::vector<double> a = {1, 2, 2, 3, 4, 4, 5};
  const std::vector<double> b = {3, 4, 5, 5, 6, 7, 7};
  const RankSumResult r = RankSumTest(a, b);
  EXPECT_FALSE(r.exact);
  // By hand: midranks give rank sum 34.5 for a, U = 34.5 - 28 = 6.5, mean 24.5; tie groups
  // of sizes 2, 2, 3, 3, 2 give sum(t^3 - t) = 66, var = 49/12 (15 - 66 / 182) = 59.7692;
  // z = (18 - 0.5) / sqrt(var) = 2.26360; p = erfc(z / sqrt 2) = 0.0235989.
  EXPECT_EQ(r.u, 6.5);
  EXPECT_NEAR(r.p_value, 0.0235989, 1e-6);
  EXPECT_NEAR(r.p_value, BruteForceRankSumP(a, b), 0.02);
}

TEST(Statistics, HolmByHand) {
  // p = (0.01, 0.04, 0.03, 0.005), k = 4: sorted 0.005*4 = 0.02, 0.01*3 = 0.03,
  // 0.03*2 = 0.06, 0.04*1 = 0.04 -> monotone 0.06.
  const std::vector<double> adjusted = HolmAdjust(std::vector<double>{0.01, 0.04, 0.03, 0.005});
  EXPECT_DOUBLE_EQ(adjusted[0], 0.03);
  EXPECT_DOUBLE_EQ(adjusted[1], 0.06);
  EXPECT_DOUBLE_EQ(adjusted[2], 0.06);
  EXPECT_DOUBLE_EQ(adjusted[3], 0.02);
  EXPECT_DOUBLE_EQ(HolmAdjust(std::vector<double>{0.6, 0.9})[0], 1.0);
}

TEST(Statistics, A12ByHand) {
  EXPECT_DOUBLE_EQ(VarghaDelaneyA12(std::vector<double>{4, 5}, std::vector<double>{1, 2}), 1.0);
  EXPECT_DOUBLE_EQ(VarghaDelaneyA12(std::vector<double>{1, 2}, std::vector<double>{4, 5}), 0.0);
  // a = {1, 3}, b = {2, 3}: pairs (1,2) 0, (1,3) 0, (3,2) 1, (3,3) 1/2 -> 1.5 / 4.
  EXPECT_DOUBLE_EQ(VarghaDelaneyA12(std::vector<double>{1, 3}, std::vector<double>{2, 3}), 0.375);
}

}  // namespace
}  // namespace kinetune::toolbox

#include "kinetune/toolbox/study/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace kinetune::toolbox {

namespace {

void RequireNonEmpty(std::span<const double> sample, const char* what) {
  if (sample.empty()) throw std::invalid_argument(std::string(what) + ": empty sample");
}

// Number of ways U (as an integer count of pairs a > b) can take each value 0..m n under the
// null hypothesis: the classic recursion f(m, n, u) = f(m - 1, n, u - n) + f(m, n - 1, u).
std::vector<double> ExactUCounts(int m, int n) {
  // counts[j][u] for the current m; built up over m.
  std::vector<std::vector<double>> prev(n + 1), cur(n + 1);
  for (int j = 0; j <= n; ++j) prev[j] = {1.0};  // m = 0: U = 0 in one way
  for (int i = 1; i <= m; ++i) {
    cur[0] = {1.0};  // n = 0: U = 0
    for (int j = 1; j <= n; ++j) {
      cur[j].assign(i * j + 1, 0.0);
      // The largest of the i + j values is an a (then it beats all j b's) or a b.
      for (std::size_t u = 0; u < prev[j].size(); ++u) cur[j][u + j] += prev[j][u];
      for (std::size_t u = 0; u < cur[j - 1].size(); ++u) cur[j][u] += cur[j - 1][u];
    }
    prev = cur;
  }
  return prev[n];
}

}  // namespace

QuantileRanks RanksOfQuantile(std::size_t n, double q) {
  if (n == 0) throw std::invalid_argument("Quantile: empty sample");
  if (!(q >= 0 && q <= 1)) throw std::invalid_argument("Quantile: q must be in [0, 1]");
  const double h = q * static_cast<double>(n - 1);
  QuantileRanks r;
  r.lo = static_cast<std::size_t>(std::floor(h));
  r.hi = std::min(r.lo + 1, n - 1);
  r.w = h - static_cast<double>(r.lo);
  return r;
}

double QuantileOf(double x_lo, double x_hi, double w) {
  // Not x_lo + w (x_hi - x_lo): that is NaN for x_hi = inf at w = 0, and for x_lo = x_hi = inf.
  return w == 0.0 ? x_lo : x_lo * (1.0 - w) + x_hi * w;
}

double Quantile(std::span<const double> sample, double q) {
  RequireNonEmpty(sample, "Quantile");
  const QuantileRanks r = RanksOfQuantile(sample.size(), q);
  std::vector<double> sorted(sample.begin(), sample.end());
  std::sort(sorted.begin(), sorted.end());
  return QuantileOf(sorted[r.lo], sorted[r.hi], r.w);
}

double Median(std::span<const double> sample) { return Quantile(sample, 0.5); }

OrderStatistics Describe(std::span<const double> sample) {
  RequireNonEmpty(sample, "Describe");
  return {Median(sample), Quantile(sample, 0.25), Quantile(sample, 0.75),
          *std::min_element(sample.begin(), sample.end()),
          *std::max_element(sample.begin(), sample.end())};
}

RankSumResult RankSumTest(std::span<const double> a, std::span<const double> b) {
  RequireNonEmpty(a, "RankSumTest");
  RequireNonEmpty(b, "RankSumTest");
  const int m = static_cast<int>(a.size());
  const int n = static_cast<int>(b.size());
  // Midranks of the pooled sample.
  std::vector<std::pair<double, int>> pooled;
  for (double v : a) pooled.push_back({v, 0});
  for (double v : b) pooled.push_back({v, 1});
  std::sort(pooled.begin(), pooled.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  double rank_sum_a = 0;
  double tie_term = 0;  // sum (t^3 - t) over tie groups
  for (std::size_t i = 0; i < pooled.size();) {
    std::size_t j = i;
    while (j < pooled.size() && pooled[j].first == pooled[i].first) ++j;
    const double midrank = 0.5 * static_cast<double>(i + 1 + j);
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    for (std::size_t k = i; k < j; ++k) {
      if (pooled[k].second == 0) rank_sum_a += midrank;
    }
    i = j;
  }
  RankSumResult result;
  result.u = rank_sum_a - 0.5 * m * (m + 1.0);
  const double mean_u = 0.5 * m * n;
  if (tie_term == 0 && m <= 30 && n <= 30) {
    const std::vector<double> counts = ExactUCounts(m, n);
    const double total = std::accumulate(counts.begin(), counts.end(), 0.0);
    // Two-sided: twice the smaller tail, at most 1.
    const auto u = static_cast<std::size_t>(std::llround(result.u));
    double lower = 0, upper = 0;
    for (std::size_t k = 0; k < counts.size(); ++k) {
      if (k <= u) lower += counts[k];
      if (k >= u) upper += counts[k];
    }
    result.p_value = std::min(1.0, 2.0 * std::min(lower, upper) / total);
    result.exact = true;
    return result;
  }
  const double nn = m + n;
  const double variance = m * n / 12.0 * ((nn + 1) - tie_term / (nn * (nn - 1)));
  if (variance <= 0) {  // every value equal
    result.p_value = 1.0;
    return result;
  }
  const double z = std::max(0.0, std::abs(result.u - mean_u) - 0.5) / std::sqrt(variance);
  result.p_value = std::min(1.0, std::erfc(z / std::sqrt(2.0)));
  return result;
}

std::vector<double> HolmAdjust(std::span<const double> p_values) {
  const std::size_t k = p_values.size();
  std::vector<std::size_t> order(k);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return p_values[x] < p_values[y]; });
  std::vector<double> adjusted(k);
  double running = 0;
  for (std::size_t r = 0; r < k; ++r) {
    const double value = std::min(1.0, static_cast<double>(k - r) * p_values[order[r]]);
    running = std::max(running, value);
    adjusted[order[r]] = running;
  }
  return adjusted;
}

double VarghaDelaneyA12(std::span<const double> a, std::span<const double> b) {
  RequireNonEmpty(a, "VarghaDelaneyA12");
  RequireNonEmpty(b, "VarghaDelaneyA12");
  double wins = 0;
  for (double x : a) {
    for (double y : b) wins += x > y ? 1.0 : (x == y ? 0.5 : 0.0);
  }
  return wins / (static_cast<double>(a.size()) * static_cast<double>(b.size()));
}

}  // namespace kinetune::toolbox

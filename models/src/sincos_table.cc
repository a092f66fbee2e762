#include "sincos_table.h"

#include <cmath>

namespace kinetune::models::internal {
namespace {

// Double-double arithmetic (Dekker, Knuth; the products exact through std::fma).
struct DoubleDouble {
  double hi, lo;
};

DoubleDouble FastTwoSum(double a, double b) {  // |a| >= |b|
  const double s = a + b;
  return {s, b - (s - a)};
}

DoubleDouble Add(DoubleDouble a, DoubleDouble b) {
  const double s = a.hi + b.hi;
  const double v = s - a.hi;
  const double e = (a.hi - (s - v)) + (b.hi - v);
  return FastTwoSum(s, e + a.lo + b.lo);
}

DoubleDouble Multiply(DoubleDouble a, double b) {
  const double p = a.hi * b;
  return FastTwoSum(p, std::fma(a.hi, b, -p) + a.lo * b);
}

DoubleDouble Divide(DoubleDouble a, double b) {
  const double q = a.hi / b;
  const double p = q * b;
  const double remainder = ((a.hi - p) - std::fma(q, b, -p)) + a.lo;
  return FastTwoSum(q, remainder / b);
}

// sum_n (-1)^n a^(2n + first) / (2n + first)!, first = 1 (sin) or 0 (cos); |a| <= 0.8, so
// 40 terms leave a remainder far below 2^-106.
DoubleDouble Series(double a, int first) {
  const double a2 = a * a;  // exact: a = j / 64 has at most 6 significant bits
  DoubleDouble term{first == 1 ? a : 1.0, 0.0};
  DoubleDouble sum = term;
  for (int n = 1; n < 40; ++n) {
    const double k = 2.0 * n + first;
    term = Divide(Multiply(term, -a2), (k - 1.0) * k);
    sum = Add(sum, term);
  }
  return sum;
}

SinCosTable Build() {
  SinCosTable t{};
  for (int j = -SinCosTable::kHalf; j <= SinCosTable::kHalf; ++j) {
    const double a = static_cast<double>(j) / SinCosTable::kSteps;
    const DoubleDouble s = Series(a, 1);
    const DoubleDouble c = Series(a, 0);
    t.sin_hi[j + SinCosTable::kHalf] = s.hi;
    t.sin_lo[j + SinCosTable::kHalf] = s.lo;
    t.cos_hi[j + SinCosTable::kHalf] = c.hi;
    t.cos_lo[j + SinCosTable::kHalf] = c.lo;
  }
  return t;
}

}  // namespace

const SinCosTable& TheSinCosTable() {
  static const SinCosTable table = Build();
  return table;
}

}  // namespace kinetune::models::internal

// kinetune's ddot_/dasum_/dnrm2_ (solvers/ipopt/src/deterministic_blas.cc): the ones the process
// uses, the same bits at every alignment, and the reference BLAS' semantics checked against
// long-double sums.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "deterministic_blas.h"

namespace kinetune::solvers {
namespace {

std::vector<double> RandomVector(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(n);
  // Magnitudes spread over many binades, so that the summation order shows in the last bits.
  for (double& x : v) x = u(rng) * std::pow(10.0, 4.0 * u(rng));
  return v;
}

TEST(DeterministicBlas, IsWhatTheProcessCalls) {
  EXPECT_TRUE(DeterministicBlasInUse())
      << "ddot_/dasum_/dnrm2_ resolve to another library's definitions";
}

// The defect it fixes: ATLAS's sums changed with the address modulo 32 bytes.
TEST(DeterministicBlas, SameBitsAtEveryAlignment) {
  const int n = 189;
  const std::vector<double> x = RandomVector(n, 1);
  const std::vector<double> y = RandomVector(n, 2);
  alignas(64) static double buffer[2][189 + 8];
  const int one = 1;
  double dot0 = 0, asum0 = 0, nrm0 = 0;
  for (int offset = 0; offset < 8; ++offset) {  // 0, 8, ..., 56 bytes past a 64-byte boundary
    std::memcpy(buffer[0] + offset, x.data(), n * sizeof(double));
    std::memcpy(buffer[1] + offset, y.data(), n * sizeof(double));
    const double dot = ddot_(&n, buffer[0] + offset, &one, buffer[1] + offset, &one);
    const double asum = dasum_(&n, buffer[0] + offset, &one);
    const double nrm = dnrm2_(&n, buffer[0] + offset, &one);
    if (offset == 0) {
      dot0 = dot, asum0 = asum, nrm0 = nrm;
      continue;
    }
    EXPECT_EQ(std::memcmp(&dot, &dot0, sizeof dot), 0) << "offset " << offset * 8;
    EXPECT_EQ(std::memcmp(&asum, &asum0, sizeof asum), 0) << "offset " << offset * 8;
    EXPECT_EQ(std::memcmp(&nrm, &nrm0, sizeof nrm), 0) << "offset " << offset * 8;
  }
}

TEST(DeterministicBlas, AgreesWithLongDoubleSums) {
  const int n = 1000;
  const std::vector<double> x = RandomVector(n, 3);
  const std::vector<double> y = RandomVector(n, 4);
  long double dot = 0, asum = 0, ssq = 0, scale_dot = 0, scale_asum = 0;
  for (int i = 0; i < n; ++i) {
    dot += static_cast<long double>(x[i]) * y[i];
    asum += std::fabs(static_cast<long double>(x[i]));
    ssq += static_cast<long double>(x[i]) * x[i];
    scale_dot += std::fabs(static_cast<long double>(x[i]) * y[i]);
    scale_asum += std::fabs(static_cast<long double>(x[i]));
  }
  const int one = 1;
  const double eps = std::numeric_limits<double>::epsilon();
  // Recursive summation's bound: n eps sum |terms|.
  EXPECT_NEAR(ddot_(&n, x.data(), &one, y.data(), &one), static_cast<double>(dot),
              n * eps * static_cast<double>(scale_dot));
  EXPECT_NEAR(dasum_(&n, x.data(), &one), static_cast<double>(asum),
              n * eps * static_cast<double>(scale_asum));
  const double norm = std::sqrt(static_cast<double>(ssq));
  EXPECT_NEAR(dnrm2_(&n, x.data(), &one), norm, 4 * n * eps * norm);
}

TEST(DeterministicBlas, StridesAsTheReferenceBlas) {
  const double x[] = {1, 2, 3, 4, 5, 6};
  const double y[] = {10, 20, 30};
  const int n = 3, one = 1, two = 2, minus_one = -1, minus_two = -2, zero = 0, none = 0;
  // x(1), x(3), x(5) against y(1), y(2), y(3).
  EXPECT_EQ(ddot_(&n, x, &two, y, &one), 1 * 10 + 3 * 20 + 5 * 30);
  // A negative stride walks from the far end: x(5), x(3), x(1) against y(1..3).
  EXPECT_EQ(ddot_(&n, x, &minus_two, y, &one), 5 * 10 + 3 * 20 + 1 * 30);
  EXPECT_EQ(ddot_(&n, x, &one, y, &minus_one), 1 * 30 + 2 * 20 + 3 * 10);
  EXPECT_EQ(ddot_(&none, x, &one, y, &one), 0.0);
  EXPECT_EQ(dasum_(&n, x, &two), 9.0);
  EXPECT_EQ(dasum_(&n, x, &minus_one), 0.0);  // non-positive stride: 0 (reference BLAS)
  EXPECT_EQ(dnrm2_(&n, x, &minus_two), std::sqrt(35.0));
  EXPECT_EQ(dnrm2_(&n, x, &zero), std::sqrt(3.0));  // x(1) three times
  EXPECT_EQ(dnrm2_(&none, x, &one), 0.0);
}

TEST(DeterministicBlas, NormNeitherOverflowsNorUnderflows) {
  const int n = 2, one = 1;
  const double huge[] = {3e300, 4e300};
  const double tiny[] = {3e-300, 4e-300};
  EXPECT_DOUBLE_EQ(dnrm2_(&n, huge, &one), 5e300);
  EXPECT_DOUBLE_EQ(dnrm2_(&n, tiny, &one), 5e-300);
  const double with_nan[] = {1.0, std::nan("")};
  EXPECT_TRUE(std::isnan(dnrm2_(&n, with_nan, &one)));
  EXPECT_TRUE(std::isnan(ddot_(&n, with_nan, &one, huge, &one)));
}

}  // namespace
}  // namespace kinetune::solvers

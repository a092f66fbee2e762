// The batched rollout's sin and cos (models/libm_sincos.h) against libm itself, bit for bit,
// on every instruction set this machine runs: random arguments over many scales, the
// awkward ones (near multiples of pi/2 and pi/4, the table's steps, signed zeros, tiny,
// huge, infinite and NaN), and the share of values the SIMD path vouches for.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "kinetune/models/libm_sincos.h"

namespace kinetune::models {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::vector<double> Arguments() {
  std::vector<double> x;
  std::mt19937_64 rng(17);
  for (int scale = -30; scale <= 25; ++scale) {
    std::uniform_real_distribution<double> u(-std::ldexp(1.0, scale), std::ldexp(1.0, scale));
    for (int i = 0; i < 20000; ++i) x.push_back(u(rng));
  }
  std::uniform_real_distribution<double> heading(-8.0, 8.0);  // where rollouts live
  for (int i = 0; i < 1000000; ++i) x.push_back(heading(rng));
  for (int k = -2000; k <= 2000; ++k) {
    for (const double step : {std::numbers::pi / 2, std::numbers::pi / 4, 1.0 / 64}) {
      const double c = k * step;
      x.push_back(c);
      x.push_back(std::nextafter(c, -1e300));
      x.push_back(std::nextafter(c, 1e300));
    }
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {0.0, -0.0, 1e-320, -1e-310, 0x1p-30, 0x1p-26, 0x1p19, -0x1p19, 0x1p19 + 1,
                   1e22, -1e300, inf, -inf, std::numeric_limits<double>::quiet_NaN()}) {
    x.push_back(v);
  }
  return x;
}

TEST(LibmSinCos, GivesLibmsBitsOnEveryInstructionSet) {
  const std::vector<double> x = Arguments();
  std::vector<double> s(x.size()), c(x.size());
  int targets = 0;
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    ++targets;
    const std::size_t vouched = SinCosAsLibm(x, s, c);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const bool same = SameBits(s[i], std::sin(x[i])) && SameBits(c[i], std::cos(x[i]));
      if (!same && ++wrong <= 5) {
        ADD_FAILURE() << hwy::TargetName(target) << ": x = " << std::hexfloat << x[i] << " gives "
                      << s[i] << ", " << c[i] << "; libm " << std::sin(x[i]) << ", "
                      << std::cos(x[i]);
      }
    }
    EXPECT_EQ(wrong, 0u) << hwy::TargetName(target);
    // Targets with a fused multiply-add vouch for most values (measured: about 85%); the
    // others leave every value to libm.
    const double share = static_cast<double>(vouched) / (2.0 * x.size());
    RecordProperty(std::string("vouched_") + hwy::TargetName(target), std::to_string(share));
    if (target == HWY_AVX2 || target == HWY_AVX3 || target == HWY_AVX3_DL) {
      EXPECT_GT(share, 0.7) << hwy::TargetName(target);
    }
  }
  hwy::SetSupportedTargetsForTest(0);
  EXPECT_GT(targets, 0);
}

TEST(LibmSinCos, RejectsMismatchedSizes) {
  std::vector<double> x(3), s(3), c(2);
  EXPECT_THROW(SinCosAsLibm(x, s, c), std::invalid_argument);
}

}  // namespace
}  // namespace kinetune::models

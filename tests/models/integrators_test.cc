// Conformance suite run for every integrator (Drake's generic integrator test), plus the
// properties specific to each scheme. The oracle is the closed-form arc, written here in its
// textbook form (x + V/Omega (sin theta' - sin theta), ...) independently of the library's
// division-free one.

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "kinetune/models/euler_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/models/integrator_registry.h"
#ifdef KINETUNE_WITH_CVODE
#include "kinetune/models/cvode_integrator.h"
#endif

namespace kinetune::models {
namespace {

// In long double, so that the formula's cancellation (sin theta' - sin theta for small
// Omega dt) costs digits the double result does not have.
Pose<double> TextbookArc(const Pose<double>& q, const Twist<double>& u, double dt) {
  if (u.omega == 0.0) {
    return {q.x + u.v * dt * std::cos(q.theta), q.y + u.v * dt * std::sin(q.theta), q.theta};
  }
  const long double th0 = q.theta;
  const long double theta = th0 + static_cast<long double>(u.omega) * dt;
  const long double r = static_cast<long double>(u.v) / u.omega;
  return {static_cast<double>(q.x + r * (std::sin(theta) - std::sin(th0))),
          static_cast<double>(q.y - r * (std::cos(theta) - std::cos(th0))),
          static_cast<double>(theta)};
}

// Second-order expansion of the arc in Omega, for Omega dt so small that even long double
// cancels: error O(V Omega^3 dt^4).
Pose<double> ArcSeries(const Pose<double>& q, const Twist<double>& u, double dt) {
  const double c = std::cos(q.theta), s = std::sin(q.theta);
  const double a = u.v * dt, b = u.v * u.omega * dt * dt / 2,
               e = u.v * u.omega * u.omega * dt * dt * dt / 6;
  return {q.x + a * c - b * s - e * c, q.y + a * s + b * c - e * s, q.theta + u.omega * dt};
}

double PositionDistance(const Pose<double>& a, const Pose<double>& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

// Integrates a constant twist over `duration` in `steps` samples.
Pose<double> Integrate(const Integrator<double>& integrator, Pose<double> q, Twist<double> u,
                       double duration, int steps) {
  const double dt = duration / steps;
  for (int i = 0; i < steps; ++i) q = integrator.Advance(q, u, dt);
  return q;
}

// Distance from the arc below which an integrator counts as exact: round-off for the
// formulas; for CVODE (default options) its tolerance, since its error is set by rtol/atol and
// not by dt (measured: ~1e-10 over the 3.2 m path below).
template <typename I>
constexpr double kExactnessFloor = 1e-13;
#ifdef KINETUNE_WITH_CVODE
template <>
constexpr double kExactnessFloor<CvodeIntegrator> = 1e-9;
#endif

template <typename I>
class IntegratorConformance : public ::testing::Test {
 protected:
  I integrator;
};
using Integrators = ::testing::Types<EulerIntegrator<double>, ExactZohIntegrator<double>
#ifdef KINETUNE_WITH_CVODE
                                     ,
                                     CvodeIntegrator
#endif
                                     >;
TYPED_TEST_SUITE(IntegratorConformance, Integrators);

TYPED_TEST(IntegratorConformance, StraightLineWhenOmegaIsZeroIsExact) {
  const Pose<double> q{0.3, -0.2, 0.7};
  const Pose<double> next = this->integrator.Advance(q, {0.4, 0.0}, 0.5);
  EXPECT_DOUBLE_EQ(next.x, 0.3 + 0.2 * std::cos(0.7));
  EXPECT_DOUBLE_EQ(next.y, -0.2 + 0.2 * std::sin(0.7));
  EXPECT_EQ(next.theta, 0.7);
}

TYPED_TEST(IntegratorConformance, HeadingIsIntegratedExactlyAndNeverWrapped) {
  Pose<double> q{0, 0, 3.0};
  for (int i = 0; i < 10; ++i) q = this->integrator.Advance(q, {0.1, 1.0}, 0.5);
  EXPECT_NEAR(q.theta, 8.0, 1e-14);  // beyond pi: not wrapped
}

TYPED_TEST(IntegratorConformance, ConvergesToTheArcAsDtShrinks) {
  const Pose<double> q0{1.0, 2.0, 0.3};
  const Twist<double> u{0.8, 0.6};
  const Pose<double> exact = TextbookArc(q0, u, 4.0);
  const double coarse = PositionDistance(Integrate(this->integrator, q0, u, 4.0, 100), exact);
  const double fine = PositionDistance(Integrate(this->integrator, q0, u, 4.0, 1000), exact);
  EXPECT_LT(fine, coarse * 0.11 + kExactnessFloor<TypeParam>);  // at least first order
}

TYPED_TEST(IntegratorConformance, NonFiniteInputPropagatesInsteadOfHanging) {
  const Pose<double> next =
      this->integrator.Advance({0, 0, 0}, {std::numeric_limits<double>::quiet_NaN(), 0.1}, 0.5);
  EXPECT_TRUE(std::isnan(next.x));
}

TEST(ExactZoh, MatchesTheTextbookArc) {
  const ExactZohIntegrator<double> arc;
  for (double omega : {-2.0, -0.3, 1e-3, 0.1, 0.7, 3.0}) {
    for (double theta : {-2.5, 0.0, 1.2, 7.0}) {
      const Pose<double> q{0.5, -1.0, theta};
      const Twist<double> u{0.35, omega};
      const Pose<double> expected = TextbookArc(q, u, 0.5);
      const Pose<double> got = arc.Advance(q, u, 0.5);
      EXPECT_NEAR(got.x, expected.x, 1e-15) << omega << " " << theta;
      EXPECT_NEAR(got.y, expected.y, 1e-15) << omega << " " << theta;
      EXPECT_NEAR(got.theta, expected.theta, 1e-15);
    }
  }
}

TEST(ExactZoh, FullTurnReturnsToTheStart) {
  const ExactZohIntegrator<double> arc;
  const Pose<double> q{0.2, 0.4, 0.9};
  const Pose<double> back = arc.Advance(q, {1.0, 2 * std::numbers::pi}, 1.0);
  EXPECT_NEAR(back.x, q.x, 1e-15);
  EXPECT_NEAR(back.y, q.y, 1e-15);
}

TEST(ExactZoh, ContinuousThroughOmegaZero) {
  // Where the textbook formula divides ~0 by ~0, the series branch must agree with the arc on
  // either side of the switch (|Omega dt / 2| = 1e-4).
  const ExactZohIntegrator<double> arc;
  const Pose<double> q{0, 0, 0.4};
  for (double omega : {1e-300, 1e-12, 1e-8, 1e-5, 1.999e-4, 2.001e-4, 1e-3}) {
    const Pose<double> got = arc.Advance(q, {0.3, omega}, 1.0);
    const Pose<double> expected =
        omega < 1e-4 ? ArcSeries(q, {0.3, omega}, 1.0) : TextbookArc(q, {0.3, omega}, 1.0);
    EXPECT_NEAR(got.x, expected.x, 2e-16) << omega;
    EXPECT_NEAR(got.y, expected.y, 2e-16) << omega;
  }
  const Pose<double> straight = arc.Advance(q, {0.3, 0.0}, 1.0);
  EXPECT_DOUBLE_EQ(straight.x, 0.3 * std::cos(0.4));
  EXPECT_DOUBLE_EQ(straight.y, 0.3 * std::sin(0.4));
}

TEST(ExactZoh, SincSeriesMatchesSinOverA) {
  for (double a : {1e-5, 5e-5, 9.99e-5}) EXPECT_DOUBLE_EQ(Sinc(a), std::sin(a) / a);
  EXPECT_EQ(Sinc(0.0), 1.0);
}

TEST(Euler, OneStepErrorIsSecondOrder) {
  const EulerIntegrator<double> euler;
  const Pose<double> q{0.0, 0.0, 0.5};
  const Twist<double> u{0.5, 0.8};
  double previous = 0;
  for (double dt : {0.4, 0.2, 0.1, 0.05}) {
    const double error = PositionDistance(euler.Advance(q, u, dt), TextbookArc(q, u, dt));
    if (previous > 0) {
      EXPECT_NEAR(previous / error, 4.0, 0.15) << dt;  // O(dt^2)
    }
    previous = error;
  }
}

TEST(Euler, GlobalErrorHalvesWhenDtHalves) {
  const EulerIntegrator<double> euler;
  const Pose<double> q{0.0, 0.0, 0.5};
  const Twist<double> u{0.5, 0.8};
  const Pose<double> exact = TextbookArc(q, u, 5.0);
  double previous = 0;
  for (int steps : {50, 100, 200, 400}) {
    const double error = PositionDistance(Integrate(euler, q, u, 5.0, steps), exact);
    if (previous > 0) {
      EXPECT_NEAR(previous / error, 2.0, 0.05) << steps;  // O(dt)
    }
    previous = error;
  }
}

TEST(Euler, IsThePaperUpdateByHand) {
  // eq. 17-19: x += V cos(theta) dt, y += V sin(theta) dt, theta += Omega dt.
  const EulerIntegrator<double> euler;
  const Pose<double> next = euler.Advance({1.0, 2.0, 0.0}, {0.2, 0.1}, 0.5);
  EXPECT_DOUBLE_EQ(next.x, 1.1);
  EXPECT_DOUBLE_EQ(next.y, 2.0);
  EXPECT_DOUBLE_EQ(next.theta, 0.05);
}

TEST(IntegratorRegistry, ByNameAndErrorListsNames) {
  EXPECT_EQ(MakeIntegrator<double>("euler")->Name(), "euler");
  EXPECT_EQ(MakeIntegrator<double>("exact_zoh")->Name(), "exact_zoh");
  try {
    MakeIntegrator<double>("rk4");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
#ifdef KINETUNE_WITH_CVODE
    EXPECT_STREQ(e.what(), "integrator = \"rk4\"; must be one of: euler, exact_zoh, cvode");
#else
    EXPECT_STREQ(e.what(), "integrator = \"rk4\"; must be one of: euler, exact_zoh");
#endif
  }
}

}  // namespace
}  // namespace kinetune::models

// CvodeIntegrator::AdvanceWithJacobian: the CVODES forward sensitivities of one sample against
// the derivatives of the closed-form arc (written out here, in long double) and against central
// finite differences of Advance; the sensitivity right-hand side against finite differences of
// the right-hand side; failures.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "cvode_unicycle.h"
#include "kinetune/models/cvode_integrator.h"

namespace kinetune::models {
namespace {

CvodeOptions Tight(const std::string& method) {
  CvodeOptions o;
  o.method = method;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return o;
}

// d (x', y', theta') / d (x, y, theta, V, Omega) of the arc
//   x' = x + V/W (sin th' - sin th),  y' = y - V/W (cos th' - cos th),  th' = th + W dt,
// and of the straight line when W = 0.
std::array<std::array<double, 5>, 3> ArcJacobian(const Pose<double>& q, const Twist<double>& u,
                                                 double dt) {
  const long double th = q.theta, v = u.v, w = u.omega, h = dt;
  if (u.omega == 0.0) {
    const long double c = std::cos(th), s = std::sin(th);
    return {{{1, 0, static_cast<double>(-v * h * s), static_cast<double>(h * c),
              static_cast<double>(-v * h * h * s / 2)},
             {0, 1, static_cast<double>(v * h * c), static_cast<double>(h * s),
              static_cast<double>(v * h * h * c / 2)},
             {0, 0, 1, 0, dt}}};
  }
  const long double th1 = th + w * h;
  const long double ds = std::sin(th1) - std::sin(th), dc = std::cos(th1) - std::cos(th);
  return {{{1, 0, static_cast<double>(v / w * dc), static_cast<double>(ds / w),
            static_cast<double>(-v / (w * w) * ds + v / w * std::cos(th1) * h)},
           {0, 1, static_cast<double>(v / w * ds), static_cast<double>(-dc / w),
            static_cast<double>(v / (w * w) * dc + v / w * std::sin(th1) * h)},
           {0, 0, 1, 0, dt}}};
}

double Entry(const StepJacobian& j, int r, int c) {
  return c < 3 ? j.d_pose[r][c] : j.d_twist[r][c - 3];
}

class CvodeSensitivity : public ::testing::TestWithParam<std::string> {};

TEST_P(CvodeSensitivity, MatchesTheArcsDerivatives) {
  const CvodeIntegrator cvode(Tight(GetParam()));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose<double> q{3 * unit(rng), 3 * unit(rng), 6 * unit(rng)};
    Twist<double> u{0.6 * unit(rng), 3 * unit(rng)};
    if (std::abs(u.omega) < 0.05) u.omega = 0.05;  // the textbook form cancels near 0
    const double dt = 0.05 + 0.45 * (0.5 + 0.5 * unit(rng));
    StepJacobian j;
    const Pose<double> next = cvode.AdvanceWithJacobian(q, u, dt, &j);
    const Pose<double> plain = cvode.Advance(q, u, dt);
    // The sensitivities take part in the error test, so the step sequence (and the value's
    // last digits) differ from the plain Advance's; both are within tolerance of the arc.
    EXPECT_NEAR(next.x, plain.x, 1e-10);
    EXPECT_NEAR(next.y, plain.y, 1e-10);
    const auto exact = ArcJacobian(q, u, dt);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 5; ++c) worst = std::max(worst, std::abs(Entry(j, r, c) - exact[r][c]));
    }
  }
  std::printf("%s: largest |Jacobian entry - arc's| over 200 samples = %.3g\n",
              GetParam().c_str(), worst);
  EXPECT_LT(worst, 1e-9) << "measured ~1e-12";
  EXPECT_EQ(cvode.Stats().failures, 0);
}

TEST_P(CvodeSensitivity, StraightLineAtOmegaZero) {
  const CvodeIntegrator cvode(Tight(GetParam()));
  const Pose<double> q{0.3, -0.2, 0.7};
  const Twist<double> u{0.4, 0.0};
  StepJacobian j;
  cvode.AdvanceWithJacobian(q, u, 0.5, &j);
  const auto exact = ArcJacobian(q, u, 0.5);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 5; ++c) EXPECT_NEAR(Entry(j, r, c), exact[r][c], 1e-11) << r << c;
  }
}

TEST_P(CvodeSensitivity, MatchesFiniteDifferencesOfAdvance) {
  // Independent of any formula: central differences of the integrator itself.
  const CvodeIntegrator cvode(Tight(GetParam()));
  const Pose<double> q{0.9, 0.4, 2.2};
  const Twist<double> u{0.35, -1.3};
  const double dt = 0.5;
  StepJacobian j;
  cvode.AdvanceWithJacobian(q, u, dt, &j);
  const double h = 1e-5;
  for (int c = 0; c < 5; ++c) {
    double in_plus[5] = {q.x, q.y, q.theta, u.v, u.omega};
    double in_minus[5] = {q.x, q.y, q.theta, u.v, u.omega};
    in_plus[c] += h;
    in_minus[c] -= h;
    const Pose<double> p =
        cvode.Advance({in_plus[0], in_plus[1], in_plus[2]}, {in_plus[3], in_plus[4]}, dt);
    const Pose<double> m =
        cvode.Advance({in_minus[0], in_minus[1], in_minus[2]}, {in_minus[3], in_minus[4]}, dt);
    const double fd[3] = {(p.x - m.x) / (2 * h), (p.y - m.y) / (2 * h),
                          (p.theta - m.theta) / (2 * h)};
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(Entry(j, r, c), fd[r], 1e-6) << r << "," << c;
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, CvodeSensitivity, ::testing::Values("adams", "bdf"));

TEST(CvodeSensitivityRhs, MatchesFiniteDifferencesOfTheRhs) {
  // s' = (df/dd) s + df/dp: with s = 0 it is df/dp, which central differences of f in p check;
  // the (df/dd) s part is the Jacobian already checked in cvode_integrator_test.cc.
  const double d[3] = {0.1, -0.05, 0.3};
  const double start = 0.8;
  const Twist<double> u{0.45, 0.7};
  const double zero[3] = {0, 0, 0};
  const double h = 1e-6;
  for (int p = 0; p < internal::kNumStepParameters; ++p) {
    double sdot[3];
    internal::UnicycleSensitivityRhs(start, u, d, p, zero, sdot);
    double start_p = start, start_m = start;
    Twist<double> up = u, um = u;
    double* plus = p == internal::kStartHeading ? &start_p
                   : p == internal::kSpeed      ? &up.v
                                                : &up.omega;
    double* minus = p == internal::kStartHeading ? &start_m
                    : p == internal::kSpeed      ? &um.v
                                                 : &um.omega;
    *plus += h;
    *minus -= h;
    double fp[3], fm[3];
    internal::UnicycleDisplacementRhs(start_p, up, d, fp);
    internal::UnicycleDisplacementRhs(start_m, um, d, fm);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(sdot[i], (fp[i] - fm[i]) / (2 * h), 1e-9) << p << i;
  }
  // And the (df/dd) s part for s = e_theta.
  const double e_theta[3] = {0, 0, 1};
  double sdot[3];
  internal::UnicycleSensitivityRhs(start, u, d, internal::kTurnRate, e_theta, sdot);
  double jac[3][3];
  internal::UnicycleDisplacementJacobian(start, u, d, jac);
  EXPECT_DOUBLE_EQ(sdot[0], jac[0][2]);
  EXPECT_DOUBLE_EQ(sdot[1], jac[1][2]);
  EXPECT_DOUBLE_EQ(sdot[2], 1.0);
}

TEST(CvodeSensitivity, FailuresGiveNanJacobians) {
  const CvodeIntegrator cvode;
  StepJacobian j;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(cvode.AdvanceWithJacobian({0, 0, 0}, {nan, 0.1}, 0.5, &j).x));
  EXPECT_TRUE(std::isnan(j.d_pose[0][2]) && std::isnan(j.d_twist[1][1]));
  CvodeOptions starved;
  starved.max_steps = 1;
  const CvodeIntegrator tiny(starved);
  EXPECT_TRUE(std::isnan(tiny.AdvanceWithJacobian({0, 0, 0}, {0.3, 0.4}, 0.5, &j).x));
  EXPECT_TRUE(std::isnan(j.d_twist[0][0]));
  EXPECT_NE(tiny.Stats().first_failure.find("CV_TOO_MUCH_WORK"), std::string::npos);
  // Huge turn rate: CVODE's unresolved "success" is caught here too.
  EXPECT_TRUE(std::isnan(cvode.AdvanceWithJacobian({0, 0, 0}, {0.0, 5.6e300}, 0.5, &j).x));
  EXPECT_TRUE(std::isnan(j.d_pose[1][2]));
}

TEST(CvodeSensitivity, ZeroDtIsTheIdentity) {
  const CvodeIntegrator cvode;
  StepJacobian j;
  cvode.AdvanceWithJacobian({0.1, 0.2, 0.3}, {0.3, 0.4}, 0.0, &j);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(j.d_pose[r][c], r == c ? 1.0 : 0.0);
    EXPECT_EQ(j.d_twist[r][0], 0.0);
    EXPECT_EQ(j.d_twist[r][1], 0.0);
  }
}

TEST(CvodeSensitivity, SensitivityWorkspacesArePooledApart) {
  const CvodeIntegrator cvode;
  EXPECT_EQ(cvode.Stats().workspaces, 1);  // the plain one made by the constructor
  StepJacobian j;
  cvode.AdvanceWithJacobian({0, 0, 0}, {0.3, 0.4}, 0.5, &j);
  cvode.AdvanceWithJacobian({0, 0, 0}, {0.3, 0.4}, 0.5, &j);
  cvode.Advance({0, 0, 0}, {0.3, 0.4}, 0.5);
  EXPECT_EQ(cvode.Stats().workspaces, 2);  // one of each kind, reused
}

}  // namespace
}  // namespace kinetune::models

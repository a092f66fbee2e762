// CvodeIntegrator on single samples: options, agreement with the closed-form arc (computed here
// in long double in its textbook form, independently of the library's ExactZohIntegrator),
// the analytic Jacobian against finite differences, and the failure paths. The conformance
// properties shared by every integrator run in tests/models/integrators_test.cc.

#include "kinetune/models/cvode_integrator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

#include "cvode_unicycle.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/models/integrator_registry.h"

namespace kinetune::models {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// x + V/Omega (sin theta' - sin theta), y - V/Omega (cos theta' - cos theta), in long double.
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

double MaxAbsDifference(const Pose<double>& a, const Pose<double>& b) {
  return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.theta - b.theta)});
}

CvodeOptions Tight(const std::string& method) {
  CvodeOptions o;
  o.method = method;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return o;
}

std::string InvalidMessage(const CvodeOptions& o) {
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  try {
    CvodeIntegrator integrator(o);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(why, e.what());  // the constructor throws exactly IsValid's message
  }
  return why;
}

TEST(CvodeOptions, DefaultsAreValidAndSensible) {
  const CvodeOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  EXPECT_EQ(o.method, "adams");
  EXPECT_EQ(o.rtol, 1e-10);
  EXPECT_EQ(o.atol, 1e-12);
  CvodeOptions bdf;
  bdf.method = "bdf";
  EXPECT_TRUE(bdf.IsValid(nullptr));
}

TEST(CvodeOptions, EachInvalidFieldIsNamed) {
  CvodeOptions o;
  o.method = "rk45";
  EXPECT_EQ(InvalidMessage(o), "CvodeOptions::method = \"rk45\"; must be one of: adams, bdf");
  o = {};
  o.rtol = 0;
  EXPECT_EQ(InvalidMessage(o),
            "CvodeOptions::rtol = 0; must be in [1e-15, 0.01] (tighter than 1e-15 is below "
            "double resolution)");
  o.rtol = 1e-20;  // the "impossible tolerance"
  EXPECT_NE(InvalidMessage(o).find("CvodeOptions::rtol = 1e-20; must be in [1e-15, 0.01]"),
            std::string::npos);
  o.rtol = kNan;
  EXPECT_NE(InvalidMessage(o).find("CvodeOptions::rtol = nan"), std::string::npos);
  o.rtol = 0.5;
  EXPECT_NE(InvalidMessage(o).find("CvodeOptions::rtol = 0.5"), std::string::npos);
  o = {};
  o.atol = 0;
  EXPECT_EQ(InvalidMessage(o), "CvodeOptions::atol = 0; must be in (0, 1]");
  o.atol = -1e-9;
  EXPECT_EQ(InvalidMessage(o), "CvodeOptions::atol = -1e-09; must be in (0, 1]");
  o.atol = std::numeric_limits<double>::infinity();
  EXPECT_EQ(InvalidMessage(o), "CvodeOptions::atol = inf; must be in (0, 1]");
  o = {};
  o.max_steps = 0;
  EXPECT_EQ(InvalidMessage(o), "CvodeOptions::max_steps = 0; must be >= 1");
  o = {};
  o.method = "bdf";
  o.max_order = 6;
  EXPECT_EQ(InvalidMessage(o),
            "CvodeOptions::max_order = 6; must be in [0, 5] for method \"bdf\" (0 = CVODE's "
            "default)");
  o.method = "adams";
  EXPECT_TRUE(o.IsValid(nullptr));
  o.max_order = -1;
  EXPECT_NE(InvalidMessage(o).find("CvodeOptions::max_order = -1"), std::string::npos);
}

TEST(CvodeRhs, JacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 20; ++trial) {
    const double start_theta = u(rng);
    const Twist<double> twist{u(rng), u(rng)};
    const double d[3] = {u(rng) * 0.1, u(rng) * 0.1, u(rng) * 0.5};
    double jac[3][3];
    internal::UnicycleDisplacementJacobian(start_theta, twist, d, jac);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      double plus[3] = {d[0], d[1], d[2]};
      double minus[3] = {d[0], d[1], d[2]};
      plus[j] += h;
      minus[j] -= h;
      double fp[3], fm[3];
      internal::UnicycleDisplacementRhs(start_theta, twist, plus, fp);
      internal::UnicycleDisplacementRhs(start_theta, twist, minus, fm);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(jac[i][j], (fp[i] - fm[i]) / (2 * h), 1e-8) << i << "," << j;
      }
    }
  }
  // And the right-hand side is eq. 11-13 at the absolute heading.
  double f[3];
  const double d[3] = {5.0, -7.0, 0.25};
  internal::UnicycleDisplacementRhs(1.0, {0.3, -0.4}, d, f);
  EXPECT_DOUBLE_EQ(f[0], 0.3 * std::cos(1.25));
  EXPECT_DOUBLE_EQ(f[1], 0.3 * std::sin(1.25));
  EXPECT_EQ(f[2], -0.4);
}

// The agreement check asked of CVODE: random speeds, turn rates, headings, positions and sample
// lengths; at rtol 1e-12 both methods land on the arc to better than 1e-8 (measured: a few
// 1e-13).
class CvodeAgreement : public ::testing::TestWithParam<std::string> {};

TEST_P(CvodeAgreement, SingleSamplesMatchTheArc) {
  const CvodeIntegrator cvode(Tight(GetParam()));
  const ExactZohIntegrator<double> arc;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> unit(-1, 1);
  double worst_textbook = 0;
  double worst_library = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Pose<double> q{5 * unit(rng), 5 * unit(rng), 10 * unit(rng)};
    const Twist<double> u{0.6 * unit(rng), 3 * unit(rng)};
    const double dt = 0.05 + 0.45 * (0.5 + 0.5 * unit(rng));
    const Pose<double> got = cvode.Advance(q, u, dt);
    worst_textbook = std::max(worst_textbook, MaxAbsDifference(got, TextbookArc(q, u, dt)));
    worst_library = std::max(worst_library, MaxAbsDifference(got, arc.Advance(q, u, dt)));
  }
  EXPECT_LT(worst_textbook, 1e-8);
  EXPECT_LT(worst_library, 1e-8);
  // The tolerance is what controls the error: far tighter than the 1e-8 requirement.
  EXPECT_LT(worst_textbook, 1e-11) << "rtol 1e-12 should give ~1e-13";
  RecordProperty("worst_pose_error", std::to_string(worst_textbook));
  EXPECT_EQ(cvode.Stats().failures, 0);
}

TEST_P(CvodeAgreement, ManyTurnsInOneSample) {
  // Omega dt = 10 rad: more than a full circle inside one sample.
  const CvodeIntegrator cvode(Tight(GetParam()));
  const Pose<double> q{0.5, -0.5, 0.2};
  const Twist<double> u{0.4, 20.0};
  EXPECT_LT(MaxAbsDifference(cvode.Advance(q, u, 0.5), TextbookArc(q, u, 0.5)), 1e-10);
}

TEST_P(CvodeAgreement, LongHorizonConstantTwistStaysOnTheCircle) {
  // 2000 samples (1000 s, ~16 laps) of a constant twist compose into one arc; the error of
  // the restarted integration grows at most linearly (measured: ~1e-11).
  const CvodeIntegrator cvode(Tight(GetParam()));
  const Pose<double> q0{1.0, 0.0, std::numbers::pi / 2};
  const Twist<double> u{0.1, 0.1};
  Pose<double> q = q0;
  for (int k = 0; k < 2000; ++k) q = cvode.Advance(q, u, 0.5);
  EXPECT_LT(MaxAbsDifference(q, TextbookArc(q0, u, 1000.0)), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Methods, CvodeAgreement, ::testing::Values("adams", "bdf"));

TEST(CvodeIntegrator, TighterToleranceGivesSmallerError) {
  // The error follows the tolerance (it is not a fixed-accuracy formula in disguise).
  const Pose<double> q{0.2, 0.3, 0.4};
  const Twist<double> u{0.5, 1.7};
  const Pose<double> exact = TextbookArc(q, u, 0.5);
  double previous = std::numeric_limits<double>::infinity();
  for (double rtol : {1e-4, 1e-7, 1e-10}) {
    CvodeOptions o;
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    const double error = MaxAbsDifference(CvodeIntegrator(o).Advance(q, u, 0.5), exact);
    EXPECT_LT(error, previous) << rtol;
    EXPECT_LT(error, 100 * rtol) << rtol;
    previous = error;
  }
  EXPECT_GT(
      MaxAbsDifference(CvodeIntegrator(CvodeOptions{.rtol = 1e-4, .atol = 1e-6}).Advance(q, u, 0.5),
                       exact),
      1e-12);  // a loose tolerance is visibly inexact: the oracle can tell them apart
}

TEST(CvodeIntegrator, ZeroDtIsTheIdentityAndNegativeDtFails) {
  const CvodeIntegrator cvode;
  const Pose<double> q{0.1, 0.2, 0.3};
  const Pose<double> same = cvode.Advance(q, {0.5, 0.5}, 0.0);
  EXPECT_EQ(same.x, q.x);
  EXPECT_EQ(same.y, q.y);
  EXPECT_EQ(same.theta, q.theta);
  EXPECT_TRUE(std::isnan(cvode.Advance(q, {0.5, 0.5}, -0.5).x));
  EXPECT_NE(cvode.Stats().last_failure.find("dt_s < 0"), std::string::npos);
}

TEST(CvodeIntegrator, NonFiniteInputGivesNanAndSaysWhy) {
  const CvodeIntegrator cvode;
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [q, u, dt] :
       {std::tuple{Pose<double>{kNan, 0, 0}, Twist<double>{0.1, 0.1}, 0.5},
        std::tuple{Pose<double>{0, 0, inf}, Twist<double>{0.1, 0.1}, 0.5},
        std::tuple{Pose<double>{0, 0, 0}, Twist<double>{0.1, kNan}, 0.5},
        std::tuple{Pose<double>{0, 0, 0}, Twist<double>{-inf, 0.1}, 0.5},
        std::tuple{Pose<double>{0, 0, 0}, Twist<double>{0.1, 0.1}, kNan}}) {
    const Pose<double> next = cvode.Advance(q, u, dt);
    EXPECT_TRUE(std::isnan(next.x) && std::isnan(next.y) && std::isnan(next.theta));
  }
  const CvodeStats stats = cvode.Stats();
  EXPECT_EQ(stats.failures, 5);
  EXPECT_NE(stats.last_failure.find("non-finite input"), std::string::npos) << stats.last_failure;
  // Still usable afterwards.
  EXPECT_FALSE(std::isnan(cvode.Advance({0, 0, 0}, {0.1, 0.1}, 0.5).x));
}

TEST(CvodeIntegrator, TooMuchWorkIsAFailureNotAWrongNumber) {
  // One internal step cannot reach the end of the sample: CVODE stops with CV_TOO_MUCH_WORK,
  // which must come out as NaN (J = +infinity), never as the pose where it stopped.
  CvodeOptions o;
  o.max_steps = 1;
  const CvodeIntegrator cvode(o);
  const Pose<double> next = cvode.Advance({0.1, 0.2, 0.3}, {0.5, 1.0}, 0.5);
  EXPECT_TRUE(std::isnan(next.x) && std::isnan(next.y) && std::isnan(next.theta));
  const CvodeStats stats = cvode.Stats();
  EXPECT_EQ(stats.failures, 1);
  EXPECT_NE(stats.last_failure.find("CVode returned CV_TOO_MUCH_WORK"), std::string::npos)
      << stats.last_failure;
  EXPECT_NE(stats.last_failure.find("mxstep"), std::string::npos)  // CVODE's own words
      << stats.last_failure;
  // The same sample with a budget CVODE can meet succeeds.
  CvodeOptions generous;
  generous.max_steps = 100000;
  EXPECT_FALSE(std::isnan(CvodeIntegrator(generous).Advance({0.1, 0.2, 0.3}, {0.5, 1.0}, 0.5).x));
}

TEST(CvodeIntegrator, AnUnresolvedSampleIsAFailureNotASilentWrongNumber) {
  // |Omega| dt ~ 3e300 rad: CVODE 6.4 returns CV_TSTOP_RETURN with the heading unchanged. The
  // solution's invariants (d_theta = Omega dt, chord <= |V| dt) expose it.
  const CvodeIntegrator cvode;
  const Pose<double> next = cvode.Advance({0.7, -0.02, 1.5}, {0.0, -5.6e300}, 0.5);
  EXPECT_TRUE(std::isnan(next.x) && std::isnan(next.y) && std::isnan(next.theta));
  const CvodeStats stats = cvode.Stats();
  EXPECT_EQ(stats.failures, 1);
  EXPECT_NE(stats.first_failure.find("not resolved"), std::string::npos) << stats.first_failure;
  // Large but resolvable turns are not flagged: 1000 rad in one sample.
  CvodeOptions o = Tight("adams");
  const Pose<double> q{0.0, 0.0, 0.0};
  const Twist<double> fast{0.3, 2000.0};
  EXPECT_LT(MaxAbsDifference(CvodeIntegrator(o).Advance(q, fast, 0.5), TextbookArc(q, fast, 0.5)),
            1e-9);
}

TEST(CvodeIntegrator, RecoversAfterAFailure) {
  // A failing sample (tiny step budget on a long sample) followed by normal ones on the same
  // object and workspace.
  CvodeOptions o = Tight("adams");
  o.max_steps = 60;
  const CvodeIntegrator cvode(o);
  const Pose<double> q{0.1, 0.2, 0.3};
  const Twist<double> u{0.5, 1.0};
  EXPECT_TRUE(std::isnan(cvode.Advance(q, u, 5000.0).x));  // 800 turns in 60 steps: no
  const Pose<double> next = cvode.Advance(q, u, 0.5);
  EXPECT_LT(MaxAbsDifference(next, TextbookArc(q, u, 0.5)), 1e-10);
  EXPECT_EQ(cvode.Stats().failures, 1);
  EXPECT_EQ(cvode.Stats().workspaces, 1);
}

TEST(CvodeIntegrator, CountsItsWork) {
  const CvodeIntegrator cvode;
  for (int k = 0; k < 10; ++k) cvode.Advance({0, 0, 0}, {0.3, 0.5}, 0.5);
  const CvodeStats stats = cvode.Stats();
  EXPECT_EQ(stats.advances, 10);
  EXPECT_EQ(stats.failures, 0);
  EXPECT_GE(stats.steps, 10 * 5);  // a restarted multistep method needs several steps
  EXPECT_GE(stats.rhs_evaluations, stats.steps);
  EXPECT_EQ(stats.workspaces, 1);
  EXPECT_TRUE(stats.last_failure.empty());
}

TEST(CvodeRegistry, ByNameForDoubleOnly) {
  const auto integrator = MakeIntegrator<double>("cvode");
  EXPECT_EQ(integrator->Name(), "cvode");
  const auto* cvode = dynamic_cast<const CvodeIntegrator*>(integrator.get());
  ASSERT_NE(cvode, nullptr);
  EXPECT_EQ(cvode->options().rtol, CvodeOptions{}.rtol);
  const auto names = IntegratorNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "cvode"), names.end());
  try {
    MakeIntegrator<long double>("cvode");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "the cvode integrator works on double only");
  }
}

}  // namespace
}  // namespace kinetune::models

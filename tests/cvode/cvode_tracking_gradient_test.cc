// The exact continuous-time derivatives through TrackingProblem (integrator "cvode"): the reverse
// pass and the forward sensitivities of toolbox/problem/rollout_derivatives.h chained through
// CVODES' step Jacobians. Oracles: central finite differences of J under CVODE itself (the
// acceptance check, relative error below 1e-5), and the closed-form arc's derivatives (integrator
// exact_zoh, the same continuous robot solved in closed form) on the same weights. Also: J
// bit-identical to Evaluate, the residual Jacobian against the gradient and the arc, failures, and
// concurrent evaluation giving the serial numbers bit for bit.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "kinetune/models/cvode_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {
namespace {

using models::CvodeIntegrator;
using models::CvodeOptions;

CvodeOptions Tight() {
  CvodeOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return o;
}

CaseConfig Case(const std::string& name, const std::string& controller) {
  CaseConfig c = PresetCase(name);
  c.controller.kind = ControllerKindNamed(controller);
  return c;
}

TrackingProblem ProblemWith(const CaseConfig& c,
                            std::shared_ptr<const models::Integrator<double>> integrator,
                            TrackingProblemOptions options = {}) {
  return TrackingProblem({{c.name,
                           BuildClosedLoop<double>(c, nullptr,
                                                   {.integrator = std::move(integrator)}),
                           1.0}},
                         options);
}

struct Point {
  std::string controller;
  std::vector<double> w;
  // False where J is far from smooth on a finite-difference stencil (a lively, error-amplifying
  // loop, or a kink such as a heading-error wrap within w +- 2h): there differences measure that,
  // not the derivative (the lively point: 0.2 - 1 relative with the rule below, 1e-5 with the
  // two-point rule at h = 1e-5, measured), and only the arc's exact derivative is an oracle.
  bool smooth = true;
};

// Kanayama's gains, the reference data's test vector scaled by 0.2 (a well-conditioned loop),
// and a second, livelier MLP point.
std::vector<Point> Points() {
  std::vector<double> scaled(189), lively(189);
  for (int i = 0; i < 189; ++i) {
    scaled[i] = 0.2 * 0.5 * std::sin(0.37 * i + 0.1);
    lively[i] = 0.35 * std::cos(0.61 * i + 0.4);
  }
  return {{"kanayama", {1.0, 4.0, 2.0}}, {"mlp", scaled}, {"mlp", lively, false}};
}

// Fourth-order central differences, (-J(w + 2h) + 8 J(w + h) - 8 J(w - h) + J(w - 2h)) / (12 h),
// h = 1e-4: about 1e-10 of the gradient where J is smooth (measured), a far sharper oracle than
// the two-point rule (1e-8 there).
std::vector<double> CentralDifferences(const TrackingProblem& problem, std::vector<double> w,
                                       double h) {
  std::vector<double> g(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double wi = w[i];
    double f[4];
    const double offsets[4] = {2 * h, h, -h, -2 * h};
    for (int s = 0; s < 4; ++s) {
      w[i] = wi + offsets[s];
      f[s] = problem.Evaluate(w);
    }
    w[i] = wi;
    g[i] = (-f[0] + 8 * f[1] - 8 * f[2] + f[3]) / (12 * h);
  }
  return g;
}

double RelativeError(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0, norm = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff += (a[i] - b[i]) * (a[i] - b[i]);
    norm += b[i] * b[i];
  }
  return std::sqrt(diff / norm);
}

class CvodeTrackingGradient : public ::testing::TestWithParam<std::string> {};

TEST_P(CvodeTrackingGradient, MatchesFiniteDifferencesAndTheArc) {
  const auto cvode = std::make_shared<CvodeIntegrator>(Tight());
  for (const Point& p : Points()) {
    const CaseConfig c = Case(GetParam(), p.controller);
    const TrackingProblem problem = ProblemWith(c, cvode);
    const TrackingProblem arc =
        ProblemWith(c, std::make_shared<models::ExactZohIntegrator<double>>());
    ASSERT_TRUE(problem.HasGradient()) << problem.GradientUnsupportedReason();
    std::vector<double> g(p.w.size()), g_arc(p.w.size());
    const double j = problem.EvaluateWithGradient(p.w, g);
    const double j_arc = arc.EvaluateWithGradient(p.w, g_arc);
    EXPECT_EQ(j, problem.Evaluate(p.w));  // bit-identical, as the contract says
    EXPECT_NEAR(j, j_arc, 1e-9 * j_arc);
    const double vs_fd =
        p.smooth ? RelativeError(g, CentralDifferences(problem, p.w, 1e-4)) : std::nan("");
    const double vs_arc = RelativeError(g, g_arc);
    if (p.smooth) {
      EXPECT_LT(vs_fd, 1e-5) << GetParam() << " " << p.controller;
    }
    EXPECT_LT(vs_arc, 1e-7) << GetParam() << " " << p.controller;
    std::printf("%s %s (J %.6g): |g - g_fd| / |g_fd| = %.3g, |g - g_arc| / |g_arc| = %.3g\n",
                GetParam().c_str(), p.controller.c_str(), j, vs_fd, vs_arc);
  }
  EXPECT_EQ(cvode->Stats().failures, 0);
}

TEST_P(CvodeTrackingGradient, RegistryCvodeHasTheGradient) {
  // The registry's "cvode" (default tolerances, rtol 1e-10), as a config selects it.
  CaseConfig c = Case(GetParam(), "mlp");
  c.integrator = "cvode";
  const TrackingProblem problem(c);
  CaseConfig ce = c;
  ce.integrator = "exact_zoh";
  const TrackingProblem arc(ce);
  ASSERT_TRUE(problem.HasGradient());
  ASSERT_TRUE(problem.HasResiduals());
  const std::vector<double> w = Points()[1].w;
  std::vector<double> g(w.size()), g_arc(w.size());
  EXPECT_EQ(problem.EvaluateWithGradient(w, g), problem.Evaluate(w));
  arc.EvaluateWithGradient(w, g_arc);
  const double vs_arc = RelativeError(g, g_arc);
  std::printf("%s registry cvode: |g - g_arc| / |g_arc| = %.3g\n", GetParam().c_str(), vs_arc);
  EXPECT_LT(vs_arc, 1e-6);
  EXPECT_LT(RelativeError(g, CentralDifferences(problem, w, 1e-4)), 1e-5);
}

TEST_P(CvodeTrackingGradient, ResidualJacobianMatchesTheGradientAndTheArc) {
  const auto cvode = std::make_shared<CvodeIntegrator>(Tight());
  const CaseConfig c = Case(GetParam(), "mlp");
  const TrackingProblem problem = ProblemWith(c, cvode);
  const TrackingProblem arc =
      ProblemWith(c, std::make_shared<models::ExactZohIntegrator<double>>());
  const std::vector<double> w = Points()[2].w;
  const int m = problem.NumResiduals();
  const int n = problem.Dimension();
  std::vector<double> r(m), jac(static_cast<std::size_t>(m) * n);
  std::vector<double> r_arc(m), jac_arc(static_cast<std::size_t>(m) * n);
  ASSERT_TRUE(problem.EvaluateResiduals(w, r, jac));
  ASSERT_TRUE(arc.EvaluateResiduals(w, r_arc, jac_arc));
  // sum r^2 = J, and (residuals only) the same residuals without the sensitivity solves.
  double sum = 0;
  for (double v : r) sum += v * v;
  EXPECT_NEAR(sum, problem.Evaluate(w), 1e-13 * sum);
  std::vector<double> r_only(m);
  ASSERT_TRUE(problem.EvaluateResiduals(w, r_only, {}));
  EXPECT_EQ(r_only, r);
  // grad J = 2 Jac^T r: the forward pass against the reverse pass.
  std::vector<double> from_jacobian(n, 0.0), g(n);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j)
      from_jacobian[j] += 2 * jac[static_cast<std::size_t>(i) * n + j] * r[i];
  }
  problem.EvaluateWithGradient(w, g);
  EXPECT_LT(RelativeError(from_jacobian, g), 1e-11);
  // Entry by entry against the arc's Jacobian.
  double worst = 0, largest = 0;
  for (std::size_t i = 0; i < jac.size(); ++i) {
    worst = std::max(worst, std::abs(jac[i] - jac_arc[i]));
    largest = std::max(largest, std::abs(jac_arc[i]));
  }
  std::printf("%s: max |Jac - Jac_arc| = %.3g (largest entry %.3g)\n", GetParam().c_str(), worst,
              largest);
  EXPECT_LT(worst, 1e-8 * largest);
}

TEST_P(CvodeTrackingGradient, WheelSpeedConstraintsMatchTheArc) {
  const auto cvode = std::make_shared<CvodeIntegrator>(Tight());
  const CaseConfig c = Case(GetParam(), "mlp");
  const TrackingProblemOptions options{.wheel_speed_constraint_mps = 0.6};
  const TrackingProblem problem = ProblemWith(c, cvode, options);
  const TrackingProblem arc =
      ProblemWith(c, std::make_shared<models::ExactZohIntegrator<double>>(), options);
  const std::vector<double> w = Points()[1].w;
  const int m = problem.NumConstraints();
  const int n = problem.Dimension();
  ASSERT_GT(m, 0);
  std::vector<double> v(m), jac(static_cast<std::size_t>(m) * n);
  std::vector<double> v_arc(m), jac_arc(static_cast<std::size_t>(m) * n);
  ASSERT_TRUE(problem.EvaluateConstraints(w, v, jac));
  ASSERT_TRUE(arc.EvaluateConstraints(w, v_arc, jac_arc));
  double worst = 0, largest = 0;
  for (std::size_t i = 0; i < jac.size(); ++i) {
    worst = std::max(worst, std::abs(jac[i] - jac_arc[i]));
    largest = std::max(largest, std::abs(jac_arc[i]));
  }
  EXPECT_GT(largest, 0.0);
  EXPECT_LT(worst, 1e-8 * largest);
  for (int i = 0; i < m; ++i) EXPECT_NEAR(v[i], v_arc[i], 1e-9);
}

INSTANTIATE_TEST_SUITE_P(PaperCases, CvodeTrackingGradient,
                         ::testing::Values("paper-circle", "paper-lemniscate"));

TEST(CvodeTrackingGradient, AFailedSampleScoresInfinityWithAZeroGradient) {
  CvodeOptions starved;
  starved.max_steps = 1;
  const CaseConfig c = Case("paper-circle", "kanayama");
  const TrackingProblem problem = ProblemWith(c, std::make_shared<CvodeIntegrator>(starved));
  ASSERT_TRUE(problem.HasGradient());
  const std::vector<double> w = {1.0, 4.0, 2.0};
  std::vector<double> g(3, 7.0);
  EXPECT_TRUE(std::isinf(problem.EvaluateWithGradient(w, g)));
  EXPECT_EQ(g, std::vector<double>(3, 0.0));
  std::vector<double> r(problem.NumResiduals()), jac(r.size() * 3, 7.0);
  EXPECT_FALSE(problem.EvaluateResiduals(w, r, jac));
  EXPECT_TRUE(std::isinf(r[0]));
  EXPECT_TRUE(std::all_of(jac.begin(), jac.end(), [](double v) { return v == 0.0; }));
}

TEST(CvodeTrackingGradient, ConcurrentGradientsGiveTheSerialNumbers) {
  const auto cvode = std::make_shared<CvodeIntegrator>();
  const CaseConfig c = Case("paper-lemniscate", "mlp");
  const TrackingProblem problem = ProblemWith(c, cvode);
  std::vector<std::vector<double>> points;
  for (int p = 0; p < 4; ++p) {
    std::vector<double> w = Points()[1].w;
    for (std::size_t i = 0; i < w.size(); ++i) w[i] *= 1.0 + 0.3 * std::sin(1.7 * p + 0.2 * i);
    points.push_back(w);
  }
  const int n = problem.Dimension();
  std::vector<std::vector<double>> serial(points.size(), std::vector<double>(n + 1));
  for (std::size_t p = 0; p < points.size(); ++p) {
    serial[p][n] = problem.EvaluateWithGradient(points[p], std::span(serial[p].data(), n));
  }
  constexpr int kThreads = 3;
  std::vector<std::vector<std::vector<double>>> results(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t i = 0; i < points.size(); ++i) {
        const std::size_t p = (i + t) % points.size();  // a different order per thread
        std::vector<double> out(n + 1);
        out[n] = problem.EvaluateWithGradient(points[p], std::span(out.data(), n));
        results[t].push_back(out);
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_EQ(results[t][i], serial[(i + t) % points.size()]) << "thread " << t;
    }
  }
  EXPECT_EQ(cvode->Stats().failures, 0);
}

TEST(CvodeTrackingGradient, MixedIntegratorsInOneProblem) {
  // A design over the Euler model and the continuous robot at once: the weighted sum of both
  // cases' gradients, each against its own finite differences.
  const CaseConfig c = Case("paper-circle", "mlp");
  CaseConfig ce = c, cc = c;
  ce.integrator = "euler";
  cc.integrator = "cvode";
  const TrackingProblem both({{"euler", BuildClosedLoop<double>(ce), 1.0},
                              {"cvode", BuildClosedLoop<double>(cc), 3.0}});
  ASSERT_TRUE(both.HasGradient());
  const std::vector<double> w = Points()[1].w;
  std::vector<double> g(w.size());
  EXPECT_EQ(both.EvaluateWithGradient(w, g), both.Evaluate(w));
  EXPECT_LT(RelativeError(g, CentralDifferences(both, w, 1e-4)), 1e-5);
}

}  // namespace
}  // namespace kinetune::toolbox

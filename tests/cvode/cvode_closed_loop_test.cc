// CVODE in the closed loop: whole rollouts of both paper cases against the exact
// zero-order-hold arc, a long horizon, J through TrackingProblem with integrator "cvode",
// failures becoming +infinity, and concurrent evaluation from several threads giving the
// serial numbers bit for bit.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "kinetune/models/cvode_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {
namespace {

using models::ClosedLoop;
using models::CvodeIntegrator;
using models::CvodeOptions;
using models::Pose;

// The reference data's test vector w[i] = 0.5 sin(0.37 i + 0.1), scaled by 0.2 so that the
// loop is well conditioned (the full vector drives a chaotic, error-amplifying loop).
std::vector<double> ScaledTestVector() {
  std::vector<double> w(189);
  for (int i = 0; i < 189; ++i) w[i] = 0.2 * 0.5 * std::sin(0.37 * i + 0.1);
  return w;
}

const std::vector<double> kKanayamaGains = {1.0, 4.0, 2.0};

struct Design {
  std::string controller;  // "mlp" or "kanayama"
  std::vector<double> params;
};

std::vector<Design> Designs() {
  return {{"mlp", ScaledTestVector()}, {"kanayama", kKanayamaGains}};
}

CaseConfig Case(const std::string& name, const std::string& controller) {
  CaseConfig c = PresetCase(name);
  c.controller.kind = ControllerKindNamed(controller);
  return c;
}

std::shared_ptr<const ClosedLoop<double>> LoopWith(
    const CaseConfig& c, std::shared_ptr<const models::Integrator<double>> integrator) {
  return BuildClosedLoop<double>(c, nullptr, {.integrator = std::move(integrator)});
}

// q[0..N] of a rollout.
std::vector<Pose<double>> Poses(const ClosedLoop<double>& loop, const std::vector<double>& w) {
  std::vector<Pose<double>> poses;
  const Pose<double> last =
      loop.Run(std::span<const double>(w),
               [&poses](const models::StepRecord<double>& s) { poses.push_back(s.pose); });
  poses.push_back(last);
  return poses;
}

double WorstPoseDifference(const std::vector<Pose<double>>& a, const std::vector<Pose<double>>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    worst = std::max({worst, std::abs(a[k].x - b[k].x), std::abs(a[k].y - b[k].y),
                      std::abs(a[k].theta - b[k].theta)});
  }
  return worst;
}

class CvodeRollout : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

// The closed-loop agreement asked of CVODE: at rtol 1e-12 every pose of a whole rollout is within
// 1e-8 of the exact-arc rollout (measured: ~1e-12), for both paper cases and both
// controllers, with both CVODE methods.
TEST_P(CvodeRollout, WholeRolloutsMatchTheExactArc) {
  const auto& [case_name, method] = GetParam();
  CvodeOptions tight;
  tight.method = method;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const auto cvode = std::make_shared<CvodeIntegrator>(tight);
  for (const Design& d : Designs()) {
    const CaseConfig c = Case(case_name, d.controller);
    const auto exact =
        Poses(*LoopWith(c, std::make_shared<models::ExactZohIntegrator<double>>()), d.params);
    const auto continuous = Poses(*LoopWith(c, cvode), d.params);
    ASSERT_EQ(continuous.size(), static_cast<std::size_t>(c.timing.horizon + 1));
    const double worst = WorstPoseDifference(continuous, exact);
    EXPECT_LT(worst, 1e-8) << case_name << " " << d.controller;
    EXPECT_LT(worst, 1e-10) << case_name << " " << d.controller << ": measured ~1e-12";
    // The rollout actually moved (a frozen robot would agree trivially).
    EXPECT_GT(std::hypot(exact.back().x - exact.front().x, exact.back().y - exact.front().y) +
                  std::abs(exact.back().theta - exact.front().theta),
              0.5);
  }
  EXPECT_EQ(cvode->Stats().failures, 0);
}

INSTANTIATE_TEST_SUITE_P(CasesAndMethods, CvodeRollout,
                         ::testing::Combine(::testing::Values("paper-circle", "paper-lemniscate"),
                                            ::testing::Values("adams", "bdf")));

TEST(CvodeRollout, LongHorizonTenRevolutions) {
  // 1260 samples (630 s) of the Kanayama loop on the circle: the error does not accumulate.
  CaseConfig c = Case("paper-circle", "kanayama");
  c.timing.horizon = 1260;
  CvodeOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const auto exact =
      Poses(*LoopWith(c, std::make_shared<models::ExactZohIntegrator<double>>()), kKanayamaGains);
  const auto continuous =
      Poses(*LoopWith(c, std::make_shared<CvodeIntegrator>(tight)), kKanayamaGains);
  EXPECT_LT(WorstPoseDifference(continuous, exact), 1e-8);
  EXPECT_GT(continuous.back().theta, 2 * 3.14159 * 10);  // ten laps, heading never wrapped
}

// J through the toolbox with the registry's "cvode" (default options) against "exact_zoh":
// the same continuous-time objective up to the integration tolerance.
TEST(CvodeTrackingProblem, JMatchesTheExactArc) {
  for (const std::string case_name : {"paper-circle", "paper-lemniscate"}) {
    for (const Design& d : Designs()) {
      CaseConfig c = Case(case_name, d.controller);
      c.integrator = "exact_zoh";
      const double j_exact = TrackingProblem(c).Evaluate(d.params);
      c.integrator = "cvode";
      const TrackingProblem continuous(c);
      EXPECT_EQ(continuous.cases().front().loop->integrator().Name(), "cvode");
      const double j_cvode = continuous.Evaluate(d.params);
      EXPECT_NEAR(j_cvode, j_exact, 1e-8 * j_exact) << case_name << " " << d.controller;
      c.integrator = "euler";
      const double j_euler = TrackingProblem(c).Evaluate(d.params);
      // Sanity: the check is sharp enough to tell the discrete model from the continuous one.
      EXPECT_GT(std::abs(j_euler - j_exact), 1e3 * std::abs(j_cvode - j_exact))
          << case_name << " " << d.controller;
    }
  }
}

TEST(CvodeTrackingProblem, MetricsMatchTheExactArc) {
  CaseConfig c = Case("paper-lemniscate", "mlp");
  c.integrator = "exact_zoh";
  const TrackingMetrics exact = ComputeMetrics(*BuildClosedLoop<double>(c), ScaledTestVector());
  c.integrator = "cvode";
  const TrackingMetrics cvode = ComputeMetrics(*BuildClosedLoop<double>(c), ScaledTestVector());
  EXPECT_NEAR(cvode.max_pos_err, exact.max_pos_err, 1e-8);
  EXPECT_NEAR(cvode.q_final.x, exact.q_final.x, 1e-8);
  EXPECT_NEAR(cvode.q_final.y, exact.q_final.y, 1e-8);
  EXPECT_NEAR(cvode.q_final.theta, exact.q_final.theta, 1e-8);
}

TEST(CvodeTrackingProblem, SolverFailureScoresInfinity) {
  CvodeOptions starved;
  starved.max_steps = 1;
  const auto cvode = std::make_shared<CvodeIntegrator>(starved);
  const CaseConfig c = Case("paper-circle", "kanayama");
  const TrackingProblem problem({{"starved", LoopWith(c, cvode), 1.0}});
  EXPECT_EQ(problem.Evaluate(kKanayamaGains), std::numeric_limits<double>::infinity());
  EXPECT_GE(cvode->Stats().failures, 1);
  const models::CvodeStats stats = cvode->Stats();
  // The root cause is kept; the samples after it fail on their NaN input.
  EXPECT_NE(stats.first_failure.find("CV_TOO_MUCH_WORK"), std::string::npos) << stats.first_failure;
  EXPECT_NE(stats.last_failure.find("non-finite input"), std::string::npos) << stats.last_failure;
}

TEST(CvodeTrackingProblem, DivergingRolloutScoresInfinity) {
  // Output biases of 1e300 m/s: V = 0 and Omega = -5.6e300 rad/s, finite. CVODE reports
  // success on such a sample without moving the heading; the integrator must catch that
  // (and must not hang): J is +infinity, as with the other integrators.
  CaseConfig c = Case("paper-lemniscate", "mlp");
  c.integrator = "cvode";
  const TrackingProblem problem(c);
  std::vector<double> w(189, 0.0);
  w[187] = 1e300;
  w[188] = -1e300;
  EXPECT_EQ(problem.Evaluate(w), std::numeric_limits<double>::infinity());
}

// One ClosedLoop (one CvodeIntegrator) shared by several threads, as a parallel solver uses
// it: every evaluation equals the serial one bit for bit, and the pool holds at most one
// workspace per concurrent thread.
TEST(CvodeConcurrency, ThreadsGiveTheSerialResult) {
  const auto cvode = std::make_shared<CvodeIntegrator>();
  const CaseConfig c = Case("paper-circle", "mlp");
  const TrackingProblem problem({{"circle", LoopWith(c, cvode), 1.0}});
  std::vector<std::vector<double>> points;
  for (int p = 0; p < 6; ++p) {
    std::vector<double> w = ScaledTestVector();
    for (std::size_t i = 0; i < w.size(); ++i) w[i] *= 1.0 + 0.3 * std::sin(1.7 * p + 0.2 * i);
    points.push_back(w);
  }
  std::vector<double> serial;
  for (const auto& w : points) serial.push_back(problem.Evaluate(w));
  for (std::size_t p = 1; p < serial.size(); ++p) EXPECT_NE(serial[p], serial[0]);

  constexpr int kThreads = 4;
  constexpr int kRepeats = 3;
  std::vector<std::vector<double>> results(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int r = 0; r < kRepeats; ++r) {
        for (std::size_t i = 0; i < points.size(); ++i) {
          const std::size_t p = (i + t) % points.size();  // different order per thread
          results[t].push_back(problem.Evaluate(points[p]));
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_EQ(results[t].size(), kRepeats * points.size());
    for (int r = 0; r < kRepeats; ++r) {
      for (std::size_t i = 0; i < points.size(); ++i) {
        const std::size_t p = (i + t) % points.size();
        EXPECT_EQ(results[t][r * points.size() + i], serial[p]) << "thread " << t;
      }
    }
  }
  const models::CvodeStats stats = cvode->Stats();
  EXPECT_LE(stats.workspaces, kThreads);  // the constructor's one is reused
  EXPECT_GE(stats.workspaces, 1);
  EXPECT_EQ(stats.failures, 0);
  EXPECT_EQ(stats.advances, (1 + kThreads * kRepeats) * 6 * c.timing.horizon);
}

}  // namespace
}  // namespace kinetune::toolbox

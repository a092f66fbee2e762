// The exact gradient of the continuous-time objective: ceres::Jet scalars through the closed
// loop with CvodeJetIntegrator (CVODES sensitivities per sample, chained through the
// controller's Jacobian), against central finite differences of J under CVODE (the
// acceptance check: relative error below 1e-5) and against Jets through the closed-form arc (an
// independent way to the same derivative).

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kinetune/models/cvode_jet_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"

namespace kinetune::toolbox {
namespace {

using models::ClosedLoop;
using models::CvodeIntegrator;
using models::CvodeOptions;

constexpr int kChunk = 8;
using Jet = ceres::Jet<double, kChunk>;

std::shared_ptr<const CvodeIntegrator> TightCvode() {
  CvodeOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return std::make_shared<CvodeIntegrator>(o);
}

CaseConfig Case(const std::string& name, const std::string& controller) {
  CaseConfig c = PresetCase(name);
  c.controller.kind = ControllerKindNamed(controller);
  return c;
}

template <typename T>
std::shared_ptr<const ClosedLoop<T>> LoopWith(const CaseConfig& c,
                                              std::shared_ptr<const models::Integrator<T>> i) {
  return BuildClosedLoop<T>(c, nullptr, {.integrator = std::move(i)});
}

// dJ/dw by forward mode, kChunk parameters per pass.
std::vector<double> JetGradient(const ClosedLoop<Jet>& loop, const std::vector<double>& w,
                                double* cost) {
  const int p = static_cast<int>(w.size());
  std::vector<double> gradient(p, 0.0);
  std::vector<Jet> params(p);
  for (int start = 0; start < p; start += kChunk) {
    for (int i = 0; i < p; ++i) {
      params[i] = Jet(w[i]);
      if (i >= start && i < start + kChunk) params[i].v[i - start] = 1.0;
    }
    const Jet j = TrackingCost<Jet>(loop, std::span<const Jet>(params));
    *cost = j.a;
    for (int c = 0; c < kChunk && start + c < p; ++c) gradient[start + c] = j.v[c];
  }
  return gradient;
}

std::vector<double> CentralDifferences(const ClosedLoop<double>& loop, std::vector<double> w,
                                       double h) {
  std::vector<double> g(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double wi = w[i];
    w[i] = wi + h;
    const double plus = TrackingCost<double>(loop, w);
    w[i] = wi - h;
    const double minus = TrackingCost<double>(loop, w);
    w[i] = wi;
    g[i] = (plus - minus) / (2 * h);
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

struct Design {
  std::string controller;
  std::vector<double> w;
};

std::vector<Design> Designs() {
  std::vector<double> scaled(189);
  for (int i = 0; i < 189; ++i) scaled[i] = 0.2 * 0.5 * std::sin(0.37 * i + 0.1);
  return {{"kanayama", {1.0, 4.0, 2.0}}, {"mlp", scaled}};
}

class CvodeGradient : public ::testing::TestWithParam<std::string> {};

TEST_P(CvodeGradient, MatchesFiniteDifferencesAndTheArc) {
  const auto cvode = TightCvode();
  for (const Design& d : Designs()) {
    const CaseConfig c = Case(GetParam(), d.controller);
    double j_cvodes = 0, j_arc = 0;
    const auto g_cvodes =
        JetGradient(*LoopWith<Jet>(c, std::make_shared<models::CvodeJetIntegrator<kChunk>>(cvode)),
                    d.w, &j_cvodes);
    const auto g_arc = JetGradient(
        *LoopWith<Jet>(c, std::make_shared<models::ExactZohIntegrator<Jet>>()), d.w, &j_arc);
    const auto g_fd = CentralDifferences(*LoopWith<double>(c, cvode), d.w, 1e-5);
    const double vs_fd = RelativeError(g_cvodes, g_fd);
    const double vs_arc = RelativeError(g_cvodes, g_arc);
    EXPECT_LT(vs_fd, 1e-5) << GetParam() << " " << d.controller;
    EXPECT_LT(vs_arc, 1e-7) << GetParam() << " " << d.controller;
    EXPECT_NEAR(j_cvodes, j_arc, 1e-10 * j_arc);
    RecordProperty(d.controller + "_vs_fd", std::to_string(vs_fd));
    RecordProperty(d.controller + "_vs_arc", std::to_string(vs_arc));
    std::printf("%s %s: |g - g_fd| / |g_fd| = %.3g, |g - g_arc| / |g_arc| = %.3g\n",
                GetParam().c_str(), d.controller.c_str(), vs_fd, vs_arc);
  }
  EXPECT_EQ(cvode->Stats().failures, 0);
}

INSTANTIATE_TEST_SUITE_P(PaperCases, CvodeGradient,
                         ::testing::Values("paper-circle", "paper-lemniscate"));

TEST(CvodeGradient, ALooseToleranceIsVisible) {
  // The comparison can fail: at rtol 1e-4 the CVODES gradient is visibly off the arc's, and
  // at the default tolerance in between.
  const CaseConfig c = Case("paper-lemniscate", "mlp");
  const Design d = Designs()[1];
  double cost = 0;
  const auto g_arc = JetGradient(
      *LoopWith<Jet>(c, std::make_shared<models::ExactZohIntegrator<Jet>>()), d.w, &cost);
  double previous = 0;
  for (double rtol : {1e-12, 1e-10, 1e-4}) {
    CvodeOptions o;
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    const auto g =
        JetGradient(*LoopWith<Jet>(c, std::make_shared<models::CvodeJetIntegrator<kChunk>>(
                                          std::make_shared<CvodeIntegrator>(o))),
                    d.w, &cost);
    const double error = RelativeError(g, g_arc);
    std::printf("rtol %g: |g - g_arc| / |g_arc| = %.3g\n", rtol, error);
    EXPECT_GT(error, previous) << rtol;
    previous = error;
  }
  EXPECT_GT(previous, 1e-9);  // measured 1.5e-7 at rtol 1e-4
}

TEST(CvodeGradient, AFailedSampleMakesTheGradientNan) {
  CvodeOptions starved;
  starved.max_steps = 1;
  const auto cvode = std::make_shared<CvodeIntegrator>(starved);
  const CaseConfig c = Case("paper-circle", "kanayama");
  double cost = 0;
  const auto g =
      JetGradient(*LoopWith<Jet>(c, std::make_shared<models::CvodeJetIntegrator<kChunk>>(cvode)),
                  {1.0, 4.0, 2.0}, &cost);
  EXPECT_TRUE(std::isnan(cost));
  EXPECT_TRUE(std::isnan(g[0]));
}

}  // namespace
}  // namespace kinetune::toolbox

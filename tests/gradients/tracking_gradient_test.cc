// Exact derivatives of the closed loop (toolbox/problem/rollout_derivatives.h) and
// TrackingProblem's derivative capabilities, checked against central finite differences and against
// forward-mode automatic differentiation (ceres::Jet through the templated rollout).

#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#if __has_include(<ceres/jet.h>)
#define KINETUNE_HAVE_JETS 1
#include "jet_rollout.h"
#endif
#include "kinetune/solvers/gradient_check.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/rollout_derivatives.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {
namespace {

using models::Activation;
using models::MlpInput;
using models::MlpOutput;

// Uniform weights in [-scale, scale] (the brief: scale <= 0.3 keeps the loop well-conditioned).
std::vector<double> RandomWeights(int n, std::uint64_t seed, double scale = 0.3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> w(n);
  for (double& v : w) v = u(rng);
  return w;
}

std::vector<double> RandomGains(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  // Gains for which the sampled loop (dt = 0.5 s) is stable: kx dt < 2 and so on.
  std::uniform_real_distribution<double> u(0.2, 2.0);
  return {u(rng), u(rng), u(rng)};
}

struct Variant {
  std::string name;
  CaseConfig config;
};

CaseConfig Case(const std::string& preset, const std::string& integrator) {
  CaseConfig c = PresetCase(preset);
  c.integrator = integrator;
  return c;
}

// Every supported combination the passes branch on.
std::vector<Variant> Variants() {
  std::vector<Variant> v;
  for (const char* preset : {"paper-circle", "paper-lemniscate"}) {
    for (const char* integrator : {"euler", "exact_zoh"}) {
      v.push_back({std::string(preset) + "/" + integrator, Case(preset, integrator)});
    }
  }
  CaseConfig c = Case("paper-circle", "exact_zoh");
  c.controller.Get<MlpKind>().activation = Activation::kTanh;
  v.push_back({"circle/tanh", c});
  c.controller.Get<MlpKind>().activation = Activation::kLogistic;
  v.push_back({"circle/logistic", c});
  c = Case("paper-lemniscate", "euler");
  c.controller.Get<MlpKind>().output = MlpOutput::kTwist;
  v.push_back({"lemniscate/twist_output", c});
  c = Case("paper-circle", "euler");
  c.controller.Get<MlpKind>().wheel_speed_limit_mps = 0.4;
  v.push_back({"circle/saturation_0.4", c});
  c = Case("paper-lemniscate", "exact_zoh");
  c.timing.reference_lead = 0;
  c.controller.Get<MlpKind>().inputs.push_back(MlpInput::kReferenceSpeed);
  c.controller.Get<MlpKind>().inputs.push_back(MlpInput::kReferenceTurnRate);
  c.controller.Get<MlpKind>().hidden_size = 9;
  v.push_back({"lemniscate/lead0_feedforward_h9", c});
  // The network corrects the reference's twist: only the forward pass reads v_ref, w_ref.
  c = Case("paper-lemniscate", "exact_zoh");
  c.controller.Get<MlpKind>().output = MlpOutput::kFeedforwardTwist;
  c.controller.Get<MlpKind>().wheel_speed_limit_mps = 0.5;
  v.push_back({"lemniscate/feedforward_twist_saturation", c});
  // The reference's twist ahead: constants to the passes, but read at its own sample (the last
  // one over the final steps).
  c.controller.Get<MlpKind>().inputs.push_back(MlpInput::kReferenceTurnRateAhead);
  c.controller.Get<MlpKind>().inputs.push_back(MlpInput::kReferenceSpeedAhead);
  c.controller.Get<MlpKind>().preview_steps = 4;
  v.push_back({"lemniscate/feedforward_twist_preview4", c});
  c = Case("paper-circle", "euler");
  c.initial_pose.theta += 4.0;  // heading error -4 rad at k = 0: the wrap is active
  v.push_back({"circle/wrapped_heading", c});
  for (const char* integrator : {"euler", "exact_zoh"}) {
    c = Case("paper-lemniscate", integrator);
    c.controller.kind = KanayamaKind{};
    v.push_back({std::string("kanayama/lemniscate/") + integrator, c});
  }
  // The linear law: no line of the derivative passes names it.
  c = Case("paper-circle", "euler");
  c.controller.kind = LinearKind{};
  v.push_back({"linear/circle/euler", c});
  c = Case("paper-lemniscate", "exact_zoh");
  c.controller.kind = LinearKind{};
  c.controller.Get<LinearKind>().inputs = {
      MlpInput::kErrorX, MlpInput::kErrorY, MlpInput::kErrorTheta, MlpInput::kPreviousWheelRight,
      MlpInput::kReferenceSpeed, MlpInput::kReferenceTurnRate, MlpInput::kPreviousErrorTheta};
  c.controller.Get<LinearKind>().output = MlpOutput::kTwist;
  c.controller.Get<LinearKind>().wheel_speed_limit_mps = 0.3;
  v.push_back({"linear/lemniscate/exact_zoh_twist_feedforward_saturation", c});
  c = Case("paper-circle", "euler");
  c.controller.kind = LinearKind{};
  c.controller.Get<LinearKind>().output = MlpOutput::kFeedforwardTwist;
  c.controller.Get<LinearKind>().wheel_speed_limit_mps = 0.3;  // random gains: a bounded loop
  v.push_back({"linear/circle/feedforward_twist_saturation", c});
  c = Case("paper-lemniscate", "euler");
  c.controller.kind = LinearKind{};
  c.controller.Get<LinearKind>().inputs = {MlpInput::kErrorX, MlpInput::kErrorY,
                                           MlpInput::kErrorTheta, MlpInput::kReferenceSpeedAhead,
                                           MlpInput::kReferenceTurnRateAhead};
  c.controller.Get<LinearKind>().preview_steps = 2;
  c.controller.Get<LinearKind>().output = MlpOutput::kTwist;
  c.controller.Get<LinearKind>().wheel_speed_limit_mps = 0.3;  // random gains: a bounded loop
  v.push_back({"linear/lemniscate/preview2", c});
  return v;
}

// J is discontinuous where a heading error crosses the wrap at +-pi (the controller sees the
// wrapped error, so its output jumps there), and a badly tuned loop's heading error sweeps
// through pi as the reference turns away. A difference quotient whose stencil straddles a jump
// measures the jump, not a derivative. The checks below therefore use draws that are smooth at
// the stencil's scale: at every step k, the distance of eth[k] to the wrap exceeds
// the largest change one stencil step (h <= 1e-5 per coordinate) makes in it, to first order,
// by a factor 100.
// (The first-order change comes from the analytic Jacobian: were it too small, the filter would
// only let more draws through, so it cannot hide an error of the Jacobian.)
bool SmoothAtStencilScale(const TrackingProblem& problem, std::span<const double> w) {
  const int n = problem.Dimension();
  const int m = problem.NumResiduals();
  std::vector<double> r(m), jac(static_cast<std::size_t>(m) * n);
  if (!problem.EvaluateResiduals(w, r, jac)) return false;
  const double unscale = std::sqrt(2.0 * m / 3.0);  // residual = e / sqrt(2N)
  constexpr double kStep = 1e-5;
  for (int row = 2; row < m; row += 3) {
    double slope = 0;
    for (int j = 0; j < n; ++j) {
      slope = std::max(slope, std::abs(jac[static_cast<std::size_t>(row) * n + j]) * unscale);
    }
    const double margin = std::numbers::pi - std::abs(r[row] * unscale);
    if (margin <= 100.0 * kStep * slope) return false;
  }
  return true;
}

std::vector<double> Draw(int n, std::uint64_t seed) {
  return n == 3 ? RandomGains(seed) : RandomWeights(n, seed);
}

// The first `count` random draws (seeds first_seed, first_seed + 1, ...) that are smooth at
// the stencil's scale; *skipped counts the draws left out.
std::vector<std::vector<double>> SmoothDraws(const CaseConfig& config, int count,
                                             std::uint64_t first_seed, int* skipped) {
  const TrackingProblem problem(config);
  std::vector<std::vector<double>> draws;
  for (std::uint64_t seed = first_seed; static_cast<int>(draws.size()) < count; ++seed) {
    std::vector<double> w = Draw(problem.Dimension(), seed);
    if (SmoothAtStencilScale(problem, w)) {
      draws.push_back(std::move(w));
    } else {
      ++*skipped;
    }
    if (seed > first_seed + 200) break;  // the assertion on the count fails loudly
  }
  return draws;
}

std::vector<double> WeightsFor(const TrackingProblem& problem, std::uint64_t seed) {
  return Draw(problem.Dimension(), seed);
}

TEST(TrackingGradient, EveryPresetVariantIsSupported) {
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    EXPECT_TRUE(problem.HasGradient()) << v.name << ": " << problem.GradientUnsupportedReason();
    EXPECT_TRUE(problem.HasResiduals()) << v.name;
    EXPECT_EQ(problem.NumResiduals(), 3 * v.config.timing.horizon) << v.name;
    EXPECT_FALSE(problem.HasConstraints());
  }
}

TEST(TrackingGradient, ValuesAreBitIdenticalToTheRollout) {
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    const auto loop = BuildClosedLoop<double>(v.config);
    const RolloutDerivatives derivatives(loop);
    DerivativeWorkspace workspace;
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const std::vector<double> w = WeightsFor(problem, seed);
      std::vector<double> g(w.size());
      const double j = problem.EvaluateWithGradient(w, g);
      EXPECT_EQ(j, problem.Evaluate(w)) << v.name;
      EXPECT_EQ(j, TrackingCost<double>(*loop, w)) << v.name;

      // Residuals and wheel speeds against the rollout's own records.
      const int n = v.config.timing.horizon;
      std::vector<double> r(3 * n), wheels(2 * n);
      RolloutDerivatives::ForwardOutputs out;
      out.residuals = r;
      out.wheels = wheels;
      ASSERT_TRUE(derivatives.Forward(w, out, &workspace)) << v.name;
      const double factor = 1.0 / std::sqrt(2.0 * n);
      bool same = true;
      loop->Run(std::span<const double>(w), [&](const models::StepRecord<double>& s) {
        same = same && r[3 * s.k] == factor * s.error.x && r[3 * s.k + 1] == factor * s.error.y &&
               r[3 * s.k + 2] == factor * s.error.theta && wheels[2 * s.k] == s.wheels.right &&
               wheels[2 * s.k + 1] == s.wheels.left;
      });
      EXPECT_TRUE(same) << v.name << " seed " << seed;
      double sum = 0;
      for (double x : r) sum += x * x;
      EXPECT_NEAR(sum, j, 1e-13 * j) << v.name;
    }
  }
}

TEST(TrackingGradient, GradientMatchesCentralDifferences) {
  double worst = 0;
  int skipped = 0;
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    const auto draws = SmoothDraws(v.config, 4, 11, &skipped);
    ASSERT_EQ(draws.size(), 4u) << v.name;
    for (std::size_t seed = 0; seed < draws.size(); ++seed) {
      const std::vector<double>& w = draws[seed];
      const solvers::DerivativeCheckResult check = solvers::CheckGradient(problem, w);
      ASSERT_TRUE(check.finite) << v.name;
      EXPECT_GT(check.scale, 0.0) << v.name;
      EXPECT_LT(check.relative_error, 1e-6)
          << v.name << " seed " << seed << ": worst entry " << check.worst_col << " analytic "
          << check.analytic[check.worst_col] << " numeric " << check.numeric[check.worst_col];
      worst = std::max(worst, check.relative_error);
      std::cout << "[gradient check] " << v.name << " seed " << seed << ": relative error "
                << check.relative_error << ", worst entry-wise "
                << check.worst_entry_relative_error << ", |g|_inf " << check.scale << "\n";
    }
  }
  std::cout << "[gradient check] worst relative error over all variants: " << worst << " ("
            << skipped << " draws skipped as not smooth at the stencil scale)\n";
}

TEST(TrackingGradient, ResidualJacobianMatchesCentralDifferences) {
  double worst = 0;
  int skipped = 0;
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    const auto draws = SmoothDraws(v.config, 2, 21, &skipped);
    ASSERT_EQ(draws.size(), 2u) << v.name;
    for (std::size_t seed = 0; seed < draws.size(); ++seed) {
      const std::vector<double>& w = draws[seed];
      const solvers::DerivativeCheckResult check = solvers::CheckResidualJacobian(problem, w);
      ASSERT_TRUE(check.finite) << v.name;
      EXPECT_LT(check.relative_error, 1e-6)
          << v.name << " seed " << seed << ": worst entry (" << check.worst_row << ", "
          << check.worst_col << ")";
      worst = std::max(worst, check.relative_error);
      std::cout << "[jacobian check] " << v.name << " seed " << seed << ": relative error "
                << check.relative_error << ", worst entry-wise "
                << check.worst_entry_relative_error << ", |J|_max " << check.scale << "\n";
    }
  }
  std::cout << "[jacobian check] worst relative error over all variants: " << worst << " ("
            << skipped << " draws skipped as not smooth at the stencil scale)\n";
}

TEST(TrackingGradient, GradientIsTwiceJacobianTransposeResiduals) {
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    const std::vector<double> w = WeightsFor(problem, 31);
    const int n = problem.Dimension();
    const int m = problem.NumResiduals();
    std::vector<double> g(n), r(m), jac(static_cast<std::size_t>(m) * n);
    problem.EvaluateWithGradient(w, g);
    ASSERT_TRUE(problem.EvaluateResiduals(w, r, jac));
    double scale = 0;
    for (double x : g) scale = std::max(scale, std::abs(x));
    for (int j = 0; j < n; ++j) {
      double jtr = 0;
      for (int i = 0; i < m; ++i) jtr += jac[static_cast<std::size_t>(i) * n + j] * r[i];
      EXPECT_NEAR(g[j], 2 * jtr, 1e-12 * scale) << v.name << " entry " << j;
    }
  }
}

#ifdef KINETUNE_HAVE_JETS
// The hand-written passes against Jets flowing through the templated rollout. The Jet rollout
// computes exp with libm, the double rollout with the vectorised kernel (within 2 ulp of each
// other); a chaotic loop (a robot spinning far from the path) amplifies that difference, in J
// and more in its derivatives. The comparison is made at draws where the two rollouts' J agree
// to 1e-14 (a well-conditioned loop), and there the derivatives must agree to 1e-11.
TEST(TrackingGradient, AgreesWithJetsThroughTheTemplatedRollout) {
  int skipped = 0;
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    const int n = problem.Dimension();
    const int m = problem.NumResiduals();
    const auto jet_loop = BuildClosedLoop<ceres::Jet<double, 8>>(v.config);
    bool compared = false;
    for (std::uint64_t seed = 41; seed < 141 && !compared; ++seed) {
      const std::vector<double> w = Draw(n, seed);
      std::vector<double> g(n), r(m), jac(static_cast<std::size_t>(m) * n);
      const double j = problem.EvaluateWithGradient(w, g);
      ASSERT_TRUE(problem.EvaluateResiduals(w, r, jac));
      const testing::JetResult jets = testing::JetDerivatives<8>(*jet_loop, w, true);
      if (!(std::abs(jets.cost - j) <= 1e-14 * j)) {
        ++skipped;
        continue;
      }
      compared = true;
      double g_scale = 0, j_scale = 0, g_err = 0, j_err = 0;
      for (int i = 0; i < n; ++i) {
        g_scale = std::max(g_scale, std::abs(jets.gradient[i]));
        g_err = std::max(g_err, std::abs(jets.gradient[i] - g[i]));
      }
      for (std::size_t i = 0; i < jac.size(); ++i) {
        j_scale = std::max(j_scale, std::abs(jets.jacobian[i]));
        j_err = std::max(j_err, std::abs(jets.jacobian[i] - jac[i]));
      }
      EXPECT_LT(g_err, 1e-11 * g_scale) << v.name;
      EXPECT_LT(j_err, 1e-11 * j_scale) << v.name;
      std::cout << "[jets] " << v.name << " (seed " << seed << "): gradient " << g_err / g_scale
                << ", jacobian " << j_err / j_scale << " (relative to the inf-norm)\n";
    }
    EXPECT_TRUE(compared) << v.name << ": no well-conditioned draw in 100";
  }
  std::cout << "[jets] " << skipped << " draws skipped as ill-conditioned\n";
}

#endif  // KINETUNE_HAVE_JETS

TEST(TrackingGradient, WeightedCasesScaleGradientAndResiduals) {
  const CaseConfig circle = Case("paper-circle", "exact_zoh");
  const CaseConfig lemniscate = Case("paper-lemniscate", "euler");
  const TrackingProblem both({{"c", BuildClosedLoop<double>(circle), 1.0},
                              {"l", BuildClosedLoop<double>(lemniscate), 3.0}});
  const TrackingProblem pc(circle);
  const TrackingProblem pl(lemniscate);
  const std::vector<double> w = RandomWeights(189, 51);
  std::vector<double> g(189), gc(189), gl(189);
  const double j = both.EvaluateWithGradient(w, g);
  EXPECT_EQ(j, both.Evaluate(w));
  const double jc = pc.EvaluateWithGradient(w, gc);
  const double jl = pl.EvaluateWithGradient(w, gl);
  EXPECT_NEAR(j, (jc + 3 * jl) / 4, 1e-14 * j);
  for (int i = 0; i < 189; ++i) EXPECT_NEAR(g[i], (gc[i] + 3 * gl[i]) / 4, 1e-13);
  ASSERT_EQ(both.NumResiduals(), 3 * 126 + 3 * 100);
  std::vector<double> r(both.NumResiduals());
  ASSERT_TRUE(both.EvaluateResiduals(w, r, {}));
  double sum = 0;
  for (double x : r) sum += x * x;
  EXPECT_NEAR(sum, j, 1e-13 * j);
  const solvers::DerivativeCheckResult check = solvers::CheckResidualJacobian(both, w);
  EXPECT_LT(check.relative_error, 1e-6);
  const solvers::DerivativeCheckResult gcheck = solvers::CheckGradient(both, w);
  EXPECT_LT(gcheck.relative_error, 1e-6);
}

TEST(TrackingGradient, NonFiniteInputsGiveInfinityNeverNaN) {
  const TrackingProblem problem(PresetCase("paper-lemniscate"));
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> w(189, 0.1), g(189, 7.0), r(300), jac(300 * 189, 7.0);
  w[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(problem.EvaluateWithGradient(w, g), inf);
  for (double v : g) EXPECT_EQ(v, 0.0);
  EXPECT_FALSE(problem.EvaluateResiduals(w, r, jac));
  for (double v : r) EXPECT_EQ(v, inf);
  w[5] = inf;
  EXPECT_EQ(problem.EvaluateWithGradient(w, g), inf);
  // Output biases of 1e300 m/s: the poses overflow within a few steps.
  w.assign(189, 0.0);
  w[187] = 1e300;
  w[188] = -1e300;
  g.assign(189, 7.0);
  EXPECT_EQ(problem.EvaluateWithGradient(w, g), inf);
  for (double v : g) EXPECT_EQ(v, 0.0);
  EXPECT_FALSE(problem.EvaluateResiduals(w, r, jac));
  EXPECT_FALSE(problem.EvaluateResiduals(w, r, {}));
}

TEST(TrackingGradient, WrongSizesThrow) {
  const TrackingProblem problem(PresetCase("paper-circle"));
  std::vector<double> w(189, 0.0), g(188), r(3 * 126), small(10), jac(5);
  EXPECT_THROW(problem.EvaluateWithGradient(w, g), std::invalid_argument);
  EXPECT_THROW(problem.EvaluateWithGradient(std::vector<double>(188), w), std::invalid_argument);
  EXPECT_THROW(problem.EvaluateResiduals(w, small, {}), std::invalid_argument);
  EXPECT_THROW(problem.EvaluateResiduals(w, r, jac), std::invalid_argument);
  EXPECT_THROW(problem.EvaluateConstraints(w, r, {}), std::logic_error);
}

// A controller the derivative passes do not know: the problem still evaluates, says why it
// has no gradient, and refuses derivative calls.
class ConstantController final : public models::Controller<double> {
 public:
  std::string_view Name() const override { return "constant"; }
  int NumParameters() const override { return 2; }
  models::ParameterBox DefaultBox() const override { return {{-1, -1}, {1, 1}}; }
  models::WheelSpeeds<double> Compute(std::span<const double> p, std::span<const double>,
                                      const models::ControllerInput<double>&) const override {
    return {p[0], p[1]};
  }
};

TEST(TrackingGradient, UnsupportedControllersAreReported) {
  const CaseConfig c = PresetCase("paper-circle");
  auto loop =
      BuildClosedLoop<double>(c, nullptr, {.controller = std::make_shared<ConstantController>()});
  const TrackingProblem problem({{"constant", loop, 1.0}});
  EXPECT_FALSE(problem.HasGradient());
  EXPECT_FALSE(problem.HasResiduals());
  EXPECT_NE(problem.GradientUnsupportedReason().find("constant"), std::string::npos)
      << problem.GradientUnsupportedReason();
  std::vector<double> g(2);
  EXPECT_THROW(problem.EvaluateWithGradient(std::vector<double>{0.1, 0.1}, g), std::logic_error);
  EXPECT_TRUE(std::isfinite(problem.Evaluate(std::vector<double>{0.1, 0.1})));
  EXPECT_THROW(TrackingProblem({{"constant", loop, 1.0}}, {.wheel_speed_constraint_mps = 1.0}),
               std::invalid_argument);
}

// A controller carries its own derivatives, so one built with another robot than the loop's
// (its twist output uses its own axle length) still gets exact ones.
TEST(TrackingGradient, ControllerWithItsOwnRobotGetsItsOwnDerivatives) {
  CaseConfig c = PresetCase("paper-circle");
  c.controller.Get<MlpKind>().output = MlpOutput::kTwist;  // the controller's axle length matters
  models::DiffDriveParams other = c.robot;
  other.axle_length_m = 0.5;
  auto loop = BuildClosedLoop<double>(
      c, nullptr,
      {.controller =
           std::make_shared<models::MlpController<double>>(c.controller.Get<MlpKind>(), other)});
  const TrackingProblem problem({{"own-robot", loop, 1.0}});
  ASSERT_TRUE(problem.HasGradient()) << problem.GradientUnsupportedReason();
  const std::vector<double> w = WeightsFor(problem, 5);
  const solvers::DerivativeCheckResult check = solvers::CheckGradient(problem, w);
  ASSERT_TRUE(check.finite);
  EXPECT_LT(check.relative_error, 1e-6);
}

TEST(TrackingGradient, WheelSpeedConstraintsAndTheirJacobian) {
  for (const char* preset : {"paper-circle", "paper-lemniscate"}) {
    const CaseConfig c = Case(preset, "exact_zoh");
    const TrackingProblem problem(c, {.wheel_speed_constraint_mps = 0.5});
    ASSERT_TRUE(problem.HasConstraints());
    const int n = c.timing.horizon;
    ASSERT_EQ(problem.NumConstraints(), 2 * n);
    const solvers::ConstraintBounds b = problem.GetConstraintBounds();
    EXPECT_EQ(b.lower, std::vector<double>(2 * n, -0.5));
    EXPECT_EQ(b.upper, std::vector<double>(2 * n, 0.5));
    int skipped = 0;
    const std::vector<double> w = SmoothDraws(c, 1, 61, &skipped).at(0);
    std::vector<double> values(2 * n);
    ASSERT_TRUE(problem.EvaluateConstraints(w, values, {}));
    const auto loop = BuildClosedLoop<double>(c);
    loop->Run(std::span<const double>(w), [&](const models::StepRecord<double>& s) {
      EXPECT_EQ(values[2 * s.k], s.wheels.right);
      EXPECT_EQ(values[2 * s.k + 1], s.wheels.left);
    });
    const solvers::DerivativeCheckResult check = solvers::CheckConstraintJacobian(problem, w);
    EXPECT_LT(check.relative_error, 1e-6) << preset;
    std::cout << "[constraint jacobian check] " << preset << ": " << check.relative_error << "\n";
  }
}

TEST(TrackingGradient, SaturatedWheelsHaveZeroSlope) {
  CaseConfig c = Case("paper-circle", "euler");
  c.controller.Get<MlpKind>().wheel_speed_limit_mps = 0.05;  // almost every output clamps
  const TrackingProblem problem(c, {.wheel_speed_constraint_mps = 1.0});
  const std::vector<double> w = RandomWeights(189, 71);
  const int n = c.timing.horizon;
  std::vector<double> values(2 * n), jac(static_cast<std::size_t>(2 * n) * 189);
  ASSERT_TRUE(problem.EvaluateConstraints(w, values, jac));
  int clamped = 0;
  for (int row = 0; row < 2 * n; ++row) {
    if (std::abs(values[row]) == 0.05) {
      ++clamped;
      for (int j = 0; j < 189; ++j) EXPECT_EQ(jac[static_cast<std::size_t>(row) * 189 + j], 0.0);
    }
  }
  EXPECT_GT(clamped, n);
  // Away from the kinks the subgradient is the gradient.
  EXPECT_LT(solvers::CheckGradient(problem, w).relative_error, 1e-6);
}

TEST(TrackingGradient, GradientCallsAreThreadSafe) {
  const TrackingProblem problem(Case("paper-circle", "exact_zoh"));
  const std::vector<double> w = RandomWeights(189, 81);
  std::vector<double> reference(189);
  const double j = problem.EvaluateWithGradient(w, reference);
  std::vector<std::thread> threads;
  std::vector<int> ok(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      std::vector<double> g(189);
      bool same = true;
      for (int rep = 0; rep < 50; ++rep) {
        same = same && problem.EvaluateWithGradient(w, g) == j && g == reference;
      }
      ok[t] = same ? 1 : 0;
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(ok[t], 1) << t;
}

}  // namespace
}  // namespace kinetune::toolbox

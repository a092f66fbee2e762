// Every registered controller kind (toolbox/config/controllers/controller_kinds.h), enumerated
// from the registry itself, so that a new kind is checked without a line here: its config
// round-trips; its rollout in a batch gives the single rollout's bits; its gradient matches
// central differences and forward-mode Jets through the scalar-templated loop; it runs under a
// receding horizon. A kind that reads configurable inputs (its own `inputs`, or its network's)
// is checked with each family of them: its defaults, the error to the reference ahead, and
// every signal at once. (Its exported code is checked against the toolbox in tests/export, whose
// list export_test checks against the registry.)

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "jet_rollout.h"
#include "kinetune/models/batch_rollout.h"
#include "kinetune/solvers/gradient_check.h"
#include "kinetune/toolbox/config/controllers/controller_kinds.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {
namespace {

// 2.4 s of the paper's circle at 10 Hz on the exact arc (where the default boxes' gains give
// stable loops) with the kind's defaults, inside a wheel-speed limit unless `limited` is
// false: the gradient check stays off the limit's kink, where central differences across it
// measure the kink rather than the derivative.
CaseConfig CaseOf(const ControllerKind& kind, bool limited = true) {
  CaseConfig c = PresetCase("paper-circle");
  c.name = "conformance-" + std::string(NameOf(kind));
  c.integrator = "exact_zoh";
  c.timing.dt_s = 0.1;
  c.timing.horizon = 24;
  if (limited) c.actuators.max_wheel_speed_mps = 0.6;
  c.controller.kind = kind;
  return c;
}

// A point drawn uniformly from a fifth of the kind's default box around its centre: random,
// but a loop that stays near the path over the short horizon.
std::vector<double> PointIn(const TrackingProblem& problem, std::uint64_t seed) {
  const solvers::Bounds box = problem.GetBounds();
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  std::vector<double> x(box.lower.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double centre = 0.5 * (box.lower[i] + box.upper[i]);
    x[i] = centre + 0.2 * (box.upper[i] - box.lower[i]) * unit(engine);
  }
  return x;
}

std::vector<ControllerKind> RegisteredKinds() {
  std::vector<ControllerKind> kinds;
  for (const std::string& name : ControllerKindNames()) kinds.push_back(ControllerKindNamed(name));
  return kinds;
}

// The configurable inputs of a kind and how far they preview, found by the fields' names
// (no kind named): its own, or its network's; nullptr for a kind without inputs.
template <typename Kind>
auto* InputsOf(Kind& kind) {
  if constexpr (requires { kind.inputs; }) {
    return &kind;
  } else if constexpr (requires { kind.network.inputs; }) {
    return &kind.network;
  } else {
    return static_cast<MlpKind*>(nullptr);
  }
}

// Every registered kind with its defaults and, for a kind with inputs, with the error ahead
// added (3 samples ahead) and with every signal (2 samples ahead).
std::vector<ControllerKind> EveryKind() {
  std::vector<ControllerKind> out;
  for (const ControllerKind& registered : RegisteredKinds()) {
    out.push_back(registered);
    for (int family = 0; family < 2; ++family) {
      ControllerKind kind = registered;
      const bool has_inputs = std::visit(
          [&](auto& k) {
            auto* configurable = InputsOf(k);
            if (configurable == nullptr) return false;
            auto& inputs = configurable->inputs;
            if (family == 0) {
              for (models::ControllerSignal s : {models::ControllerSignal::kErrorAheadX,
                                                 models::ControllerSignal::kErrorAheadY,
                                                 models::ControllerSignal::kErrorAheadTheta}) {
                inputs.push_back(s);
              }
              configurable->preview_steps = 3;
            } else {
              inputs.clear();
              for (int i = 0; i < models::kNumControllerSignals; ++i) {
                inputs.push_back(static_cast<models::ControllerSignal>(i));
              }
              configurable->preview_steps = 2;
            }
            configurable->input_scales.clear();
            return true;
          },
          kind);
      if (has_inputs) out.push_back(kind);
    }
  }
  return out;
}

// The kind and its inputs, for messages.
std::string Label(const CaseConfig& c) { return c.ToJson()["controller"].dump(); }

TEST(ControllerKinds, EveryKindWithInputsIsCheckedWithTheErrorAhead) {
  int with_error_ahead = 0;
  for (const ControllerKind& kind : EveryKind()) {
    const auto loop = BuildClosedLoop<double>(CaseOf(kind));
    if (loop->controller().ReadsErrorAhead()) {
      ++with_error_ahead;
      EXPECT_GT(loop->controller().PreviewSteps(), 0) << Label(CaseOf(kind));
    }
  }
  // mlp, linear and kanayama_residual's network, twice each (the error ahead; every signal).
  EXPECT_GE(with_error_ahead, 6);
}

TEST(ControllerKinds, TheRegistryListsEachKindOnceByItsName) {
  const std::vector<std::string> names = ControllerKindNames();
  ASSERT_EQ(names.size(), std::variant_size_v<ControllerKind>);
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(NameOf(ControllerKindNamed(names[i])), names[i]);
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(names[i], names[j]);
  }
  EXPECT_FALSE(FindControllerKind("pid").has_value());
  EXPECT_THROW(ControllerKindNamed("pid"), ConfigError);
}

TEST(ControllerKinds, EachKindRoundTripsThroughItsConfig) {
  for (const ControllerKind& kind : EveryKind()) {
    const CaseConfig c = CaseOf(kind);
    const CaseConfig again = ParseCaseConfig(c.ToJson(), "round-trip");
    EXPECT_EQ(again.controller.type(), c.controller.type());
    EXPECT_EQ(again.ToJson(), c.ToJson()) << Label(c);
    const auto loop = BuildClosedLoop<double>(c);
    EXPECT_EQ(loop->controller().Name(), c.controller.type());
  }
}

TEST(ControllerKinds, EachKindsBatchGivesTheSingleRolloutsBits) {
  for (const ControllerKind& kind : EveryKind()) {
    const CaseConfig c = CaseOf(kind);
    const TrackingProblem problem(c);
    const auto loop = BuildClosedLoop<double>(c);
    std::vector<std::vector<double>> points;
    for (std::uint64_t seed = 1; seed <= 9; ++seed) points.push_back(PointIn(problem, seed));
    std::vector<const double*> candidates;
    for (const auto& p : points) candidates.push_back(p.data());
    std::vector<double> values(points.size());
    problem.EvaluateBatch(candidates, values);
    // A kind whose controller offers lanes runs in them (its 9 points fill SIMD chunks).
    std::string why;
    if (loop->controller().Lanes()) {
      EXPECT_TRUE(models::BatchRolloutSupports(*loop, &why)) << Label(c) << ": " << why;
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double single = TrackingCost<double>(*loop, points[i]);
      EXPECT_TRUE(std::isfinite(single)) << c.controller.type();
      EXPECT_EQ(values[i], single) << Label(c) << " point " << i;
      EXPECT_EQ(problem.Evaluate(points[i]), single) << c.controller.type();
    }
  }
}

TEST(ControllerKinds, EachKindsGradientMatchesCentralDifferencesAndJets) {
  for (const ControllerKind& kind : EveryKind()) {
    const CaseConfig c = CaseOf(kind, false);
    const TrackingProblem problem(c);
    ASSERT_TRUE(problem.HasGradient())
        << c.controller.type() << ": " << problem.GradientUnsupportedReason();
    constexpr int kChunk = 8;
    const auto jet_loop = BuildClosedLoop<ceres::Jet<double, kChunk>>(c);
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const std::vector<double> x = PointIn(problem, 100 + seed);
      const solvers::DerivativeCheckResult check = solvers::CheckGradient(problem, x);
      ASSERT_TRUE(check.finite) << c.controller.type();
      EXPECT_GT(check.scale, 0.0) << c.controller.type();
      EXPECT_LT(check.relative_error, 1e-6) << Label(c) << " seed " << seed;
      std::vector<double> g(x.size());
      const double j = problem.EvaluateWithGradient(x, g);
      const kinetune::testing::JetResult jets =
          kinetune::testing::JetDerivatives<kChunk>(*jet_loop, x, false);
      EXPECT_NEAR(jets.cost, j, 1e-14 * j) << c.controller.type();
      double scale = 0, error = 0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        scale = std::max(scale, std::abs(g[i]));
        error = std::max(error, std::abs(g[i] - jets.gradient[i]));
      }
      EXPECT_LT(error, 1e-10 * scale) << Label(c) << " seed " << seed;
    }
  }
}

TEST(ControllerKinds, EachKindRunsUnderARecedingHorizon) {
  for (const ControllerKind& kind : EveryKind()) {
    CaseConfig c = CaseOf(kind);
    const TrackingProblem plain(c);
    const std::vector<double> x = PointIn(plain, 7);
    c.controller.receding_horizon = {.steps = 6, .rate_weight = 1.0, .max_iterations = 20};
    const auto loop = BuildClosedLoop<double>(c);
    ASSERT_TRUE(loop->receding_horizon().Enabled());
    const double refined = TrackingCost<double>(*loop, x);
    EXPECT_TRUE(std::isfinite(refined)) << c.controller.type();
    EXPECT_NE(refined, plain.Evaluate(x)) << c.controller.type();
  }
}

}  // namespace
}  // namespace kinetune::toolbox

// Robust design: a suite's "perturbations" make perturbed copies of its cases
// (toolbox/problem/case_perturbation.h), and a design minimises the mean objective over them.
// Checked here: the copies are drawn reproducibly within their sizes; a copy's objective is the
// perturbed rollout's (ClosedLoop::Run with the perturbation), whichever way TrackingProblem
// evaluates it (alone, in SIMD lanes, in a batch, in the derivative passes); its gradient and
// its residual and constraint Jacobians match central differences; zero sizes give the nominal
// case's values; the suite's field is read strictly and round-trips; a design over a perturbed
// suite is reproducible and reports each case on its nominal robot.

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kinetune/solvers/gradient_check.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/config/general_design.h"
#include "kinetune/toolbox/config/suite_config.h"
#include "kinetune/toolbox/design/design.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "common/candidates.h"
#include "toolbox/test_vectors.h"

namespace kinetune::toolbox {
namespace {

using nlohmann::json;

// A small suite of the general design's families over `base`, short horizons.
SuiteConfig SmallSuite(const CaseConfig& base, int samples, std::uint64_t seed = 3) {
  SuiteConfig s;
  s.seed = seed;
  s.counts = {{"circle", 2}, {"curve", 1}, {"weave", 1}};
  s.horizon_s = {18.0, 24.0};
  s.base = base;
  s.perturbations.samples = samples;
  s.perturbations.seed = 5;
  // Larger than the robustness defaults, so that every kind of perturbation shows.
  s.perturbations.sizes.position_offset_m = 0.3;
  s.perturbations.sizes.heading_offset_rad = 0.4;
  s.perturbations.sizes.axle_length_error = 0.1;
  s.perturbations.sizes.wheel_radius_error = 0.1;
  s.perturbations.sizes.pose_noise_position_m = 0.02;
  s.perturbations.sizes.pose_noise_heading_rad = 0.03;
  s.perturbations.sizes.wheel_speed_noise_mps = 0.02;
  return s;
}

// The general design's case: feedforward-twist network over the errors, previous errors and
// the reference twist, its command limited, a wheel-rate term.
CaseConfig GeneralCase() {
  CaseConfig c = GeneralTwoHertzDesign().suite->base;
  c.controller.receding_horizon = {};  // the network alone: lanes and derivatives
  return c;
}

// The general case's network also reading the error to the reference 4 samples ahead: on a
// noisy robot it is seen from the measured pose, as the error is.
CaseConfig ErrorAheadCase() {
  CaseConfig c = GeneralCase();
  MlpKind& network = c.controller.Get<MlpKind>();
  for (models::ControllerSignal s :
       {models::ControllerSignal::kErrorAheadX, models::ControllerSignal::kErrorAheadY,
        models::ControllerSignal::kErrorAheadTheta}) {
    network.inputs.push_back(s);
  }
  network.preview_steps = 4;
  return c;
}

std::vector<TrackingCase> PerturbedCases(const SuiteConfig& suite) {
  const std::vector<CaseConfig> configs = GenerateSuite(suite);
  std::vector<TrackingCase> cases;
  for (std::size_t i = 0; i < configs.size(); ++i) {
    for (TrackingCase& c :
         MakePerturbedTrackingCases(configs[i], 1.0, suite.perturbations, static_cast<int>(i))) {
      cases.push_back(std::move(c));
    }
  }
  return cases;
}

// The objective of a copy computed here from ClosedLoop::Run's perturbed records.
double ObjectiveFromRecords(const TrackingCase& c, std::span<const double> w) {
  double sum_sq = 0, sum_u2 = 0, sum_du2 = 0;
  models::WheelSpeeds<double> previous{0, 0};
  c.loop->Run(w, c.perturbation->loop, [&](const models::StepRecord<double>& s) {
    sum_sq += s.error.x * s.error.x + s.error.y * s.error.y + s.error.theta * s.error.theta;
    sum_u2 += s.wheels.right * s.wheels.right + s.wheels.left * s.wheels.left;
    const double dr = s.wheels.right - previous.right;
    const double dl = s.wheels.left - previous.left;
    sum_du2 += dr * dr + dl * dl;
    previous = s.wheels;
  });
  const double mean = 0.5 / c.loop->timing().horizon;
  return sum_sq * mean +
         (c.terms.control_effort_weight * sum_u2 + c.terms.wheel_rate_weight * sum_du2) * mean;
}

TEST(RobustDesign, CopiesAreReproducibleDistinctAndWithinTheirSizes) {
  const SuiteConfig suite = SmallSuite(GeneralCase(), 3);
  const std::vector<CaseConfig> configs = GenerateSuite(suite);
  const std::vector<TrackingCase> a = PerturbedCases(suite);
  const std::vector<TrackingCase> b = PerturbedCases(suite);
  ASSERT_EQ(a.size(), 3 * configs.size());
  const PerturbationSizes& sizes = suite.perturbations.sizes;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const CaseConfig& nominal = configs[i / 3];
    EXPECT_EQ(a[i].name, nominal.name + "/" + std::to_string(i % 3));
    ASSERT_TRUE(a[i].perturbation);
    const models::LoopPerturbation& p = a[i].perturbation->loop;
    const models::LoopPerturbation& q = b[i].perturbation->loop;
    // The same draws, bit for bit.
    EXPECT_EQ(a[i].loop->robot().axle_length_m, b[i].loop->robot().axle_length_m);
    EXPECT_EQ(a[i].loop->initial_pose().x, b[i].loop->initial_pose().x);
    EXPECT_EQ(a[i].loop->initial_pose().theta, b[i].loop->initial_pose().theta);
    EXPECT_EQ(p.wheel_speed_gain, q.wheel_speed_gain);
    EXPECT_EQ(a[i].perturbation->pose_noise, b[i].perturbation->pose_noise);
    EXPECT_EQ(a[i].perturbation->wheel_noise, b[i].perturbation->wheel_noise);
    // Within the sizes; the noise sized for the horizon.
    const double axle = a[i].loop->robot().axle_length_m / nominal.robot.axle_length_m - 1;
    EXPECT_LE(std::abs(axle), sizes.axle_length_error);
    EXPECT_NE(axle, 0.0);
    for (double g : p.wheel_speed_gain) EXPECT_LE(std::abs(g - 1), sizes.wheel_radius_error);
    EXPECT_LE(std::abs(a[i].loop->initial_pose().x - nominal.initial_pose.x),
              sizes.position_offset_m);
    EXPECT_LE(std::abs(a[i].loop->initial_pose().theta - nominal.initial_pose.theta),
              sizes.heading_offset_rad);
    EXPECT_EQ(p.pose_noise.size(), 3u * nominal.timing.horizon);
    EXPECT_EQ(p.wheel_speed_noise.size(), 2u * nominal.timing.horizon);
    EXPECT_EQ(p.pose_noise.data(), a[i].perturbation->pose_noise.data());
    // The controller keeps the nominal robot: the same command as the nominal loop's.
    const auto nominal_loop = BuildClosedLoop<double>(nominal);
    models::ControllerInput<double> probe;
    probe.error = {0.1, -0.2, 0.3};
    probe.previous_error = probe.error;
    probe.reference_twist = {0.1, 0.2};
    const std::vector<double> w = testing::Candidates(a[i].loop->NumParameters(), 1, 7).front();
    const auto u = a[i].loop->controller().Compute(w, {}, probe);
    const auto v = nominal_loop->controller().Compute(w, {}, probe);
    EXPECT_EQ(u.right, v.right);
    EXPECT_EQ(u.left, v.left);
  }
  // Copies differ from each other, within a case and across cases.
  EXPECT_NE(a[0].loop->robot().axle_length_m, a[1].loop->robot().axle_length_m);
  EXPECT_NE(a[0].loop->robot().axle_length_m, a[3].loop->robot().axle_length_m);
  EXPECT_NE(a[0].perturbation->wheel_noise[0], a[3].perturbation->wheel_noise[0]);
  // Another seed, other robots; the suite's own cases are unchanged.
  SuiteConfig other = suite;
  other.perturbations.seed = 6;
  const std::vector<TrackingCase> c = PerturbedCases(other);
  EXPECT_NE(a[0].loop->robot().axle_length_m, c[0].loop->robot().axle_length_m);
  SuiteConfig none = suite;
  none.perturbations = {};
  const std::vector<CaseConfig> plain = GenerateSuite(none);
  ASSERT_EQ(plain.size(), configs.size());
  for (std::size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(plain[i].ToJson(), configs[i].ToJson());
  EXPECT_EQ(PerturbedCases(none).size(), plain.size());
  EXPECT_FALSE(PerturbedCases(none)[0].perturbation);
}

TEST(RobustDesign, EveryEvaluationPathGivesThePerturbedRolloutsObjective) {
  for (const CaseConfig& base : {GeneralCase(), ErrorAheadCase()}) {
    SCOPED_TRACE(models::ReadsErrorAhead(base.controller.Get<MlpKind>().inputs) ? "error ahead"
                                                                                 : "general");
    const std::vector<TrackingCase> cases = PerturbedCases(SmallSuite(base, 2));
    const TrackingProblem problem(cases);
    ASSERT_TRUE(problem.HasGradient()) << problem.GradientUnsupportedReason();
    const std::vector<std::vector<double>> candidates =
        testing::Candidates(problem.Dimension(), 4, 7);
    std::vector<const double*> pointers;
    for (const auto& w : candidates) pointers.push_back(w.data());
    std::vector<double> batch(candidates.size());
    problem.EvaluateBatch(pointers, batch);
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const std::vector<double>& w = candidates[k];
      double expected = 0, total = 0;
      for (const TrackingCase& c : cases) {
        expected += c.weight * ObjectiveFromRecords(c, w);
        total += c.weight;
      }
      expected /= total;
      if (!std::isfinite(expected)) expected = INFINITY;
      EXPECT_EQ(problem.Evaluate(w), expected) << "candidate " << k;
      EXPECT_EQ(batch[k], expected) << "candidate " << k;
      std::vector<double> g(w.size());
      EXPECT_EQ(problem.EvaluateWithGradient(w, g), expected) << "candidate " << k;
      std::vector<double> r(problem.NumResiduals());
      if (problem.EvaluateResiduals(w, r, {})) {
        double sum = 0;
        for (double x : r) sum += x * x;
        EXPECT_NEAR(sum, expected, 1e-13 * expected) << "candidate " << k;
      }
      // One copy alone: the same objective as in the suite.
      const TrackingProblem alone(std::vector<TrackingCase>{cases[1]});
      EXPECT_EQ(alone.Evaluate(w), std::isfinite(ObjectiveFromRecords(cases[1], w))
                                       ? ObjectiveFromRecords(cases[1], w)
                                       : INFINITY);
  }
  }
}

TEST(RobustDesign, ZeroSizesGiveTheNominalCase) {
  const CaseConfig config = GeneralCase();
  SuitePerturbations zero;
  zero.samples = 1;
  zero.sizes = {0, 0, 0, 0, 0, 0, 0};
  const std::vector<TrackingCase> copy = MakePerturbedTrackingCases(config, 1.0, zero, 0);
  ASSERT_EQ(copy.size(), 1u);
  ASSERT_TRUE(copy[0].perturbation);
  const TrackingProblem perturbed(copy);
  const TrackingProblem nominal(config);
  for (const std::vector<double>& w : testing::Candidates(nominal.Dimension(), 4, 7)) {
    EXPECT_EQ(perturbed.Evaluate(w), nominal.Evaluate(w));
    std::vector<double> g(w.size()), h(w.size());
    const double a = perturbed.EvaluateWithGradient(w, g);
    EXPECT_EQ(a, nominal.EvaluateWithGradient(w, h));
    if (!std::isfinite(a)) continue;
    // The perturbed adjoint sums the wheels' terms in another order: equal to rounding.
    for (std::size_t j = 0; j < g.size(); ++j) {
      EXPECT_NEAR(g[j], h[j], 1e-12 * (1 + std::abs(h[j])));
    }
    const int m = nominal.NumResiduals();
    std::vector<double> r(m), s(m), jr(static_cast<std::size_t>(m) * w.size()),
        js(static_cast<std::size_t>(m) * w.size());
    ASSERT_EQ(perturbed.EvaluateResiduals(w, r, jr), nominal.EvaluateResiduals(w, s, js));
    EXPECT_EQ(r, s);
    EXPECT_EQ(jr, js);  // the tangent only multiplies by gains of exactly 1
  }
}

struct Variant {
  std::string name;
  CaseConfig base;
};

std::vector<Variant> Variants() {
  std::vector<Variant> v;
  v.push_back({"general", GeneralCase()});
  v.push_back({"general/error-ahead", ErrorAheadCase()});
  CaseConfig c = PresetCase("paper-circle");
  c.objective_terms = {.control_effort_weight = 0.3, .wheel_rate_weight = 1.0};
  v.push_back({"paper-network/effort+rate", c});
  c = PresetCase("paper-circle");
  c.integrator = "exact_zoh";
  c.controller.Get<MlpKind>().output = models::MlpOutput::kTwist;
  c.actuators.delay_steps = 1;
  c.objective_terms.wheel_rate_weight = 0.5;
  v.push_back({"twist/exact_zoh/delay+rate", c});
  c = PresetCase("paper-circle");
  c.controller.kind = KanayamaKind{};
  c.objective_terms.wheel_rate_weight = 1.0;
  v.push_back({"kanayama/rate", c});
  return v;
}

// Small weights (gains near Kanayama's untuned ones; for the paper's network, whose recurrent
// inputs make small random weights chaotic, the reference test vector, a tracking controller,
// and a scaled copy): no saturation or heading wrap within the difference quotients' reach on
// these short horizons.
std::vector<double> SmallDraw(int n, int seed) {
  if (n == 189) {
    std::vector<double> w = testing::TestVector();
    for (double& x : w) x *= seed == 1 ? 1.0 : 0.97;
    return w;
  }
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) {
    w[i] = n == 3 ? 1.0 + 0.5 * std::sin(1.7 * i + seed) : 0.3 * std::sin(0.9 * i + 2.1 * seed);
  }
  return w;
}

TEST(RobustDesign, DerivativesMatchCentralDifferences) {
  const solvers::DerivativeCheckOptions options{.step = 1e-7};
  for (const Variant& v : Variants()) {
    SuiteConfig suite = SmallSuite(v.base, 1);
    suite.counts = {{"curve", 1}, {"circle", 1}};
    const TrackingProblem problem(PerturbedCases(suite), {.wheel_speed_constraint_mps = 10.0});
    ASSERT_TRUE(problem.HasGradient()) << v.name << ": " << problem.GradientUnsupportedReason();
    for (int seed : {1, 2}) {
      const std::vector<double> w = SmallDraw(problem.Dimension(), seed);
      ASSERT_TRUE(std::isfinite(problem.Evaluate(w))) << v.name;
      const solvers::DerivativeCheckResult g = solvers::CheckGradient(problem, w, options);
      ASSERT_TRUE(g.finite) << v.name;
      EXPECT_GT(g.scale, 0.0) << v.name;
      EXPECT_LT(g.relative_error, 1e-6) << v.name << ": worst entry " << g.worst_col;
      const solvers::DerivativeCheckResult r =
          solvers::CheckResidualJacobian(problem, w, options);
      ASSERT_TRUE(r.finite) << v.name;
      EXPECT_LT(r.relative_error, 1e-6)
          << v.name << ": worst entry (" << r.worst_row << ", " << r.worst_col << ")";
      const solvers::DerivativeCheckResult c =
          solvers::CheckConstraintJacobian(problem, w, options);
      ASSERT_TRUE(c.finite) << v.name;
      EXPECT_LT(c.relative_error, 1e-6) << v.name;
      std::cout << "[robust] " << v.name << " seed " << seed << ": gradient "
                << g.relative_error << ", residual Jacobian " << r.relative_error
                << ", constraint Jacobian " << c.relative_error << "\n";
    }
  }
}

TEST(RobustDesign, APerturbedCaseHasNoTrace) {
  const std::vector<TrackingCase> cases = PerturbedCases(SmallSuite(GeneralCase(), 1));
  const RolloutDerivatives d(cases[0].loop, cases[0].terms, cases[0].perturbation);
  EXPECT_EQ(d.TraceSize(), 0u);
  std::vector<double> w = SmallDraw(d.NumParameters(), 1), g(w.size());
  std::vector<double> trace(1000);
  DerivativeWorkspace workspace;
  EXPECT_THROW(d.CostAndGradient(w, 1.0, g, &workspace, trace.data()), std::invalid_argument);
  // A perturbation that does not fit the horizon is refused.
  auto short_noise = std::make_shared<CasePerturbation>();
  short_noise->pose_noise.assign(3, 0.0);
  short_noise->loop.pose_noise = short_noise->pose_noise;
  EXPECT_THROW(RolloutDerivatives(cases[0].loop, cases[0].terms, short_noise),
               std::invalid_argument);
  EXPECT_THROW(TrackingProblem(std::vector<TrackingCase>{TrackingCase(
                   "short", cases[0].loop, 1.0, cases[0].terms, short_noise)}),
               std::invalid_argument);
}

std::string SuiteError(const json& perturbations) {
  try {
    ParseSuiteConfig({{"perturbations", perturbations}}, "suite.json", "suite", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RobustDesign, SuitePerturbationsAreReadStrictlyAndRoundTrip) {
  const SuiteConfig s =
      ParseSuiteConfig({{"perturbations",
                         {{"samples", 4}, {"seed", 9}, {"axle_length_error", 0.1}}}},
                       "suite.json", "suite", ".");
  EXPECT_EQ(s.perturbations.samples, 4);
  EXPECT_EQ(s.perturbations.seed, 9u);
  EXPECT_EQ(s.perturbations.sizes.axle_length_error, 0.1);
  EXPECT_EQ(s.perturbations.sizes.wheel_speed_noise_mps, PerturbationSizes{}.wheel_speed_noise_mps);
  const SuiteConfig again = ParseSuiteConfig(s.ToJson(), "again.json", "suite", ".");
  EXPECT_EQ(again.perturbations.ToJson(), s.perturbations.ToJson());
  EXPECT_FALSE(
      ParseSuiteConfig(json::object(), "s", "suite", ".").ToJson().contains("perturbations"));
  EXPECT_EQ(SuiteError({{"seed", 1}}),
            "suite.json: suite.perturbations.samples = (missing); must be an integer (required)");
  EXPECT_NE(SuiteError({{"samples", 0}}).find("suite.perturbations.samples = 0; must be an "
                                               "integer between 1 and 1000"),
            std::string::npos)
      << SuiteError({{"samples", 0}});
  EXPECT_NE(SuiteError({{"samples", 2}, {"axle_length_error", 1.5}})
                .find("suite.perturbations.axle_length_error"),
            std::string::npos);
  EXPECT_NE(SuiteError({{"samples", 2}, {"wheel_speed_noise_mps", -0.1}})
                .find("suite.perturbations.wheel_speed_noise_mps"),
            std::string::npos);
  EXPECT_NE(SuiteError({{"samples", 2}, {"heading_offset_rad", 4}})
                .find("a number in [0, pi]"),
            std::string::npos);
  EXPECT_NE(SuiteError({{"samples", 2}, {"seed", -1}}).find("suite.perturbations.seed"),
            std::string::npos);
  EXPECT_NE(SuiteError({{"samples", 2}, {"tube_radius_m", 1}}).find("tube_radius_m"),
            std::string::npos);
}

TEST(RobustDesign, ADesignOverAPerturbedSuiteIsReproducibleAndReportsNominalCases) {
  DesignConfig d = GeneralTwoHertzDesign();
  SuiteConfig suite = SmallSuite(GeneralCase(), 2);
  d.suite = suite;
  d.cases.clear();
  for (const CaseConfig& c : GenerateSuite(suite)) d.cases.push_back({c, 1.0});
  d.validation_suite.reset();
  d.validation_cases.clear();
  d.solver = "cfa_abc";
  d.solver_options = {};
  d.max_evaluations = 400;
  const DesignResult a = RunDesign(d, {});
  const DesignResult b = RunDesign(d, {});
  ASSERT_TRUE(a.Ok());
  EXPECT_EQ(a.summary.best_x, b.summary.best_x);
  EXPECT_EQ(a.objective, b.objective);
  // The objective is over the copies, the cases' results on their nominal robots.
  const TrackingProblem copies = MakeDesignProblem(d);
  EXPECT_EQ(copies.cases().size(), 2 * d.cases.size());
  EXPECT_EQ(a.objective, copies.Evaluate(a.summary.best_x));
  ASSERT_EQ(a.cases.size(), d.cases.size());
  double j = 0;
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    EXPECT_EQ(a.cases[i].name, d.cases[i].config.name);
    const auto loop = BuildClosedLoop<double>(d.cases[i].config);
    EXPECT_EQ(a.cases[i].metrics.J, TrackingCost<double>(*loop, a.summary.best_x));
    j += a.cases[i].metrics.J;
  }
  EXPECT_EQ(a.J, j / static_cast<double>(a.cases.size()));
  // The design's JSON keeps the perturbations.
  const DesignConfig again = ParseDesignConfig(d.ToJson(), "again.json");
  ASSERT_TRUE(again.suite);
  EXPECT_EQ(again.suite->perturbations.ToJson(), suite.perturbations.ToJson());
}

}  // namespace
}  // namespace kinetune::toolbox

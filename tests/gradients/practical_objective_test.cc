// The practical objective terms (control effort, wheel-speed rate) and the robot's actuators
// (wheel-speed and wheel-acceleration limits, one-step delay; models/actuator.h) through the
// exact derivative passes (toolbox/problem/rollout_derivatives.cc): values bit-identical to the
// rollout, the gradient, the residual Jacobian and the constraint Jacobians against central
// differences, and the gradient against Jets through the templated rollout.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#if __has_include(<ceres/jet.h>)
#define KINETUNE_HAVE_JETS 1
#include <ceres/jet.h>
#endif
#ifdef KINETUNE_TEST_WITH_IPOPT
#include "kinetune/solvers/ipopt_solver.h"
#endif
#include "kinetune/solvers/gradient_check.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/rollout_derivatives.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {
namespace {

struct Variant {
  std::string name;
  CaseConfig config;
  bool limits_active = false;  // some clamp must act at the checked draws
};

CaseConfig Case(const std::string& preset, const std::string& integrator) {
  CaseConfig c = PresetCase(preset);
  c.integrator = integrator;
  return c;
}

std::vector<Variant> Variants() {
  std::vector<Variant> v;
  CaseConfig c = Case("paper-circle", "euler");
  c.objective_terms.control_effort_weight = 0.5;
  v.push_back({"circle/euler/effort", c});
  c = Case("paper-lemniscate", "exact_zoh");
  c.objective_terms.wheel_rate_weight = 2.0;
  v.push_back({"lemniscate/exact_zoh/rate", c});
  c = Case("paper-circle", "euler");
  c.objective_terms = {.control_effort_weight = 0.2, .wheel_rate_weight = 1.0};
  c.actuators.max_wheel_speed_mps = 0.25;
  v.push_back({"circle/euler/speed_limit+effort+rate", c, true});
  c = Case("paper-lemniscate", "euler");
  c.objective_terms.wheel_rate_weight = 1.0;
  c.actuators.max_wheel_acceleration_mps2 = 0.2;
  v.push_back({"lemniscate/euler/acceleration_limit+rate", c, true});
  c = Case("paper-circle", "exact_zoh");
  c.objective_terms.control_effort_weight = 0.3;
  c.actuators.delay_steps = 1;
  v.push_back({"circle/exact_zoh/delay+effort", c});
  c = Case("paper-lemniscate", "euler");
  c.controller.Get<MlpKind>().output = models::MlpOutput::kTwist;
  c.objective_terms = {.control_effort_weight = 0.1, .wheel_rate_weight = 0.5};
  c.actuators = {.max_wheel_speed_mps = 0.4, .max_wheel_acceleration_mps2 = 0.3, .delay_steps = 1};
  v.push_back({"lemniscate/euler/twist+all_limits+delay+both_terms", c, true});
  c = Case("paper-circle", "exact_zoh");
  c.actuators = {.max_wheel_speed_mps = 0.3, .max_wheel_acceleration_mps2 = 0.25};
  v.push_back({"circle/exact_zoh/limits_only", c, true});
  c = Case("paper-circle", "euler");
  c.controller.kind = KanayamaKind{};
  c.objective_terms.wheel_rate_weight = 1.0;
  c.actuators = {.max_wheel_acceleration_mps2 = 0.1, .delay_steps = 1};
  v.push_back({"kanayama/circle/acceleration_limit+delay+rate", c, true});
  c = Case("paper-lemniscate", "exact_zoh");
  c.controller.kind = LinearKind{};
  c.controller.Get<LinearKind>().inputs.push_back(models::MlpInput::kReferenceSpeed);
  c.objective_terms = {.control_effort_weight = 0.05, .wheel_rate_weight = 0.3};
  c.actuators.max_wheel_speed_mps = 0.35;
  v.push_back({"linear/lemniscate/speed_limit+both_terms", c, true});
  c = Case("paper-circle", "exact_zoh");
  c.objective_terms.wheel_rate_weight = 1.0;
  c.actuators.servo_time_constant_s = 0.3;
  v.push_back({"circle/exact_zoh/servo_lag+rate", c});
  c = Case("paper-lemniscate", "euler");
  c.objective_terms = {.control_effort_weight = 0.1, .wheel_rate_weight = 0.5};
  c.actuators = {.max_wheel_speed_mps = 0.4, .max_wheel_acceleration_mps2 = 0.3,
                 .delay_steps = 1, .servo_time_constant_s = 0.2};
  v.push_back({"lemniscate/euler/servo_lag+all_limits+delay+both_terms", c, true});
  c = Case("paper-circle", "exact_zoh");
  c.controller.kind = KanayamaKind{};
  c.objective_terms.wheel_rate_weight = 1.0;
  c.actuators = {.max_wheel_acceleration_mps2 = 0.1, .servo_time_constant_s = 1.0};
  v.push_back({"kanayama/circle/servo_lag+acceleration_limit+rate", c, true});
  // The error ahead's derivative rows beside the lag's (both optional rows of the tangent).
  c = Case("paper-lemniscate", "exact_zoh");
  c.controller.Get<MlpKind>().inputs = {
      models::MlpInput::kErrorX, models::MlpInput::kErrorY, models::MlpInput::kErrorTheta,
      models::MlpInput::kErrorAheadX, models::MlpInput::kErrorAheadY,
      models::MlpInput::kErrorAheadTheta};
  c.controller.Get<MlpKind>().preview_steps = 3;
  c.objective_terms.wheel_rate_weight = 0.5;
  c.actuators = {.max_wheel_speed_mps = 0.4, .servo_time_constant_s = 0.2};
  v.push_back({"lemniscate/exact_zoh/error_ahead+servo_lag+speed_limit+rate", c, true});
  return v;
}

std::vector<double> Draw(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  // Kanayama: gains for which the sampled loop is stable; the networks: small weights.
  std::uniform_real_distribution<double> u(n == 3 ? 0.2 : -0.3, n == 3 ? 2.0 : 0.3);
  std::vector<double> w(n);
  for (double& x : w) x = u(rng);
  return w;
}

// The difference quotients' relative step: small, so that few draws have a clamp or the
// heading wrap within a stencil's reach.
constexpr double kStep = 1e-7;

// A difference quotient whose stencil crosses a kink (a clamp switching, the heading error
// crossing +-pi) measures the jump, not the derivative. A draw is smooth at the stencil's scale
// when every clamp's input is farther from its switching point, and every heading error from
// the wrap, than 10 times the largest first-order change a stencil step (<= kStep, |w| < 1)
// makes. The change is bounded with the analytic Jacobians (commanded wheels, residuals): were
// they too small, the filter would only let more draws through, so it cannot hide an error.
// *active counts the clamps that act.
bool SmoothAtStencilScale(const CaseConfig& config, std::span<const double> w, int* active) {
  const TrackingProblem problem(config, {.wheel_speed_constraint_mps = 1e9});
  const int p = problem.Dimension();
  const int n = config.timing.horizon;
  std::vector<double> c(2 * n), dc(static_cast<std::size_t>(2 * n) * p);
  std::vector<double> r(problem.NumResiduals()),
      dr(static_cast<std::size_t>(problem.NumResiduals()) * p);
  if (!problem.EvaluateConstraints(w, c, dc) || !problem.EvaluateResiduals(w, r, dr)) return false;
  double wheel_slope = 0;  // bounds |du/dw| too: u[k] is some c[j] or a constant
  for (double x : dc) wheel_slope = std::max(wheel_slope, std::abs(x));
  const double wheel_reach = 10 * kStep * 2 * wheel_slope;  // the ramp compares two of them
  const double unscale = std::sqrt(2.0 * n);
  for (int k = 0; k < n; ++k) {
    double slope = 0;
    for (int j = 0; j < p; ++j) {
      slope = std::max(slope, std::abs(dr[static_cast<std::size_t>(3 * k + 2) * p + j]) * unscale);
    }
    if (std::numbers::pi - std::abs(r[3 * k + 2] * unscale) <= 10 * kStep * slope) return false;
  }
  const models::ActuatorParams& a = config.actuators;
  const double max_step = a.max_wheel_acceleration_mps2 * config.timing.dt_s;
  const models::ServoLagFactors lag =
      models::ServoLagOver(a.servo_time_constant_s, config.timing.dt_s);
  // previous_applied: the wheels' speeds w[k] the ramp is relative to (models/actuator.h).
  double previous_command[2] = {0, 0}, previous_applied[2] = {0, 0};
  *active = 0;
  for (int k = 0; k < n; ++k) {
    for (int wheel = 0; wheel < 2; ++wheel) {
      double d = a.delay_steps == 1 ? previous_command[wheel] : c[2 * k + wheel];
      if (a.max_wheel_speed_mps > 0) {
        if (std::abs(std::abs(d) - a.max_wheel_speed_mps) <= wheel_reach) return false;
        if (std::abs(d) > a.max_wheel_speed_mps) {
          ++*active;
          d = std::copysign(a.max_wheel_speed_mps, d);
        }
      }
      if (max_step > 0) {
        const double change = d - previous_applied[wheel];
        if (std::abs(std::abs(change) - max_step) <= wheel_reach) return false;
        if (std::abs(change) > max_step) {
          ++*active;
          d = previous_applied[wheel] + std::copysign(max_step, change);
        }
      }
      previous_command[wheel] = c[2 * k + wheel];
      previous_applied[wheel] =
          a.HasServoLag() ? d + (previous_applied[wheel] - d) * lag.last : d;
    }
  }
  return true;
}

// The first `count` draws (seeds first_seed, ...) smooth at the stencil's scale.
std::vector<std::vector<double>> SmoothDraws(const Variant& v, int count,
                                             std::uint64_t first_seed) {
  const int p = TrackingProblem(v.config).Dimension();
  std::vector<std::vector<double>> draws;
  int skipped = 0;
  for (std::uint64_t seed = first_seed; static_cast<int>(draws.size()) < count; ++seed) {
    std::vector<double> w = Draw(p, seed);
    int active = 0;
    if (SmoothAtStencilScale(v.config, w, &active) && (!v.limits_active || active > 0)) {
      draws.push_back(std::move(w));
    } else {
      ++skipped;
    }
    if (seed > first_seed + 200) break;  // the caller's assertion on the count fails loudly
  }
  std::cout << "[practical] " << v.name << ": " << skipped << " draws skipped\n";
  return draws;
}

TEST(PracticalObjective, ValuesAreBitIdenticalToTheRollout) {
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    ASSERT_TRUE(problem.HasGradient()) << v.name << ": " << problem.GradientUnsupportedReason();
    const auto loop = BuildClosedLoop<double>(v.config);
    const int n = v.config.timing.horizon;
    const ObjectiveTerms& t = v.config.objective_terms;
    EXPECT_EQ(problem.NumResiduals(), 3 * n + (t.control_effort_weight > 0 ? 2 * n : 0) +
                                          (t.wheel_rate_weight > 0 ? 2 * n : 0))
        << v.name;
    for (std::uint64_t seed : {1u, 2u}) {
      const std::vector<double> w = Draw(problem.Dimension(), seed);
      std::vector<double> g(w.size());
      const double objective = problem.EvaluateWithGradient(w, g);
      EXPECT_EQ(objective, problem.Evaluate(w)) << v.name;
      EXPECT_EQ(objective, TrackingObjective<double>(*loop, t, w)) << v.name;
      const TrackingMetrics m = ComputeMetrics(*loop, w, t);
      EXPECT_EQ(objective, m.objective) << v.name;
      EXPECT_EQ(m.J, TrackingCost<double>(*loop, w)) << v.name;
      // The objective is J plus the terms, computed here from the rollout's own records.
      double sum_u2 = 0, sum_du2 = 0;
      models::WheelSpeeds<double> previous{0, 0};
      std::vector<double> commands;
      loop->Run(std::span<const double>(w), [&](const models::StepRecord<double>& s) {
        sum_u2 += s.wheels.right * s.wheels.right + s.wheels.left * s.wheels.left;
        sum_du2 += std::pow(s.wheels.right - previous.right, 2) +
                   std::pow(s.wheels.left - previous.left, 2);
        previous = s.wheels;
        commands.push_back(s.command.right);
        commands.push_back(s.command.left);
      });
      const double terms =
          (t.control_effort_weight * sum_u2 + t.wheel_rate_weight * sum_du2) / (2.0 * n);
      EXPECT_NEAR(objective, m.J + terms, 1e-14 * objective) << v.name;
      EXPECT_NEAR(m.wheel_rate_rms, std::sqrt(sum_du2 / (2.0 * n)), 1e-15) << v.name;
      // Residuals: their squares sum to the objective; the forward pass's wheel speeds are the
      // commanded ones, bit for bit.
      std::vector<double> r(problem.NumResiduals());
      ASSERT_TRUE(problem.EvaluateResiduals(w, r, {})) << v.name;
      double sum = 0;
      for (double x : r) sum += x * x;
      EXPECT_NEAR(sum, objective, 1e-13 * objective) << v.name;
      const RolloutDerivatives d(loop, t);
      DerivativeWorkspace workspace;
      std::vector<double> wheels(2 * n);
      RolloutDerivatives::ForwardOutputs out;
      out.wheels = wheels;
      ASSERT_TRUE(d.Forward(w, out, &workspace));
      EXPECT_EQ(wheels, commands) << v.name;
    }
  }
}

TEST(PracticalObjective, GradientMatchesCentralDifferences) {
  const solvers::DerivativeCheckOptions options{.step = kStep};
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    const auto draws = SmoothDraws(v, 3, 11);
    ASSERT_EQ(draws.size(), 3u) << v.name;
    for (const std::vector<double>& w : draws) {
      const solvers::DerivativeCheckResult check = solvers::CheckGradient(problem, w, options);
      ASSERT_TRUE(check.finite) << v.name;
      EXPECT_GT(check.scale, 0.0) << v.name;
      EXPECT_LT(check.relative_error, 1e-6)
          << v.name << ": worst entry " << check.worst_col << " analytic "
          << check.analytic[check.worst_col] << " numeric " << check.numeric[check.worst_col];
      std::cout << "[practical gradient] " << v.name << ": relative error "
                << check.relative_error << ", |g|_inf " << check.scale << "\n";
    }
  }
}

TEST(PracticalObjective, ResidualJacobianMatchesCentralDifferences) {
  const solvers::DerivativeCheckOptions options{.step = kStep};
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    const auto draws = SmoothDraws(v, 1, 21);
    ASSERT_EQ(draws.size(), 1u) << v.name;
    const std::vector<double>& w = draws[0];
    const solvers::DerivativeCheckResult check =
        solvers::CheckResidualJacobian(problem, w, options);
    ASSERT_TRUE(check.finite) << v.name;
    EXPECT_LT(check.relative_error, 1e-6)
        << v.name << ": worst entry (" << check.worst_row << ", " << check.worst_col << ")";
    std::cout << "[practical jacobian] " << v.name << ": relative error " << check.relative_error
              << "\n";
    // The reverse pass and the forward pass agree: g = 2 J^T r.
    const int p = problem.Dimension();
    const int m = problem.NumResiduals();
    std::vector<double> g(p), r(m), jac(static_cast<std::size_t>(m) * p);
    problem.EvaluateWithGradient(w, g);
    ASSERT_TRUE(problem.EvaluateResiduals(w, r, jac));
    double scale = 0;
    for (double x : g) scale = std::max(scale, std::abs(x));
    for (int j = 0; j < p; ++j) {
      double jtr = 0;
      for (int i = 0; i < m; ++i) jtr += jac[static_cast<std::size_t>(i) * p + j] * r[i];
      EXPECT_NEAR(g[j], 2 * jtr, 1e-12 * scale) << v.name << " entry " << j;
    }
  }
}

// Constraints on the commanded wheel speeds and their step-to-step accelerations.
TEST(PracticalObjective, SpeedAndAccelerationConstraints) {
  const solvers::DerivativeCheckOptions options{.step = kStep};
  for (const Variant& v : Variants()) {
    const int n = v.config.timing.horizon;
    const double dt = v.config.timing.dt_s;
    const TrackingProblem both(v.config, {.wheel_speed_constraint_mps = 0.5,
                                          .wheel_acceleration_constraint_mps2 = 0.2});
    const TrackingProblem accelerations(v.config, {.wheel_acceleration_constraint_mps2 = 0.2});
    ASSERT_EQ(both.NumConstraints(), 4 * n);
    ASSERT_EQ(accelerations.NumConstraints(), 2 * n);
    const solvers::ConstraintBounds b = both.GetConstraintBounds();
    EXPECT_EQ(b.lower[0], -0.5);
    EXPECT_EQ(b.upper[2 * n - 1], 0.5);
    EXPECT_EQ(b.lower[2 * n], -0.2);
    EXPECT_EQ(b.upper[4 * n - 1], 0.2);
    const std::vector<double> w = SmoothDraws(v, 1, 31).at(0);
    std::vector<double> values(4 * n), only(2 * n);
    ASSERT_TRUE(both.EvaluateConstraints(w, values, {}));
    ASSERT_TRUE(accelerations.EvaluateConstraints(w, only, {}));
    models::WheelSpeeds<double> previous{0, 0};
    BuildClosedLoop<double>(v.config)->Run(
        std::span<const double>(w), [&](const models::StepRecord<double>& s) {
          EXPECT_EQ(values[2 * s.k], s.command.right);
          EXPECT_EQ(values[2 * s.k + 1], s.command.left);
          EXPECT_EQ(values[2 * n + 2 * s.k], (s.command.right - previous.right) * (1.0 / dt));
          EXPECT_EQ(values[2 * n + 2 * s.k + 1], (s.command.left - previous.left) * (1.0 / dt));
          previous = s.command;
        });
    EXPECT_TRUE(std::equal(only.begin(), only.end(), values.begin() + 2 * n)) << v.name;
    const solvers::DerivativeCheckResult check =
        solvers::CheckConstraintJacobian(both, w, options);
    EXPECT_LT(check.relative_error, 1e-6) << v.name;
    const solvers::DerivativeCheckResult check_only =
        solvers::CheckConstraintJacobian(accelerations, w, options);
    EXPECT_LT(check_only.relative_error, 1e-6) << v.name;
  }
}

TEST(PracticalObjective, InvalidWeightsAndOptionsAreRejected) {
  CaseConfig c = PresetCase("paper-circle");
  c.objective_terms.wheel_rate_weight = -1.0;
  EXPECT_THROW(TrackingProblem{c}, std::invalid_argument);
  EXPECT_THROW(TrackingProblem(PresetCase("paper-circle"),
                               {.wheel_acceleration_constraint_mps2 = -0.1}),
               std::invalid_argument);
}

#ifdef KINETUNE_HAVE_JETS
// The reverse pass against Jets through the templated rollout and objective (TrackingObjective
// over ClosedLoop<Jet>, actuators included). As in tracking_gradient_test.cc, compared at a
// draw where the two rollouts' values agree to 1e-14 (the Jet rollout's exp is libm's).
TEST(PracticalObjective, GradientAgreesWithJets) {
  using Jet = ceres::Jet<double, 8>;
  for (const Variant& v : Variants()) {
    const TrackingProblem problem(v.config);
    const int p = problem.Dimension();
    const auto jet_loop = BuildClosedLoop<Jet>(v.config);
    bool compared = false;
    for (std::uint64_t seed = 41; seed < 141 && !compared; ++seed) {
      const std::vector<double> w = Draw(p, seed);
      std::vector<double> g(p), jet_g(p);
      const double objective = problem.EvaluateWithGradient(w, g);
      double jet_objective = 0;
      std::vector<Jet> params(p);
      for (int start = 0; start < p; start += 8) {
        for (int i = 0; i < p; ++i) {
          params[i] = Jet(w[i]);
          if (i >= start && i < start + 8) params[i].v[i - start] = 1.0;
        }
        const Jet value = TrackingObjective<Jet>(*jet_loop, v.config.objective_terms,
                                                 std::span<const Jet>(params));
        jet_objective = value.a;
        for (int c = 0; c < 8 && start + c < p; ++c) jet_g[start + c] = value.v[c];
      }
      if (!(std::abs(jet_objective - objective) <= 1e-14 * objective)) continue;
      compared = true;
      double scale = 0, error = 0;
      for (int i = 0; i < p; ++i) {
        scale = std::max(scale, std::abs(jet_g[i]));
        error = std::max(error, std::abs(jet_g[i] - g[i]));
      }
      EXPECT_LT(error, 1e-11 * scale) << v.name;
      std::cout << "[practical jets] " << v.name << " (seed " << seed
                << "): gradient " << error / scale << " relative to the inf-norm\n";
    }
    EXPECT_TRUE(compared) << v.name << ": no well-conditioned draw in 100";
  }
}
#endif  // KINETUNE_HAVE_JETS

#ifdef KINETUNE_TEST_WITH_IPOPT
// Kanayama's three gains on the paper circle under an acceleration constraint: Ipopt's
// solution keeps every commanded step within amax dt, where the unconstrained one does not.
TEST(PracticalObjective, IpoptKeepsCommandedAccelerationsWithinTheConstraint) {
  CaseConfig c = PresetCase("paper-circle");
  c.controller.kind = KanayamaKind{};
  const double amax = 0.5;
  const TrackingProblem constrained(c, {.wheel_acceleration_constraint_mps2 = amax});
  const TrackingProblem free_problem(c);
  solvers::IpoptOptions o;
  o.stop.max_iterations = 100;
  const std::vector<double> start = {1.0, 4.0, 2.0};
  const solvers::Summary s =
      solvers::IpoptSolver(o).Minimize(constrained, solvers::Start::Point(start));
  ASSERT_FALSE(s.best_x.empty()) << s.message;
  EXPECT_EQ(s.counters.at("best_is_feasible"), 1) << s.message;
  const solvers::Summary f =
      solvers::IpoptSolver(o).Minimize(free_problem, solvers::Start::Point(start));
  ASSERT_FALSE(f.best_x.empty()) << f.message;
  const auto max_acceleration = [&](const std::vector<double>& x) {
    return ComputeMetrics(*BuildClosedLoop<double>(c), x).max_wheel_acceleration;
  };
  EXPECT_LE(max_acceleration(s.best_x), amax + o.constraint_tolerance);
  EXPECT_GT(max_acceleration(f.best_x), amax);
  std::cout << "[practical ipopt] constrained J " << s.best_f << ", max acceleration "
            << max_acceleration(s.best_x) << " m/s^2; unconstrained J " << f.best_f << ", "
            << max_acceleration(f.best_x) << " m/s^2\n";
}
#endif  // KINETUNE_TEST_WITH_IPOPT

}  // namespace
}  // namespace kinetune::toolbox

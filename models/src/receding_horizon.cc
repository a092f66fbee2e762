#include "kinetune/models/receding_horizon.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "kinetune/models/cholesky_solve.h"
#include "kinetune/models/euler_integrator.h"
#include "kinetune/models/tracking_error.h"

namespace kinetune::models {

namespace {

constexpr int kMaxVariables = 2 * RecedingHorizonParams::kMaxSteps;
// Fixed capacity, dynamic size: on the stack, so that a step allocates nothing.
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxVariables,
                             kMaxVariables>;
using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVariables, 1>;
using Values = std::array<double, kMaxVariables>;

// The cost, and with `jtr` and `jtj` not null the Gauss-Newton terms of the residuals
// (e_1, .., e_h, sqrt(w) (u_j - u_{j-1})): J^T r (half the gradient) and J^T J. The pose's
// sensitivities to the commands are carried forward by the Euler step's own tangent
// (EulerDerivatives): u_j moves only the poses after it.
double Evaluate(const HorizonProblem& p, std::span<const double> u, Vector* jtr, Matrix* jtj) {
  const int h = p.Steps();
  const int n = 2 * h;
  const double w = p.rate_weight;
  const EulerIntegrator<double> euler;
  const EulerDerivatives tangent;
  Values sx{}, sy{}, sth{};        // d(x, y, theta) / du of the current pose
  Values dv{}, domega{};           // d(V, Omega) / du of the current step: u_j's columns only
  double* const rows[3] = {sx.data(), sy.data(), sth.data()};
  if (jtr != nullptr) {
    jtr->setZero(n);
    jtj->setZero(n, n);
  }
  Pose<double> q = p.pose;
  double last_right = p.previous.right, last_left = p.previous.left;
  double cost = 0.0;
  // A lagging servo: its speeds, and their sensitivities to each wheel's own commands (right:
  // the even columns, left: the odd ones), d servo_j / d u_i = (1 - e) e^(j-1-i) for i < j.
  const bool lagged = p.Lagged();
  WheelSpeeds<double> servo = p.servo;
  Values servo_slope{};
  for (int j = 0; j < h; ++j) {
    const int r = 2 * j, l = 2 * j + 1;
    const double right = u[r], left = u[l];
    const double d_right = right - last_right, d_left = left - last_left;
    cost += w * (d_right * d_right + d_left * d_left);
    if (jtr != nullptr && w != 0.0) {
      (*jtr)(r) += w * d_right;
      (*jtr)(l) += w * d_left;
      (*jtj)(r, r) += w;
      (*jtj)(l, l) += w;
      if (j > 0) {
        (*jtr)(r - 2) -= w * d_right;
        (*jtr)(l - 2) -= w * d_left;
        (*jtj)(r - 2, r - 2) += w;
        (*jtj)(l - 2, l - 2) += w;
        (*jtj)(r, r - 2) -= w;
        (*jtj)(l, l - 2) -= w;
      }
    }
    last_right = right;
    last_left = left;
    WheelSpeeds<double> moved{right, left};
    if (lagged) {
      moved = LagTowards(moved, servo, p.lag.mean);
      servo = LagTowards(WheelSpeeds<double>{right, left}, servo, p.lag.last);
    }
    const Twist<double> twist = ToTwist(moved, p.robot);
    const HeadingTrig<double> trig = TrigOf(q.theta);
    if (jtr != nullptr && lagged) {
      // The mean speed's slopes: (1 - m) on this step's command, m times the servo's on the
      // earlier ones; then the servo's own move to the period's end.
      const double m = p.lag.mean, e = p.lag.last;
      const double inverse_axle = 1.0 / p.robot.axle_length_m;
      for (int a = 0; a <= l; ++a) {
        const double slope = a >= r ? 1.0 - m : m * servo_slope[a];
        dv[a] = 0.5 * slope;
        domega[a] = (a % 2 == 0 ? slope : -slope) * inverse_axle;
        servo_slope[a] = a >= r ? 1.0 - e : e * servo_slope[a];
      }
      tangent.Tangent({q, trig, twist, p.dt_s}, nullptr, l + 1, rows, dv.data(), domega.data());
    } else if (jtr != nullptr) {
      dv[r] = dv[l] = 0.5;
      domega[r] = 1.0 / p.robot.axle_length_m;
      domega[l] = -1.0 / p.robot.axle_length_m;
      tangent.Tangent({q, trig, twist, p.dt_s}, nullptr, l + 1, rows, dv.data(), domega.data());
      dv[r] = dv[l] = domega[r] = domega[l] = 0.0;
    }
    q = euler.Advance(q, trig, twist, p.dt_s);
    const Pose<double>& target = p.targets[static_cast<std::size_t>(j)].pose;
    const double ex = target.x - q.x, ey = target.y - q.y;
    const double eth = WrapAngle(target.theta - q.theta);
    // W_j: 1 (exactly, in floating point too) but for the last pose.
    const double weight = j == h - 1 ? p.terminal_weight : 1.0;
    cost += weight * (ex * ex + ey * ey + eth * eth);
    if (jtr != nullptr) {
      // e = r - q: its Jacobian is -S; the columns after u_j are still zero.
      for (int a = 0; a <= l; ++a) {
        (*jtr)(a) -= weight * (sx[a] * ex + sy[a] * ey + sth[a] * eth);
        for (int b = 0; b <= a; ++b) {
          (*jtj)(a, b) += weight * (sx[a] * sx[b] + sy[a] * sy[b] + sth[a] * sth[b]);
        }
      }
    }
  }
  if (jtj != nullptr) {
    // Only the lower triangle was summed (the rate terms' off-diagonals included).
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) (*jtj)(a, b) = (*jtj)(b, a);
    }
  }
  return cost;
}

}  // namespace

bool RecedingHorizonParams::IsValid(std::string* error) const {
  const auto reject = [error](const std::string& field, const std::string& rule) {
    if (error != nullptr) *error = "receding_horizon." + field + " must be " + rule;
    return false;
  };
  if (steps < 0 || steps > kMaxSteps) {
    return reject("steps", "an integer in 1.." + std::to_string(kMaxSteps));
  }
  if (!(rate_weight >= 0) || !std::isfinite(rate_weight)) {
    return reject("rate_weight", "a finite number >= 0");
  }
  if (max_iterations < 1 || max_iterations > 1000) {
    return reject("max_iterations", "an integer in 1..1000");
  }
  if (!(terminal_weight >= 1) || !std::isfinite(terminal_weight)) {
    return reject("terminal_weight", "a finite number >= 1");
  }
  return true;
}

Pose<double> PredictStep(const HorizonProblem& problem, const Pose<double>& q,
                         const WheelSpeeds<double>& u, WheelSpeeds<double>* servo) {
  WheelSpeeds<double> moved = u;
  if (problem.Lagged()) {
    moved = LagTowards(u, *servo, problem.lag.mean);
    *servo = LagTowards(u, *servo, problem.lag.last);
  }
  return EulerIntegrator<double>().Advance(q, TrigOf(q.theta), ToTwist(moved, problem.robot),
                                           problem.dt_s);
}

double HorizonCost(const HorizonProblem& problem, std::span<const double> u) {
  return Evaluate(problem, u, nullptr, nullptr);
}

void HorizonGradient(const HorizonProblem& problem, std::span<const double> u,
                     std::span<double> gradient) {
  Vector jtr;
  Matrix jtj;
  Evaluate(problem, u, &jtr, &jtj);
  for (int i = 0; i < jtr.size(); ++i) gradient[static_cast<std::size_t>(i)] = 2 * jtr(i);
}

double MinimiseHorizon(const HorizonProblem& problem, int max_iterations, std::span<double> u) {
  const int n = 2 * problem.Steps();
  const double limit = problem.wheel_limit_mps;
  for (int i = 0; i < n; ++i) u[i] = std::clamp(u[i], -limit, limit);
  Vector jtr;
  Matrix jtj;
  double cost = Evaluate(problem, u, &jtr, &jtj);
  double damping = 1e-3;
  Values trial{};
  Values step;
  std::array<double, kMaxVariables * kMaxVariables> a;
  std::array<int, kMaxVariables> free{};
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    // A command held at a bound by a gradient pointing out of the box stays there.
    int num_free = 0;
    double largest = 0.0;
    for (int i = 0; i < n; ++i) {
      const bool held = (u[i] <= -limit && jtr(i) > 0) || (u[i] >= limit && jtr(i) < 0);
      if (held) continue;
      free[num_free++] = i;
      largest = std::max(largest, std::abs(jtr(i)));
    }
    if (num_free == 0 || largest <= 1e-14 * std::max(1.0, cost)) break;
    bool improved = false;
    double decrease = 0.0;
    while (damping < 1e12) {
      // The damped system over the free commands, row-major with stride num_free, solved by
      // cholesky_solve.h's loops: the exported horizon (horizon_code.cc) runs the same ones.
      for (int i = 0; i < num_free; ++i) {
        double* const row = a.data() + i * num_free;
        for (int j = 0; j < num_free; ++j) row[j] = jtj(free[i], free[j]);
        row[i] += damping * (jtj(free[i], free[i]) + 1e-9);
        step[i] = -jtr(free[i]);
      }
      if (!CholeskySolve(a.data(), num_free, num_free, step.data())) {
        damping *= 10;
        continue;
      }
      std::copy(u.begin(), u.begin() + n, trial.begin());
      for (int i = 0; i < num_free; ++i) {
        trial[free[i]] = std::clamp(u[free[i]] + step[i], -limit, limit);
      }
      const double c = Evaluate(problem, std::span<const double>(trial.data(), n), nullptr,
                                nullptr);
      if (c < cost) {
        decrease = cost - c;
        std::copy(trial.begin(), trial.begin() + n, u.begin());
        cost = Evaluate(problem, u, &jtr, &jtj);
        damping = std::max(damping / 3, 1e-9);
        improved = true;
        break;
      }
      damping *= 4;
    }
    if (!improved || decrease <= 1e-12 * cost) break;
  }
  return cost;
}

}  // namespace kinetune::models

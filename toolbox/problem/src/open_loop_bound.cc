#include "kinetune/toolbox/problem/open_loop_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "kinetune/models/diff_drive.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/models/integrator.h"
#include "kinetune/models/tracking_error.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/case_builder.h"

namespace kinetune::toolbox {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();


}  // namespace

OpenLoopProblem::OpenLoopProblem(const CaseConfig& config, double wheel_speed_bound_mps)
    : name_(config.name + "/open-loop"),
      reference_(SampleCaseReference(config)),
      initial_pose_(config.initial_pose),
      dt_s_(config.timing.dt_s),
      axle_length_m_(config.robot.axle_length_m),
      horizon_(config.timing.horizon),
      lead_(config.timing.reference_lead),
      euler_(config.integrator == "euler"),
      bound_(wheel_speed_bound_mps) {
  if (config.integrator != "euler" && config.integrator != "exact_zoh") {
    throw std::invalid_argument("OpenLoopProblem: integrator '" + config.integrator +
                                "' has no derivatives here; use euler or exact_zoh");
  }
  // A saturating controller can reach no wheel speed beyond its limit.
  const double limit = config.controller.type == "mlp" ? config.controller.mlp.wheel_speed_limit_mps
                       : config.controller.type == "linear"
                           ? config.controller.linear.wheel_speed_limit_mps
                           : 0.0;
  if (limit > 0) bound_ = limit;
  if (!(bound_ > 0) || !std::isfinite(bound_)) {
    throw std::invalid_argument("OpenLoopProblem: the wheel-speed bound must be finite and > 0");
  }
}

solvers::Bounds OpenLoopProblem::GetBounds() const {
  return {std::vector<double>(Dimension(), -bound_), std::vector<double>(Dimension(), bound_)};
}

std::vector<double> OpenLoopProblem::FeedforwardWheels() const {
  std::vector<double> u(Dimension());
  const models::DiffDriveParams robot{axle_length_m_, 0.05};
  for (int k = 0; k < horizon_; ++k) {
    const models::WheelSpeeds<double> w =
        models::ToWheelSpeeds((*reference_)[k + lead_].twist, robot);
    u[2 * k] = std::clamp(w.right, -bound_, bound_);
    u[2 * k + 1] = std::clamp(w.left, -bound_, bound_);
  }
  return u;
}

double OpenLoopProblem::Evaluate(std::span<const double> u) const {
  std::vector<double> r(3 * horizon_);
  if (!EvaluateResiduals(u, r, {})) return kInf;
  // Summed as EvaluateWithGradient sums it, so that both give the same bits.
  double sum = 0;
  for (double v : r) sum += v * v;
  return std::isfinite(sum) ? sum : kInf;
}

double OpenLoopProblem::EvaluateWithGradient(std::span<const double> u,
                                             std::span<double> gradient) const {
  const int m = NumResiduals();
  const int p = Dimension();
  std::vector<double> r(m), jac(static_cast<std::size_t>(m) * p);
  std::fill(gradient.begin(), gradient.end(), 0.0);
  if (!EvaluateResiduals(u, r, jac)) return kInf;
  double sum = 0;
  for (int i = 0; i < m; ++i) {
    sum += r[i] * r[i];
    const double* row = jac.data() + static_cast<std::size_t>(i) * p;
    for (int j = 0; j < p; ++j) gradient[j] += 2.0 * r[i] * row[j];
  }
  return std::isfinite(sum) ? sum : kInf;
}

bool OpenLoopProblem::EvaluateResiduals(std::span<const double> u, std::span<double> residuals,
                                        std::span<double> jacobian) const {
  const int n = horizon_;
  const int p = Dimension();
  if (static_cast<int>(u.size()) != p || static_cast<int>(residuals.size()) != 3 * n ||
      (!jacobian.empty() && jacobian.size() != static_cast<std::size_t>(3 * n) * p)) {
    throw std::invalid_argument("OpenLoopProblem::EvaluateResiduals: wrong sizes");
  }
  const double factor = 1.0 / std::sqrt(2.0 * n);
  const double dt = dt_s_;
  const bool with_jacobian = !jacobian.empty();
  // dq[k]/du, 3 rows of p.
  std::vector<double> sx, sy, sth;
  if (with_jacobian) {
    sx.assign(p, 0.0);
    sy.assign(p, 0.0);
    sth.assign(p, 0.0);
  }
  models::Pose<double> q = initial_pose_;
  bool finite = true;
  for (int k = 0; k < n; ++k) {
    const models::ReferenceSample& ref = (*reference_)[k + lead_];
    const models::Pose<double> e = models::GlobalError(ref.pose, q);
    residuals[3 * k] = factor * e.x;
    residuals[3 * k + 1] = factor * e.y;
    residuals[3 * k + 2] = factor * e.theta;
    finite = finite && std::isfinite(e.x + e.y + e.theta);
    if (with_jacobian) {
      // de[k]/du = -dq[k]/du (the heading wrap has slope 1); u[j >= 2k] does not move q[k].
      double* rows[3] = {jacobian.data() + static_cast<std::size_t>(3 * k) * p,
                         jacobian.data() + static_cast<std::size_t>(3 * k + 1) * p,
                         jacobian.data() + static_cast<std::size_t>(3 * k + 2) * p};
      for (int j = 0; j < p; ++j) {
        rows[0][j] = -factor * sx[j];
        rows[1][j] = -factor * sy[j];
        rows[2][j] = -factor * sth[j];
      }
    }
    const double right = u[2 * k];
    const double left = u[2 * k + 1];
    const double v = (right + left) * 0.5;
    const double omega = (right - left) / axle_length_m_;
    const models::HeadingTrig<double> trig = models::TrigOf(q.theta);
    const int jr = 2 * k;
    const int jl = 2 * k + 1;
    const double inv_axle = 1.0 / axle_length_m_;
    if (euler_) {
      const double step = v * dt;
      if (with_jacobian) {
        const double vs = v * trig.sin * dt;
        const double vc = v * trig.cos * dt;
        for (int j = 0; j < jr; ++j) {
          sx[j] -= vs * sth[j];
          sy[j] += vc * sth[j];
        }
        // Columns 2k, 2k + 1: dV = 0.5 (dVR + dVL), dOmega = (dVR - dVL) / L.
        sx[jr] = 0.5 * dt * trig.cos;
        sx[jl] = 0.5 * dt * trig.cos;
        sy[jr] = 0.5 * dt * trig.sin;
        sy[jl] = 0.5 * dt * trig.sin;
        sth[jr] = dt * inv_axle;
        sth[jl] = -dt * inv_axle;
      }
      q = {q.x + step * trig.cos, q.y + step * trig.sin, q.theta + omega * dt};
    } else {
      const double half_turn = omega * (0.5 * dt);
      const models::HeadingTrig<double> half = models::TrigOf(half_turn);
      const double sinc = models::Sinc(half_turn, half.sin);
      const double chord = v * dt * sinc;
      const double mc = trig.cos * half.cos - trig.sin * half.sin;
      const double ms = trig.sin * half.cos + trig.cos * half.sin;
      if (with_jacobian) {
        // Earlier columns move theta only: d(mid heading) = dtheta.
        for (int j = 0; j < jr; ++j) {
          sx[j] -= chord * ms * sth[j];
          sy[j] += chord * mc * sth[j];
        }
        const double slope = models::SincSlope(half_turn, half.sin, half.cos);
        for (const int j : {jr, jl}) {
          const double dv = 0.5;
          const double dw = j == jr ? inv_axle : -inv_axle;
          const double dhalf = 0.5 * dt * dw;
          const double dchord = dt * (sinc * dv + v * slope * dhalf);
          sx[j] = mc * dchord - chord * ms * dhalf;
          sy[j] = ms * dchord + chord * mc * dhalf;
          sth[j] = dt * dw;
        }
      }
      q = {q.x + chord * mc, q.y + chord * ms, q.theta + omega * dt};
    }
  }
  if (!finite) {
    std::fill(residuals.begin(), residuals.end(), kInf);
    if (with_jacobian) std::fill(jacobian.begin(), jacobian.end(), 0.0);
  }
  return finite;
}

OpenLoopBoundOptions ReportBoundOptions() {
  OpenLoopBoundOptions o;
  o.solver = solvers::HasSolver("ceres") ? "ceres" : solvers::HasSolver("ipopt") ? "ipopt" : "";
  o.starts = 1;
  o.parallel = false;
  return o;
}

OpenLoopBound ComputeOpenLoopBound(const CaseConfig& config, const OpenLoopBoundOptions& o) {
  const OpenLoopProblem problem(config, o.wheel_speed_bound_mps);
  solvers::OptionMap options = {{"starts", static_cast<double>(o.starts)},
                                {"start_scale", o.start_scale},
                                {"seed", static_cast<double>(o.seed)},
                                {"max_iterations", static_cast<double>(o.max_iterations)},
                                {"parallel", o.parallel},
                                {"threads", static_cast<double>(o.threads)}};
  std::string error;
  const std::unique_ptr<solvers::Solver> solver = solvers::MakeSolver(o.solver, options, &error);
  if (!solver) throw std::invalid_argument("open-loop bound: " + error);
  OpenLoopBound bound;
  bound.summary = solver->Minimize(problem, solvers::Start::Point(problem.FeedforwardWheels()));
  if (bound.summary.best_x.empty() || !std::isfinite(bound.summary.best_f)) {
    throw std::runtime_error("open-loop bound of '" + config.name +
                             "' failed: " + bound.summary.message);
  }
  bound.J = bound.summary.best_f;
  bound.wheels = bound.summary.best_x;
  // A multi-start reports each start as a stage; a single start is the run itself.
  if (bound.summary.stages.empty()) {
    bound.start_J.push_back(bound.J);
  } else {
    for (const solvers::Summary& s : bound.summary.stages) bound.start_J.push_back(s.best_f);
  }
  for (double j : bound.start_J) {
    if (j <= 1.01 * bound.J) ++bound.starts_within_1_percent;
  }
  for (double v : bound.wheels) {
    bound.max_wheel_speed = std::max(bound.max_wheel_speed, std::abs(v));
  }
  bound.bound_active = bound.max_wheel_speed >= problem.wheel_speed_bound() * (1 - 1e-9);
  return bound;
}

}  // namespace kinetune::toolbox

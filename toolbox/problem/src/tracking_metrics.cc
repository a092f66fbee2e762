#include "kinetune/toolbox/problem/tracking_metrics.h"

#include <algorithm>
#include <cmath>

namespace kinetune::toolbox {

TrackingMetrics ComputeMetrics(const models::ClosedLoop<double>& loop,
                               std::span<const double> params, const ObjectiveTerms& terms) {
  TrackingMetrics m;
  const int n = loop.timing().horizon;
  double sum_sq = 0;  // summed exactly as TrackingCost sums it, so both give the same J
  double sum_du2 = 0;
  double max_step = 0;
  models::WheelSpeeds<double> previous{0.0, 0.0};
  m.q_final = loop.Run(params, [&](const models::StepRecord<double>& s) {
    sum_sq += s.error.x * s.error.x + s.error.y * s.error.y + s.error.theta * s.error.theta;
    const double pos_err = std::hypot(s.error.x, s.error.y);
    m.mse_ex += s.error.x * s.error.x;
    m.mse_ey += s.error.y * s.error.y;
    m.mse_eth += s.error.theta * s.error.theta;
    m.max_pos_err = std::max(m.max_pos_err, pos_err);
    if (s.k == n - 1) m.final_err_pos = pos_err;
    m.effort_mean_sq_wheel += s.wheels.right * s.wheels.right + s.wheels.left * s.wheels.left;
    m.max_wheel_speed =
        std::max({m.max_wheel_speed, std::abs(s.wheels.right), std::abs(s.wheels.left)});
    m.mean_linear_speed += s.twist.v;
    const double d_right = s.wheels.right - previous.right;
    const double d_left = s.wheels.left - previous.left;
    sum_du2 += d_right * d_right + d_left * d_left;
    max_step = std::max({max_step, std::abs(d_right), std::abs(d_left)});
    previous = s.wheels;
    m.max_commanded_wheel_speed = std::max(
        {m.max_commanded_wheel_speed, std::abs(s.command.right), std::abs(s.command.left)});
  });
  m.mse_ex /= n;
  m.mse_ey /= n;
  m.mse_eth /= n;
  m.effort_mean_sq_wheel /= n;
  m.mean_linear_speed /= n;
  m.J = sum_sq * (0.5 / n);
  m.max_wheel_acceleration = max_step / loop.timing().dt_s;
  m.wheel_rate_rms = std::sqrt(sum_du2 / (2.0 * n));
  // The objective's own sums, in its order (TrackingObjective), for the same bits.
  m.objective = terms.Any() ? TrackingObjective<double>(loop, terms, params) : m.J;
  return m;
}

}  // namespace kinetune::toolbox

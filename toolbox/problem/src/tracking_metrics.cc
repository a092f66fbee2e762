#include "kinetune/toolbox/problem/tracking_metrics.h"

#include <algorithm>
#include <cmath>

namespace kinetune::toolbox {

void MetricsAccumulator::Add(const models::StepRecord<double>& s) {
  TrackingMetrics& m = m_;
  sum_sq_ += s.error.x * s.error.x + s.error.y * s.error.y + s.error.theta * s.error.theta;
  const double pos_err = std::hypot(s.error.x, s.error.y);
  m.mse_ex += s.error.x * s.error.x;
  m.mse_ey += s.error.y * s.error.y;
  m.mse_eth += s.error.theta * s.error.theta;
  m.max_pos_err = std::max(m.max_pos_err, pos_err);
  if (s.k == n_ - 1) m.final_err_pos = pos_err;
  m.effort_mean_sq_wheel += s.wheels.right * s.wheels.right + s.wheels.left * s.wheels.left;
  m.max_wheel_speed =
      std::max({m.max_wheel_speed, std::abs(s.wheels.right), std::abs(s.wheels.left)});
  m.mean_linear_speed += s.twist.v;
  const double d_right = s.wheels.right - previous_.right;
  const double d_left = s.wheels.left - previous_.left;
  sum_du2_ += d_right * d_right + d_left * d_left;
  max_step_ = std::max({max_step_, std::abs(d_right), std::abs(d_left)});
  previous_ = s.wheels;
  m.max_commanded_wheel_speed = std::max(
      {m.max_commanded_wheel_speed, std::abs(s.command.right), std::abs(s.command.left)});
}

TrackingMetrics MetricsAccumulator::Finish(const models::Pose<double>& q_final,
                                           const ObjectiveTerms& terms) const {
  TrackingMetrics m = m_;
  const double sum_u2 = m.effort_mean_sq_wheel;
  m.mse_ex /= n_;
  m.mse_ey /= n_;
  m.mse_eth /= n_;
  m.effort_mean_sq_wheel /= n_;
  m.mean_linear_speed /= n_;
  m.J = sum_sq_ * (0.5 / n_);
  m.max_wheel_acceleration = max_step_ / dt_s_;
  m.wheel_rate_rms = std::sqrt(sum_du2_ / (2.0 * n_));
  models::RolloutSums sums;
  sums.error_sq = sum_sq_;
  sums.wheel_sq = sum_u2;
  sums.wheel_step_sq = sum_du2_;
  m.objective = ObjectiveOfSums(terms, n_, sums);
  m.q_final = q_final;
  return m;
}

TrackingMetrics ComputeMetrics(const models::ClosedLoop<double>& loop,
                               std::span<const double> params, const ObjectiveTerms& terms) {
  MetricsAccumulator sums(loop.timing().horizon, loop.timing().dt_s);
  const models::Pose<double> q_final =
      loop.Run(params, [&](const models::StepRecord<double>& s) { sums.Add(s); });
  return sums.Finish(q_final, terms);
}

}  // namespace kinetune::toolbox

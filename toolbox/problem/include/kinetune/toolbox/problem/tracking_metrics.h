#pragma once
// The objective of paper eq. 38 as paper-preset section 5 defines it,
//   J = 1 / (2 N) * sum_{k=0}^{N-1} (ex[k]^2 + ey[k]^2 + eth[k]^2),
// with the global errors e[k] = r[k + lead] - q[k] (heading wrapped), and the side metrics the
// paper's figures report.

#include <span>

#include "kinetune/models/closed_loop.h"

namespace kinetune::toolbox {

/// J of one rollout. Templated so that derivative-carrying scalars flow through; returns
/// NaN/Inf as computed (TrackingProblem turns non-finite values into +infinity).
template <typename T>
T TrackingCost(const models::ClosedLoop<T>& loop, std::span<const T> params) {
  T sum_sq = T(0.0);
  loop.Run(params, [&sum_sq](const models::StepRecord<T>& s) {
    sum_sq += s.error.x * s.error.x + s.error.y * s.error.y + s.error.theta * s.error.theta;
  });
  return sum_sq * (0.5 / loop.timing().horizon);
}

struct TrackingMetrics {
  double J = 0;                      ///< eq. 38, preset reading
  double mse_ex = 0;                 ///< mean of ex^2 over the horizon
  double mse_ey = 0;                 ///< mean of ey^2
  double mse_eth = 0;                ///< mean of eth^2 (wrapped)
  double max_pos_err = 0;            ///< max over k of |(ex, ey)| (m)
  double final_err_pos = 0;          ///< |(ex, ey)| at k = N - 1, the last summed sample (m)
  double effort_mean_sq_wheel = 0;   ///< mean of VR^2 + VL^2 (m^2/s^2)
  double max_wheel_speed = 0;        ///< max over k of max(|VR|, |VL|) (m/s)
  double mean_linear_speed = 0;      ///< mean of V (m/s)
  models::Pose<double> q_final;      ///< q[N], the pose after the last control
};

/// All metrics of one rollout with parameters `params`.
TrackingMetrics ComputeMetrics(const models::ClosedLoop<double>& loop,
                               std::span<const double> params);

}  // namespace kinetune::toolbox

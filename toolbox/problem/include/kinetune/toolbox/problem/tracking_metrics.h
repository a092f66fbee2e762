#pragma once
// The objective of paper eq. 38 as paper-preset section 5 defines it,
//   J = 1 / (2 N) * sum_{k=0}^{N-1} (ex[k]^2 + ey[k]^2 + eth[k]^2),
// with the global errors e[k] = r[k + lead] - q[k] (heading wrapped), the case's objective
// (J plus the optional terms of ObjectiveTerms, case_config.h) and the side metrics the paper's
// figures report, with the practical ones (wheel accelerations, wheel-speed rate).

#include <span>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/models/closed_loop.h"
#include "kinetune/toolbox/config/case_config.h"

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

/// The objective of one rollout: J plus `terms` over the applied wheel speeds (u[-1] = 0),
/// summed in the order RolloutDerivatives sums it, so both give the same bits. No terms: J,
/// TrackingCost's value bit for bit.
template <typename T>
T TrackingObjective(const models::ClosedLoop<T>& loop, const ObjectiveTerms& terms,
                    std::span<const T> params) {
  if (!terms.Any()) return TrackingCost(loop, params);
  T sum_sq = T(0.0);
  T sum_u2 = T(0.0);   // sum_k VR^2 + VL^2
  T sum_du2 = T(0.0);  // sum_k (VR[k] - VR[k-1])^2 + (VL[k] - VL[k-1])^2
  models::WheelSpeeds<T> previous{T(0.0), T(0.0)};
  loop.Run(params, [&](const models::StepRecord<T>& s) {
    sum_sq += s.error.x * s.error.x + s.error.y * s.error.y + s.error.theta * s.error.theta;
    sum_u2 += s.wheels.right * s.wheels.right + s.wheels.left * s.wheels.left;
    const T d_right = s.wheels.right - previous.right;
    const T d_left = s.wheels.left - previous.left;
    sum_du2 += d_right * d_right + d_left * d_left;
    previous = s.wheels;
  });
  const double mean = 0.5 / loop.timing().horizon;
  return sum_sq * mean +
         (terms.control_effort_weight * sum_u2 + terms.wheel_rate_weight * sum_du2) * mean;
}

/// TrackingObjective from a rollout's sums (models/batch_rollout.h), with the same operations
/// in the same order: the same bits.
inline double ObjectiveOfSums(const ObjectiveTerms& terms, int horizon,
                              const models::RolloutSums& sums) {
  if (!terms.Any()) return sums.error_sq * (0.5 / horizon);
  const double mean = 0.5 / horizon;
  return sums.error_sq * mean +
         (terms.control_effort_weight * sums.wheel_sq +
          terms.wheel_rate_weight * sums.wheel_step_sq) *
             mean;
}

struct TrackingMetrics {
  double J = 0;                      ///< eq. 38, preset reading
  double mse_ex = 0;                 ///< mean of ex^2 over the horizon
  double mse_ey = 0;                 ///< mean of ey^2
  double mse_eth = 0;                ///< mean of eth^2 (wrapped)
  double max_pos_err = 0;            ///< max over k of |(ex, ey)| (m)
  double final_err_pos = 0;          ///< |(ex, ey)| at k = N - 1, the last summed sample (m)
  double effort_mean_sq_wheel = 0;   ///< mean of VR^2 + VL^2 (m^2/s^2)
  double max_wheel_speed = 0;        ///< max over k of max(|VR|, |VL|) (m/s), as applied
  double mean_linear_speed = 0;      ///< mean of V (m/s)
  /// max over k of max(|VR[k] - VR[k-1]|, |VL[k] - VL[k-1]|) / dt (m/s^2), VR[-1] = VL[-1] = 0
  double max_wheel_acceleration = 0;
  /// sqrt of the mean over k and both wheels of (V[k] - V[k-1])^2 (m/s), V[-1] = 0
  double wheel_rate_rms = 0;
  /// max over k of max(|VR|, |VL|) as the controller commanded them, before the robot's
  /// actuators (m/s); max_wheel_speed unless the case limits or delays the wheels
  double max_commanded_wheel_speed = 0;
  /// J plus the case's objective terms (what a solver minimises); J when there are none
  double objective = 0;
  models::Pose<double> q_final;      ///< q[N], the pose after the last control
};

/// The metrics' running sums over a rollout's StepRecords, for ComputeMetrics and for callers
/// that run the loop themselves (on a physics plant, models/plant.h).
class MetricsAccumulator {
 public:
  MetricsAccumulator(int horizon, double dt_s) : n_(horizon), dt_s_(dt_s) {}
  void Add(const models::StepRecord<double>& s);
  /// The metrics of the records added; `objective` is J plus `terms` from the same sums
  /// (ObjectiveOfSums: TrackingObjective's bits).
  TrackingMetrics Finish(const models::Pose<double>& q_final, const ObjectiveTerms& terms) const;

 private:
  int n_;
  double dt_s_;
  TrackingMetrics m_;
  double sum_sq_ = 0;  // summed exactly as TrackingCost sums it, so both give the same J
  double sum_du2_ = 0;
  double max_step_ = 0;
  models::WheelSpeeds<double> previous_{0.0, 0.0};
};

/// All metrics of one rollout with parameters `params`; `terms` enter `objective` only.
TrackingMetrics ComputeMetrics(const models::ClosedLoop<double>& loop,
                               std::span<const double> params, const ObjectiveTerms& terms = {});

}  // namespace kinetune::toolbox

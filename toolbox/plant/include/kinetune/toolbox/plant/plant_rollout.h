#pragma once
// A case's closed loop run on a physics plant (models/plant.h), measured as the model's rollouts
// are (tracking_metrics.h, time_series.h), plus what only a plant has: the motors' torques,
// how often they were at their limit, how much the wheels slipped.

#include <span>
#include <string>
#include <vector>

#include "kinetune/models/closed_loop.h"
#include "kinetune/models/plant.h"
#include "kinetune/toolbox/design/time_series.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"

namespace kinetune::toolbox {

struct PlantMetrics {
  /// J and the side metrics of the rollout on the plant, from the measured poses and the wheel
  /// speeds the wheels made
  TrackingMetrics tracking;
  /// share of all physics steps (both wheels counted) with a motor at its torque limit
  double torque_saturated_fraction = 0;
  /// max over the rollout of the wheels' slip speed at the floor contact (m/s)
  double max_slip_mps = 0;
  /// max over the periods of |mean motor torque| (N m)
  double max_mean_torque_nm = 0;
  /// false when the physics failed (the tracking numbers are then NaN)
  bool ok = true;
};

/// The rollout of `loop` with `params` on `plant` (reset to the loop's initial pose first).
PlantMetrics ComputePlantMetrics(const models::ClosedLoop<double>& loop,
                                 std::span<const double> params, models::PlantSession& plant,
                                 const ObjectiveTerms& terms = {});

struct PlantTimeSeries {
  TimeSeries series;                     ///< wheels: what the wheels made; commanded: c[k]
  std::vector<models::PlantStep> steps;  ///< the plant's record of each period
};

PlantTimeSeries SimulateOnPlant(const models::ClosedLoop<double>& loop,
                                std::span<const double> params, models::PlantSession& plant);

/// ToCsv's table (time_series.h) with the plant's columns appended: torque_r_nm, torque_l_nm
/// (means over the period), torque_saturated_fraction, max_slip_mps.
std::string ToCsv(const PlantTimeSeries& series, double dt_s);

}  // namespace kinetune::toolbox

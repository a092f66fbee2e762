#pragma once
// The whole rollout as a table (the data behind the paper's figures 5-14): pose, reference,
// errors, wheel speeds and twist at every control step, and the reference's feedforward twist
// (what a controller with v_ref / w_ref inputs read, and what an exported controller is given).

#include <span>
#include <string>
#include <vector>

#include "kinetune/models/closed_loop.h"

namespace kinetune::toolbox {

struct TimeSeriesRow {
  int k;
  double t_s;
  models::Pose<double> pose;
  models::Pose<double> reference;
  models::Pose<double> error;        ///< global frame, heading wrapped
  models::Pose<double> error_robot;  ///< eq. 22
  models::WheelSpeeds<double> wheels;
  models::WheelSpeeds<double> wheel_rates_radps;
  models::Twist<double> twist;
  models::Twist<double> reference_twist;  ///< feedforward twist of the reference chased at k
  /// what the controller commanded at k; `wheels` are what the robot's actuators applied
  /// (the same unless the case sets the robot's limits or delay)
  models::WheelSpeeds<double> commanded;
};

struct TimeSeries {
  std::vector<TimeSeriesRow> rows;
  models::Pose<double> final_pose;  ///< q[N]
};

TimeSeries Simulate(const models::ClosedLoop<double>& loop, std::span<const double> params);

/// The row of step record `s` (Simulate's, and that of a rollout run elsewhere: on a plant).
TimeSeriesRow ToRow(const models::StepRecord<double>& s, double dt_s,
                    const models::DiffDriveParams& robot);

/// CSV with a header line; the final pose q[N] is the last row, its controls left empty.
std::string ToCsv(const TimeSeries& series, double dt_s);

}  // namespace kinetune::toolbox

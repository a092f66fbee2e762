#pragma once
// Reference trajectories: the pose to track and the feedforward twist at time t.

#include <limits>
#include <string>

#include "kinetune/models/pose.h"

namespace kinetune::models {

/// What the robot should be doing at one instant.
struct ReferenceSample {
  Pose<double> pose;    ///< reference pose (heading unwrapped where the path allows it)
  Twist<double> twist;  ///< feedforward linear and angular speed along the path
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;

  virtual std::string Name() const = 0;
  /// The reference at time t_s (seconds); t_s must lie in [StartTime(), EndTime()].
  virtual ReferenceSample At(double t_s) const = 0;
  /// First and last time at which the trajectory is defined (infinite for analytic paths).
  virtual double StartTime() const { return -std::numeric_limits<double>::infinity(); }
  virtual double EndTime() const { return std::numeric_limits<double>::infinity(); }
};

}  // namespace kinetune::models

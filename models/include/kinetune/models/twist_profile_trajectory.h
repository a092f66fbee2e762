#pragma once
// A reference that drives itself: its feedforward twist is given as a function of time,
//   v(t) = speed + sum_i speed_terms[i](t),   w(t) = turn_rate + sum_i turn_rate_terms[i](t),
// each term a sine that is active on a window of time, and its pose is the unicycle driven by
// that twist from `start`. So the heading always follows the direction of motion (v >= 0 is
// a validity rule) and (v, w) is exactly the feedforward of the path. Circles, straights,
// weaves, lane changes, loops and smooth random curves with a bounded speed and turn rate are
// all such paths: the training suites generate them (toolbox/config/suite_config.h).

#include <limits>
#include <string>
#include <vector>

#include "kinetune/models/trajectory.h"

namespace kinetune::models {

/// amplitude * sin(2 pi (t - start_s) / period_s + phase_rad) for start_s <= t <= end_s, 0
/// elsewhere. A window of one whole period with phase 0 is a pulse that returns to zero
/// (a lane change in the turn rate).
struct SineTerm {
  double amplitude = 0.0;
  double period_s = 1.0;
  double phase_rad = 0.0;
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();

  double At(double t_s) const;
  /// The integral of At over [0, t_s] (closed form).
  double IntegralTo(double t_s) const;
};

struct TwistProfileParams {
  Pose<double> start{0.0, 0.0, 0.0};
  double duration_s = 100.0;   ///< the path is defined on [0, duration_s]
  double speed_mps = 0.1;      ///< mean linear speed
  std::vector<SineTerm> speed_terms;
  double turn_rate_radps = 0.0;  ///< mean angular speed (positive turns left)
  std::vector<SineTerm> turn_rate_terms;

  /// Finite values, duration in (0, 1e5] s, periods > 0, start_s <= end_s, at most 64 terms
  /// per profile, and a speed that can never be negative: speed >= sum of |speed amplitudes|.
  bool IsValid(std::string* error) const;
};

class TwistProfileTrajectory final : public Trajectory {
 public:
  explicit TwistProfileTrajectory(TwistProfileParams params);  // throws std::invalid_argument
  std::string Name() const override { return "twist_profile"; }
  ReferenceSample At(double t_s) const override;
  double StartTime() const override { return 0.0; }
  double EndTime() const override { return params_.duration_s; }

 private:
  double Speed(double t_s) const;
  double Heading(double t_s) const;  // closed form: start heading plus the integral of w
  // Position at t from the table point at or before t: Simpson's rule over the remainder.
  Pose<double> PoseAt(double t_s) const;
  // Simpson's rule for the position over [t0, t1] (one cell at most), added to (x, y).
  void Advance(double t0, double t1, double& x, double& y) const;

  const TwistProfileParams params_;
  double step_s_ = 0.0;          // the table's spacing
  std::vector<double> table_x_;  // x and y at t = i step_s_ (composite Simpson)
  std::vector<double> table_y_;
};

}  // namespace kinetune::models

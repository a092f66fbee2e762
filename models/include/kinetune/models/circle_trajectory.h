#pragma once
// Case study 1 (paper section 7, preset section 2): a circle travelled counter-clockwise,
//   xr = cx + R cos(w t),  yr = cy + R sin(w t),  thetar = pi/2 + w t,
// with vr = R w and wr = w. The paper's circle: R = 1 m, w = 0.1 rad/s, centre at the origin.
// A negative w runs the circle clockwise: the heading is then w t - pi/2 (the direction of
// motion) and vr = R |w|, so that the reference always drives forwards.

#include "kinetune/models/trajectory.h"

namespace kinetune::models {

struct CircleParams {
  double radius_m = 1.0;
  double angular_rate_radps = 0.1;
  double center_x_m = 0.0;
  double center_y_m = 0.0;

  bool IsValid(std::string* error) const;
};

class CircleTrajectory final : public Trajectory {
 public:
  explicit CircleTrajectory(const CircleParams& params);  // throws std::invalid_argument
  std::string Name() const override { return "circle"; }
  ReferenceSample At(double t_s) const override;

 private:
  const CircleParams params_;
};

}  // namespace kinetune::models

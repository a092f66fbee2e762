#pragma once
// Case study 2 (paper section 7, preset section 2): a lemniscate (figure eight),
//   xr = cx + ax sin(2 pi t / T),  yr = cy + ay sin(4 pi t / T),
//   thetar = atan2(dyr/dt, dxr/dt) from the analytic derivatives,
// vr = |(dxr, dyr)| and wr = (dx ddy - dy ddx) / vr^2. The paper's: cx = ax = 0.75 m,
// cy = 0, ay = 1 m, T = 50 s. The heading is atan2's, in (-pi, pi]: it jumps by 2 pi where the
// path heads due west, which the wrapped tracking error (eq. 21) makes harmless.

#include "kinetune/models/trajectory.h"

namespace kinetune::models {

struct LemniscateParams {
  double center_x_m = 0.75;
  double center_y_m = 0.0;
  double amplitude_x_m = 0.75;
  double amplitude_y_m = 1.0;
  double period_s = 50.0;

  bool IsValid(std::string* error) const;
};

class LemniscateTrajectory final : public Trajectory {
 public:
  explicit LemniscateTrajectory(const LemniscateParams& params);  // throws std::invalid_argument
  std::string Name() const override { return "lemniscate"; }
  ReferenceSample At(double t_s) const override;

 private:
  const LemniscateParams params_;
};

}  // namespace kinetune::models

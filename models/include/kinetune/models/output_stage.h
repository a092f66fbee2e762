#pragma once
// The last stage of the configurable controllers (the MLP, the linear law), with its
// derivatives beside it: the two raw outputs (o0, o1) are the wheel speeds (VR, VL), a twist
// (V, Omega), or a correction to the reference's twist (v_ref + o0, w_ref + o1); a twist is
// turned into wheel speeds by the robot (eq. 15-16). Then each wheel speed passes
// an optional symmetric saturation |V| <= limit. The saturation's slope is 1 while the value is
// inside the limits (ends included) and 0 strictly outside, where the output is a constant.

#include <algorithm>
#include <array>

#include "kinetune/models/controller.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/loop_step.h"

namespace kinetune::models {

/// The stage's wheel speeds; `mask` (if not null, two entries) gets each wheel's saturation
/// slope. limit_mps = 0: no saturation. `reference` is the step's reference twist (read by
/// kFeedforwardTwist only; it does not depend on the parameters, so the derivatives below are
/// those of kTwist).
template <typename T>
WheelSpeeds<T> ApplyOutputStage(ControllerOutput output, const DiffDriveParams& robot,
                                double limit_mps, const Twist<double>& reference, const T& o0,
                                const T& o1, double* mask) {
  // The step's own stage (loop_step-inl.h), which the SIMD lanes run too.
  const auto staged =
      OutputStageOf(output, 0.5 * robot.axle_length_m, limit_mps, reference, o0, o1);
  if (mask != nullptr) {
    mask[0] = staged.clamped.right ? 0.0 : 1.0;
    mask[1] = staged.clamped.left ? 0.0 : 1.0;
  }
  return staged.wheels;
}

/// The adjoint of (o0, o1) from that of the applied wheel speeds.
inline std::array<double, 2> OutputStageAdjoint(ControllerOutput output,
                                                const DiffDriveParams& robot, const double* mask,
                                                const WheelSpeeds<double>& u_bar) {
  const double right_bar = u_bar.right * mask[0];
  const double left_bar = u_bar.left * mask[1];
  if (IsTwistOutput(output)) {
    return {right_bar + left_bar, (right_bar - left_bar) * (0.5 * robot.axle_length_m)};
  }
  return {right_bar, left_bar};
}

/// The stage's tangent: rows d(o0, o1)/dw (p entries each) become d(VR, VL)/dw in place.
inline void OutputStageTangent(ControllerOutput output, const DiffDriveParams& robot,
                               const double* mask, int p, double* row0, double* row1) {
  if (IsTwistOutput(output)) {
    const double half_axle = 0.5 * robot.axle_length_m;
    for (int j = 0; j < p; ++j) {
      const double dv = row0[j];
      const double dw = row1[j];
      row0[j] = dv + half_axle * dw;
      row1[j] = dv - half_axle * dw;
    }
  }
  if (mask[0] == 0.0) std::fill(row0, row0 + p, 0.0);
  if (mask[1] == 0.0) std::fill(row1, row1 + p, 0.0);
}

}  // namespace kinetune::models

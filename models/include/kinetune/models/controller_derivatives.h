#pragma once
// A controller's derivatives at one step of the closed loop, beside its forward code (a model
// owns its derivatives, as Drake's systems and Ceres' cost functions do). At step k a
// controller maps its parameters w and the step's signals s to the wheel speeds,
//   (VR, VL)[k] = u(w; s[k]),
//   s = (em[k], em[k-1], VR[k-1], VL[k-1], ea[k], v_ref, w_ref, v_ref_ahead, w_ref_ahead)
// (ea[k]: the robot-frame error to the sample ahead; the order of ControllerSignal, whose list
// loop_step.h's SignalArray writes once). The loop's derivative passes (toolbox/problem/
// rollout_derivatives.h) chain these maps through the steps; a controller differentiates only
// its own map, at the point recorded on a small per-step tape by Forward:
//   Reverse: the adjoints  w_bar += (du/dw)^T u_bar,  s_bar += (du/ds)^T u_bar;
//   Tangent: the sensitivities  du/dw = (du/ds)(ds/dw) + (partial u/partial w), all P columns.
// The reference's twists do not depend on w: only the first kNumStateSignals signals carry
// adjoints and sensitivities.
//
// Conventions at the kinks are the ones automatic differentiation makes: a clamp passes its
// value through with slope 1 while inside its limits (ends included) and is a constant
// (slope 0) strictly outside.

#include <array>
#include <span>
#include <stdexcept>

#include "kinetune/models/controller.h"
#include "kinetune/models/loop_step.h"

namespace kinetune::models {

/// The step's signals, indexed by ControllerSignal.
using ControllerSignals = std::array<double, kNumControllerSignals>;

/// The signals of `in`, in ControllerSignal's order.
inline ControllerSignals SignalsOf(const ControllerInput<double>& in) {
  return SignalArrayOf(in);
}

class ControllerDerivatives {
 public:
  virtual ~ControllerDerivatives() = default;

  /// Doubles of one step's tape.
  virtual int TapeSize() const = 0;

  /// The step's wheel speeds, with the very operations of the controller's Compute (so a
  /// derivative pass reproduces the rollout's bits), recording on `tape` (TapeSize() doubles)
  /// what Reverse and Tangent need.
  virtual WheelSpeeds<double> Forward(std::span<const double> w, const ControllerSignals& s,
                                      double* tape) const = 0;

  /// Forward's wheel speeds and tape from what a batched rollout computed of this step
  /// (models/batch_rollout.h's trace, from its kTraceNetwork field), bit for bit, without
  /// computing it again. Only the controllers the batch runs have one.
  virtual WheelSpeeds<double> Replay(std::span<const double> /*w*/,
                                     const ControllerSignals& /*s*/, const double* /*recorded*/,
                                     double* /*tape*/) const {
    throw std::logic_error("this controller's derivatives cannot replay a batched rollout");
  }

  /// Adds (du/dw)^T u_bar to w_bar (NumParameters() entries) and (du/ds)^T u_bar to
  /// s_bar[0..kNumStateSignals), at the point `tape` recorded.
  virtual void Reverse(std::span<const double> w, const double* tape,
                       const WheelSpeeds<double>& u_bar, std::span<double> w_bar,
                       double* s_bar) const = 0;

  /// Writes du/dw (two rows of NumParameters() entries) given s_rows[i] = ds_i/dw for the
  /// state signals i < kNumStateSignals, at the point `tape` recorded.
  virtual void Tangent(std::span<const double> w, const double* tape,
                       const double* const* s_rows, double* right_row,
                       double* left_row) const = 0;
};

}  // namespace kinetune::models

#pragma once
// An integrator's derivatives over one sample, beside its forward code (a model owns its
// derivatives). A step maps the pose and the held twist to the next pose,
//   q[k+1] = g(q[k], cos theta[k], sin theta[k], V[k], Omega[k]; dt),
// where the closed loop hands the integrator the cos and sin of the heading it computed for
// the robot-frame error (HeadingTrig). The loop's derivative passes (toolbox/problem/
// rollout_derivatives.h) chain these maps; the integrator differentiates only its own, at the
// point the loop gives it and the tape Forward recorded:
//   Reverse: from the adjoint of q[k+1], the adjoints of q[k] (through g's explicit pose
//            argument), of (cos, sin) of theta[k] and of (V, Omega);
//   Tangent: dq[k+1]/dw from dq[k]/dw and d(V, Omega)/dw, all P columns (here g's dependence
//            on theta[k] through cos and sin is the integrator's to take).

#include "kinetune/models/integrator.h"

namespace kinetune::models {

/// Where a step's derivatives are taken: q[k], the trig of theta[k], the held twist, dt.
struct StepPoint {
  Pose<double> pose;
  HeadingTrig<double> trig;
  Twist<double> twist;
  double dt_s;
};

class IntegratorDerivatives {
 public:
  virtual ~IntegratorDerivatives() = default;

  /// Doubles of one step's tape.
  virtual int TapeSize() const = 0;

  /// q[k+1], with the very operations of the integrator's Advance (so a derivative pass
  /// reproduces the rollout's bits), recording on `tape` (TapeSize() doubles) what Reverse and
  /// Tangent need. `with_derivatives` false: neither will be called for this step (an
  /// integrator whose derivatives cost a solve of their own may skip it).
  virtual Pose<double> Forward(const StepPoint& at, bool with_derivatives,
                               double* tape) const = 0;

  /// pose_bar: in, the adjoint of q[k+1]; out, q[k]'s share of it through g's pose argument.
  /// trig_bar (cos, sin) and twist_bar (V, Omega) are written.
  virtual void Reverse(const StepPoint& at, const double* tape, double* pose_bar,
                       double* trig_bar, double* twist_bar) const = 0;

  /// pose_rows[0..3): in, dq[k]/dw; out, dq[k+1]/dw (p entries each), given the twist's rows
  /// dV/dw and dOmega/dw.
  virtual void Tangent(const StepPoint& at, const double* tape, int p,
                       double* const* pose_rows, const double* v_row,
                       const double* omega_row) const = 0;
};

}  // namespace kinetune::models

#pragma once
// Exact first derivatives of one closed-loop rollout (paper figure 2, eq. 17-26) with respect
// to every controller parameter, through all N steps: the controller's output at step k moves
// every later pose, so dJ/dw sums the effect of each weight over the whole horizon.
//
//   Reverse (adjoint) pass, for the gradient of J = 1/(2N) sum_k |e[k]|^2 (eq. 38):
//     one forward sweep records a small tape per step, one backward sweep carries the adjoints
//     of the loop state (q[k+1], em[k], (VR, VL)[k]) from k = N-1 down to 0. Costs about 2-3
//     rollouts (bench/gradient_bench).
//   Forward sensitivity pass, for the Jacobian of the residuals r = e / sqrt(2N) (3N of them,
//     sum r^2 = J) and of the wheel speeds (2N): the sensitivities dS/dw of the loop state
//     (pose, previous error, previous wheel speeds: 8 rows of P) are carried from k = 0 to N-1.
//     The residual Jacobian rows are -dq[k]/dw: 3N x P numbers, written once.
//
// Both passes compute the rollout's values with the same floating-point operations, in the
// same order, as ClosedLoop<double>::Run with the vectorised MLP kernel, so J, the residuals
// and the wheel speeds are bit-identical to the plain rollout's (tested).
//
// Conventions at the kinks (documented choices, the ones automatic differentiation makes too):
//   - heading wrap of eq. 21: a constant shift, derivative 1 everywhere (the function jumps by
//     2 pi where the error crosses +-pi; there the one-sided derivative is taken).
//   - wheel-speed saturation |V| <= limit (option of the MLP): derivative 1 while
//     -limit <= value <= limit (the clamp passes the value through, ends included), 0 strictly
//     outside (the output is a constant there).
//   - exact-ZOH sinc(a) = sin(a)/a: below |a| = 1e-4 the value is the integrator's Taylor series
//     and its derivative that series' derivative; above, the derivative of sin(a)/a, by its own
//     series up to |a| = 0.1 (no cancellation) and by (a cos a - sin a) / a^2 beyond.
//
//   - cvode (the continuous robot): each sample's Jacobian d q[k+1] / d (q[k], V, Omega) comes
//     from CVODES forward sensitivities (CvodeIntegrator::AdvanceWithJacobian, one sensitivity
//     solve per sample, the sensitivities restarting at zero at every sample); the two passes
//     chain it exactly as they chain the closed-form steps of euler and exact_zoh. So the
//     gradient is the exact derivative of the continuous-time J up to CVODE's tolerance. The
//     pose comes from the plain Advance (so J is bit-identical to the plain rollout's), the
//     Jacobian from a sensitivity solve of the same sample (whose own pose differs in the last
//     digits: sensitivities in the error test change CVODE's steps).
//     A failed sample makes J NaN, which TrackingProblem reports as +infinity.
//
// Supported: the MLP controller (every input, activation and output mode, with or without
// saturation) and Kanayama's law; the "euler", "exact_zoh" and (with SUNDIALS) "cvode"
// integrators. Other combinations are reported by Unsupported() and make the constructor throw.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kinetune/models/closed_loop.h"
#include "kinetune/models/mlp_structure.h"

namespace kinetune::models {
class CvodeIntegrator;
}  // namespace kinetune::models

namespace kinetune::toolbox {

/// Scratch memory of the derivative passes. It grows to the largest request and is then
/// reused, so that repeated calls allocate nothing. One per thread (not synchronised).
class DerivativeWorkspace {
 public:
  /// At least n doubles (contents unspecified); invalidated by the next call.
  double* Get(std::size_t n) {
    if (buffer_.size() < n) buffer_.resize(n);
    return buffer_.data();
  }
  std::size_t capacity() const { return buffer_.size(); }

 private:
  std::vector<double> buffer_;
};

/// The derivatives of one closed loop. Immutable after construction; the methods are const and
/// safe to call concurrently with distinct workspaces.
class RolloutDerivatives {
 public:
  /// Empty when the loop's controller and integrator are supported; otherwise why not.
  static std::string Unsupported(const models::ClosedLoop<double>& loop);

  /// Throws std::invalid_argument (with Unsupported()'s reason) for an unsupported loop, or when
  /// the controller does not compute what this class computes for it (checked on a probe input,
  /// e.g. a controller built with another robot than the loop's).
  explicit RolloutDerivatives(std::shared_ptr<const models::ClosedLoop<double>> loop);

  int NumParameters() const { return num_parameters_; }
  int Horizon() const { return horizon_; }
  /// 3N: (ex, ey, eth)[k] / sqrt(2N) for k = 0..N-1, in that order.
  int NumResiduals() const { return 3 * horizon_; }
  /// 2N: (VR, VL)[k] for k = 0..N-1.
  int NumWheelSpeeds() const { return 2 * horizon_; }
  const models::ClosedLoop<double>& loop() const { return *loop_; }

  /// J(params) (eq. 38), exactly as TrackingCost computes it, and gradient += scale * dJ/dparams
  /// (the reverse pass). params and gradient have NumParameters() entries. Returns J as
  /// computed: a non-finite J leaves the gradient's contents unspecified.
  double CostAndGradient(std::span<const double> params, double scale, std::span<double> gradient,
                         DerivativeWorkspace* workspace) const;

  /// What the forward pass writes; empty spans are not computed.
  struct ForwardOutputs {
    double residual_scale = 1.0;          ///< residuals are residual_scale * e[k] / sqrt(2N)
    std::span<double> residuals;          ///< NumResiduals()
    std::span<double> residual_jacobian;  ///< NumResiduals() x NumParameters(), row-major
    std::span<double> wheels;             ///< NumWheelSpeeds(): VR[0], VL[0], VR[1], ...
    std::span<double> wheel_jacobian;     ///< NumWheelSpeeds() x NumParameters(), row-major
  };
  /// Runs the loop once, filling what `out` asks for (the forward sensitivity pass when a
  /// Jacobian is requested). Returns false when a computed value is not finite.
  bool Forward(std::span<const double> params, const ForwardOutputs& out,
               DerivativeWorkspace* workspace) const;

 private:
  enum class ControllerKind { kMlp, kKanayama };
  enum class IntegratorKind { kEuler, kExactZoh, kCvode };

  // Doubles of one step's tape: fixed fields, then the network's inputs, hidden values and
  // activation slopes.
  int TapeBlock() const;
  // The controller's wheel speeds from its inputs (MlpInput order, 10 values), exactly as the
  // controller computes them; fills the controller's part of the tape `t`.
  void ControllerForward(std::span<const double> params, const double* all_inputs,
                         double* t) const;
  // One control step k: `state` holds q[k], em[k-1], (VR, VL)[k-1] and becomes q[k+1], em[k],
  // (VR, VL)[k]; the step's values go to the tape `t` (for cvode, the step's Jacobian too when
  // `with_jacobian`; the explicit integrators' derivatives need only the values).
  void Step(std::span<const double> params, int k, bool with_jacobian, double* state,
            double* t) const;
  // cvode's q[k+1] from q[k] and the held twist, with the sample's Jacobian on the tape when
  // asked for.
  models::Pose<double> CvodeStep(const models::Pose<double>& q, const models::Twist<double>& twist,
                                 bool with_jacobian, double* t) const;

  std::shared_ptr<const models::ClosedLoop<double>> loop_;
  ControllerKind controller_kind_ = ControllerKind::kMlp;
  IntegratorKind integrator_kind_ = IntegratorKind::kEuler;
  const models::CvodeIntegrator* cvode_ = nullptr;  // for kCvode: the loop's integrator
  models::MlpStructure mlp_;   // for kMlp
  int inputs_ = 0;             // m
  int hidden_ = 0;             // h
  int padded_hidden_ = 0;      // h rounded up to 4 (the vectorised kernel's lanes)
  int num_parameters_ = 0;
  int horizon_ = 0;
  int lead_ = 1;
  double dt_s_ = 0.5;
  double axle_length_m_ = 0.36;
  std::vector<int> input_kind_;  // MlpInput of each network input, as int
};

}  // namespace kinetune::toolbox

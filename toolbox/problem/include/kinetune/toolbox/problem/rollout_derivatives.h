#pragma once
// Exact first derivatives of one closed-loop rollout (paper figure 2, eq. 17-26) with respect
// to every controller parameter, through all N steps: the controller's output at step k moves
// every later pose, so dJ/dw sums the effect of each weight over the whole horizon.
//
// The objective is J = 1/(2N) sum_k |e[k]|^2 (eq. 38) plus the case's optional terms
// (ObjectiveTerms, case_config.h) on the applied wheel speeds u[k]:
//   + w_e/(2N) sum_k |u[k]|^2 + w_r/(2N) sum_k |u[k] - u[k-1]|^2,   u[-1] = 0.
// Between the controller's command c[k] and u[k] sit the robot's actuators
// (models/actuator.h: limits and delay), which differentiate their own step.
//
//   Reverse (adjoint) pass, for the gradient of the objective:
//     one forward sweep records a small tape per step, one backward sweep carries the adjoints
//     of the loop state (q[k+1], em[k], c[k], the actuators' state) from k = N-1 down to 0.
//     Costs about 2-3 rollouts (bench/gradient_bench).
//   Forward sensitivity pass, for the Jacobian of the residuals (3N tracking ones,
//     r = e / sqrt(2N), then 2N per objective term: sqrt(w_e/(2N)) u[k] and
//     sqrt(w_r/(2N)) (u[k] - u[k-1]); sum r^2 = the objective) and of the commanded wheel
//     speeds (2N): the sensitivities dS/dw of the loop state (pose, previous error, previous
//     command, actuator state) are carried from k = 0 to N-1. The tracking residual rows are
//     -dq[k]/dw: 3N x P numbers, written once.
//
// Both passes compute the rollout's values with the same floating-point operations, in the
// same order, as ClosedLoop<double>::Run (each model's Forward repeats its own), so J, the
// residuals and the wheel speeds are bit-identical to the plain rollout's (tested).
//
// The loop only chains steps: each model differentiates its own step beside its forward code
// (models::ControllerDerivatives, models::IntegratorDerivatives; the kinks' conventions are
// stated there), and this class never names a concrete controller or integrator. A loop whose
// controller or integrator offers no derivatives (Derivatives() == nullptr) is reported by
// Unsupported() and makes the constructor throw. The one convention of the chain itself: the
// heading wrap of eq. 21 is a constant shift, derivative 1 everywhere (the function jumps by
// 2 pi where the error crosses +-pi; there the one-sided derivative is taken).
//
// A perturbed copy of a case (case_perturbation.h: robust design) is differentiated as it runs
// (ClosedLoop::Run with a models::LoopPerturbation): the controller sees the error of the
// measured pose m[k] = q[k] + n_q[k] in m[k]'s frame (dm/dq = I: the chain through em takes
// m's heading and error), and the real wheels make u~[k] = g u[k] + n_u[k] of the actuators'
// u[k], which the robot's (real) kinematics and the objective's terms read (du~ = g du).
// Without a perturbation both passes compute exactly what they computed before.
//
// Either pass may replay the trace of the same rollout run in SIMD lanes
// (models::RunRolloutBatch with BatchLane::trace): the heading's sin and cos and the network's
// values are then read, not computed again, the rest of the step is computed as without it,
// and the results are the same bits.
//
// A non-finite value anywhere (a diverging rollout, a failed CVODE sample) makes J NaN, which
// TrackingProblem reports as +infinity.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kinetune/models/closed_loop.h"
#include "kinetune/models/controller_derivatives.h"
#include "kinetune/models/integrator_derivatives.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/case_perturbation.h"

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
  /// `terms`: what the objective adds to J (none: the objective is J). Throws
  /// std::invalid_argument for a negative or non-finite weight. `perturbation`: null, or the
  /// real robot the loop runs on (sized for its horizon, else std::invalid_argument).
  explicit RolloutDerivatives(std::shared_ptr<const models::ClosedLoop<double>> loop,
                              ObjectiveTerms terms = {},
                              std::shared_ptr<const CasePerturbation> perturbation = nullptr);

  int NumParameters() const { return num_parameters_; }
  int Horizon() const { return horizon_; }
  const ObjectiveTerms& terms() const { return terms_; }
  /// 3N: (ex, ey, eth)[k] / sqrt(2N) for k = 0..N-1, in that order; then, when the term's
  /// weight is > 0, 2N effort residuals sqrt(w_e/(2N)) (VR, VL)[k] and 2N rate residuals
  /// sqrt(w_r/(2N)) ((VR, VL)[k] - (VR, VL)[k-1]), k = 0..N-1, applied wheel speeds.
  int NumResiduals() const;
  /// 2N: the commanded (VR, VL)[k] for k = 0..N-1 (the controller's outputs, before the
  /// robot's actuators).
  int NumWheelSpeeds() const { return 2 * horizon_; }
  const models::ClosedLoop<double>& loop() const { return *loop_; }

  /// The objective at params (J, eq. 38, plus the terms), exactly as TrackingObjective
  /// computes it, and gradient += scale * d(objective)/dparams (the reverse pass). params and
  /// gradient have NumParameters() entries. Returns the objective as computed: a non-finite
  /// value leaves the gradient's contents unspecified. `trace`: null, or the trace of this
  /// loop's nominal rollout at params (RolloutSums::traced), whose forward sweep is then replayed
  /// (a perturbed loop has no trace: std::invalid_argument).
  double CostAndGradient(std::span<const double> params, double scale, std::span<double> gradient,
                         DerivativeWorkspace* workspace, const double* trace = nullptr) const;

  /// Doubles of the trace the passes replay (Horizon() x models::BatchTraceStride), 0 when the
  /// loop does not run in SIMD lanes or is perturbed.
  std::size_t TraceSize() const;

  /// What the forward pass writes; empty spans are not computed.
  struct ForwardOutputs {
    double residual_scale = 1.0;          ///< residuals are residual_scale * e[k] / sqrt(2N)
    std::span<double> residuals;          ///< NumResiduals()
    std::span<double> residual_jacobian;  ///< NumResiduals() x NumParameters(), row-major
    std::span<double> wheels;             ///< NumWheelSpeeds(): commanded VR[0], VL[0], VR[1], ...
    std::span<double> wheel_jacobian;     ///< NumWheelSpeeds() x NumParameters(), row-major
    const double* trace = nullptr;        ///< as CostAndGradient's
  };
  /// Runs the loop once, filling what `out` asks for (the forward sensitivity pass when a
  /// Jacobian is requested). Returns false when a computed value is not finite.
  bool Forward(std::span<const double> params, const ForwardOutputs& out,
               DerivativeWorkspace* workspace) const;

 private:
  // Doubles of one step's tape: the loop's fields, then the controller's and the integrator's.
  int TapeBlock() const;
  // One control step k: `state` (kStateSize doubles) holds q[k], em[k-1], c[k-1] and the
  // actuators' state (pending command, u[k-1]) and becomes q[k+1], em[k], c[k], (pending',
  // u[k]); the step's values go to the tape `t` (the integrator's derivatives too when
  // `with_derivatives`). `recorded`: null, or step k's record of a trace, replayed.
  void Step(std::span<const double> params, int k, bool with_derivatives, double* state,
            double* t, const double* recorded) const;
  // Step k's record of `trace` (null: none).
  const double* RecordOf(const double* trace, int k) const;
  // The point step k's integrator derivatives are taken at, from its tape.
  models::StepPoint PointOf(const double* t, int k) const;

  // A trace for a loop that has none: std::invalid_argument naming `method`.
  void CheckTrace(const double* trace, const char* method) const;

  std::shared_ptr<const models::ClosedLoop<double>> loop_;
  ObjectiveTerms terms_;
  std::shared_ptr<const CasePerturbation> perturbation_;  // null: the nominal robot
  bool pose_noise_ = false;  // the controller sees a noisy pose
  models::ActuatorParams actuators_;
  models::ServoLagFactors servo_lag_;  // actuators_' lag over a period, computed once
  const models::ControllerDerivatives* controller_ = nullptr;  // owned by the loop's controller
  const models::IntegratorDerivatives* integrator_ = nullptr;  // owned by the loop's integrator
  int controller_tape_ = 0;
  int integrator_tape_ = 0;
  int num_parameters_ = 0;
  int horizon_ = 0;
  int lead_ = 1;
  int preview_ = 0;  // the controller's PreviewSteps()
  bool reads_ahead_ = false;  // it reads the error to the sample ahead
  int trace_stride_ = 0;  // models::BatchTraceStride of the loop
  double dt_s_ = 0.5;
  double axle_length_m_ = 0.36;
};

}  // namespace kinetune::toolbox

#pragma once
// The continuous unicycle of paper eq. 11-13,
//   xdot = V cos(theta),  ydot = V sin(theta),  thetadot = Omega,
// integrated by SUNDIALS CVODE (Hindmarsh et al., "SUNDIALS: Suite of nonlinear and
// differential/algebraic equation solvers", ACM TOMS 31(3), 2005) with the twist held over the
// sample (zero-order hold). Every Advance is its own initial-value problem: CVodeReInit at
// t = 0 from the sampled pose and a stop time at dt, so the jump of the control at a sample
// is never integrated across (a multistep method carried over the jump would lose its order).
// The state CVODE carries is the displacement since the start of the sample, so that rtol
// and atol bound the error of the motion within a sample wherever the robot is in the plane.
//
// It is the general-purpose oracle of the toolbox: the model it integrates is the paper's
// continuous one, by a method that knows nothing of the closed-form arc, so agreement with
// ExactZohIntegrator checks both.
//
// SUNDIALS types stay behind a pimpl: consumers do not need the SUNDIALS headers. The library
// used is CVODES (CVODE with sensitivity analysis), for AdvanceWithJacobian.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "kinetune/models/integrator.h"
#include "kinetune/models/integrator_derivatives.h"

namespace kinetune::models {

/// Options of CvodeIntegrator; plain data with in-class defaults and a self-check.
struct CvodeOptions {
  /// Linear multistep family: "adams" (Adams-Moulton, orders 1-12, fixed-point corrector: the
  /// right choice for this non-stiff system) or "bdf" (orders 1-5, Newton corrector with the
  /// analytic Jacobian and a dense linear solver).
  std::string method = "adams";
  /// Relative tolerance; in [1e-15, 1e-2]. Tighter than 1e-15 is below double resolution
  /// (CVODE would answer "too much accuracy requested" at run time).
  double rtol = 1e-10;
  /// Absolute tolerance on x, y (m) and theta (rad); finite, in (0, 1].
  double atol = 1e-12;
  /// Most internal steps per sample (CVodeSetMaxNumSteps); >= 1. A sample that needs more
  /// fails ("too much work") and gives a NaN pose.
  std::int64_t max_steps = 20000;
  /// Highest order (CVodeSetMaxOrd); 0 keeps CVODE's default (12 Adams, 5 BDF).
  int max_order = 0;

  /// True when every field is valid; otherwise writes a message naming struct, field, value
  /// and rule ("CvodeOptions::rtol = 0; must be in [1e-15, 0.01]") to *why (if not null).
  bool IsValid(std::string* why) const;
};

/// Counters of one integrator object, summed over all its workspaces.
struct CvodeStats {
  std::int64_t advances = 0;  ///< Advance calls (those with dt_s = 0 excluded)
  std::int64_t failures = 0;  ///< of which failed (their pose was NaN)
  std::int64_t steps = 0;     ///< CVODE internal steps
  std::int64_t rhs_evaluations = 0;
  std::int64_t workspaces = 0;  ///< CVODE workspaces created (at most one per concurrent thread)
  /// What went wrong, e.g. "CVode returned CV_TOO_MUCH_WORK (flag -1) at t = 0.25 ...: <CVODE's
  /// message>", or "non-finite input: ..."; empty if nothing did. The first failure is the
  /// root cause when a failed sample makes the next ones' input NaN.
  std::string first_failure;
  std::string last_failure;
};

/// Derivatives of one sample's end pose q[k+1] (rows x, y, theta) with respect to its start
/// pose q[k] (columns x, y, theta) and to the twist held over it (columns V, Omega).
struct StepJacobian {
  std::array<std::array<double, 3>, 3> d_pose;
  std::array<std::array<double, 2>, 3> d_twist;
};

/// CVODE on the integrator interface, "cvode" in the registry. double only.
///
/// Thread safety and cost: CVODE memory is not reentrant, so the object keeps a pool of
/// workspaces (SUNContext, state vector, CVODE memory, solver objects), created once and
/// reused: an Advance takes a free workspace from the pool (a mutex held for a pointer
/// swap) and gives it back, so concurrent Advance calls on one object each get their own,
/// and after warm-up (one workspace per concurrently running thread) Advance allocates
/// nothing.
///
/// Failures: Advance never throws. A non-finite input, or any SUNDIALS failure (too much
/// work, too much accuracy requested, error test failures), returns a pose of NaNs, which
/// TrackingProblem scores +infinity; the reason is kept in Stats(). A result that CVODE
/// reports as a success is also checked against two properties of every solution (the heading
/// changes by exactly Omega dt; the chord is no longer than the path |V| dt) and is a failure
/// if it misses them by more than 100x the tolerance. dt_s = 0 returns the pose unchanged;
/// dt_s < 0 is a failure.
///
/// Derivatives (Derivatives()): each sample's Jacobian d q[k+1] / d (q[k], V, Omega) comes from
/// AdvanceWithJacobian, one sensitivity solve per sample (the sensitivities restarting at zero at
/// every sample), so a gradient chained through it is the exact derivative of the continuous-time
/// objective up to CVODE's tolerance. The pose is the plain Advance's (so J is bit-identical to
/// the plain rollout's), the Jacobian a second solve's of the same sample: sensitivities take
/// part in CVODE's error test, which changes its steps and so the last digits of that solve's
/// pose, which is not used. A failed sample is NaN in either.
class CvodeIntegrator final : public Integrator<double>, private IntegratorDerivatives {
 public:
  static constexpr std::string_view kName = "cvode";

  /// Throws std::invalid_argument naming the field when options.IsValid fails, or
  /// std::runtime_error when SUNDIALS cannot set up a first workspace.
  explicit CvodeIntegrator(CvodeOptions options = {});
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  std::string_view Name() const override { return kName; }
  const CvodeOptions& options() const;

  using Integrator<double>::Advance;
  /// Integrates from `pose` with `twist` held for dt_s seconds; `trig` is not needed.
  Pose<double> Advance(const Pose<double>& pose, const HeadingTrig<double>& trig,
                       const Twist<double>& twist, double dt_s) const override;

  /// Advance and its Jacobian, by CVODES forward sensitivities of the sample's initial-value
  /// problem with respect to (theta_k, V, Omega) (analytic sensitivity right-hand side,
  /// staggered corrector, sensitivities in the error test with the same rtol and atol). This
  /// is the step derivative a gradient of the continuous-time objective chains through the
  /// controller: toolbox/problem/rollout_derivatives.h does it for TrackingProblem's gradient and
  /// residual Jacobian (integrator "cvode"), cvode_jet_integrator.h for ceres::Jet scalars. Same
  /// failure contract as Advance (the Jacobian is then NaN, too); `jacobian` may be null.
  /// Sensitivity workspaces are pooled apart from the plain ones; a sample with its Jacobian costs
  /// about 3.5-3.8 plain ones (bench/cvode_bench).
  Pose<double> AdvanceWithJacobian(const Pose<double>& pose, const Twist<double>& twist,
                                   double dt_s, StepJacobian* jacobian) const;

  const IntegratorDerivatives* Derivatives() const override { return this; }

  /// Makes sure the pool holds at least `workspaces` plain workspaces, so that that many threads
  /// can Advance at once without a first-use allocation (a parallel solver knows its thread count).
  /// Throws std::runtime_error when SUNDIALS cannot set one up.
  void Reserve(int workspaces) const;

  /// Counters so far. Exact when no Advance runs concurrently with this call.
  CvodeStats Stats() const;

 private:
  // IntegratorDerivatives; the tape holds d q[k+1] / d q[k] (3 x 3, row-major), then
  // d q[k+1] / d (V, Omega) (3 x 2, row-major).
  int TapeSize() const override { return 15; }
  Pose<double> Forward(const StepPoint& at, bool with_derivatives, double* tape) const override;
  void Reverse(const StepPoint& at, const double* tape, double* pose_bar, double* trig_bar,
               double* twist_bar) const override;
  void Tangent(const StepPoint& at, const double* tape, int p, double* const* q,
               const double* v_row, const double* omega_row) const override;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kinetune::models

#pragma once
// The open-loop lower bound of a tracking case: J (eq. 38) minimised over the wheel-speed
// sequence itself, u = (VR[0], VL[0], ..., VR[N-1], VL[N-1]) (2N numbers), with the case's
// robot, integrator, initial pose, reference and lead. Any controller, from the same initial
// pose, produces some wheel-speed sequence, and J depends on the controller only through that
// sequence: so no controller can score below min_u J(u). A local solver finds a local minimum
// only; multi-start (the reference's feedforward speeds, then points of the box) makes a
// missed lower minimum unlikely, and the report says how many starts agree.

#include <memory>
#include <string>
#include <vector>

#include "kinetune/models/closed_loop.h"
#include "kinetune/solvers/problem.h"
#include "kinetune/solvers/summary.h"
#include "kinetune/toolbox/config/case_config.h"

namespace kinetune::toolbox {

/// J of a wheel-speed sequence, as a solvers::Problem with exact derivatives: residuals
/// e[k] / sqrt(2N) (3N, sum r^2 = J) with their Jacobian (forward sensitivities, lower block
/// triangular: u[j] moves only the poses after step j), and the gradient 2 J^T r.
class OpenLoopProblem final : public solvers::Problem {
 public:
  /// `wheel_speed_bound_mps` > 0 is the box |VR|, |VL| <= bound. The paper's preset has no
  /// saturation; the bound then stands for "unbounded" and must be large enough to be inactive
  /// at the solution (OpenLoopBound reports whether it is). A case with a saturation limit uses
  /// that limit. The robot is stepped by the case's integrator, its sensitivities by the
  /// integrator's own derivatives (integrator_derivatives.h). Throws std::invalid_argument for
  /// an integrator without derivatives or a non-positive bound.
  explicit OpenLoopProblem(const CaseConfig& config, double wheel_speed_bound_mps = 5.0);

  std::string Name() const override { return name_; }
  int Dimension() const override { return 2 * horizon_; }
  solvers::Bounds GetBounds() const override;
  /// J; +infinity where not finite.
  double Evaluate(std::span<const double> u) const override;
  bool HasGradient() const override { return true; }
  double EvaluateWithGradient(std::span<const double> u, std::span<double> gradient) const override;
  bool HasResiduals() const override { return true; }
  int NumResiduals() const override { return 3 * horizon_; }
  bool EvaluateResiduals(std::span<const double> u, std::span<double> residuals,
                         std::span<double> jacobian) const override;

  /// The reference's feedforward wheel speeds (vr -/+ wr L / 2), a natural start.
  std::vector<double> FeedforwardWheels() const;
  double wheel_speed_bound() const { return bound_; }

 private:
  std::string name_;
  std::shared_ptr<const std::vector<models::ReferenceSample>> reference_;
  models::Pose<double> initial_pose_;
  double dt_s_;
  models::DiffDriveParams robot_;
  std::shared_ptr<const models::Integrator<double>> integrator_;
  int horizon_;
  int lead_;
  double bound_;
};

struct OpenLoopBoundOptions {
  /// A registered gradient solver: "ceres" (residuals) or "ipopt" (gradient).
  std::string solver = "ceres";
  /// Starts: the feedforward speeds, then uniform samples of [-scale b, scale b]^2N around 0.
  int starts = 8;
  double start_scale = 0.1;
  std::uint64_t seed = 1;
  int max_iterations = 500;  ///< per start
  bool parallel = true;
  int threads = 0;
  double wheel_speed_bound_mps = 5.0;
};

struct OpenLoopBound {
  double J = 0;                         ///< the best J over the starts
  std::vector<double> wheels;           ///< its wheel-speed sequence
  std::vector<double> start_J;          ///< the best J of each start, in start order
  int starts_within_1_percent = 0;      ///< starts whose J is within 1% of the best
  double max_wheel_speed = 0;           ///< max |VR|, |VL| of the best sequence
  bool bound_active = false;            ///< the best sequence touches the wheel-speed box
  solvers::Summary summary;             ///< the multi-start's Summary
};

/// The bound a design's report and a study's records compute: one start (the feedforward
/// speeds), serial (so every rank and thread count gets the same value), with Ceres or,
/// without it, Ipopt; `solver` is empty when the build has neither.
OpenLoopBoundOptions ReportBoundOptions();

/// Minimises J over the wheel speeds of `config` with a multi-start of `options.solver` (which
/// must be registered: link kinetune::solvers_ceres or kinetune::solvers_ipopt). Throws
/// std::invalid_argument naming the valid solvers when it is not, std::runtime_error when the
/// run fails.
OpenLoopBound ComputeOpenLoopBound(const CaseConfig& config, const OpenLoopBoundOptions& options);

}  // namespace kinetune::toolbox

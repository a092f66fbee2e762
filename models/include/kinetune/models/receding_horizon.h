#pragma once
// A receding horizon over a controller's commands: at every control step k the loop
// minimises, over the next h wheel commands u_0..u_{h-1} (u_j applied at step k+j) within the
// wheel-speed box |u| <= limit,
//   cost(u) = sum_{j=1..h} W_j |r[k+j+lead] - q_j|^2 + rate_weight sum_{j=0..h-1} |u_j - u_{j-1}|^2
// with W_j = 1 but for the last pose, W_h = terminal_weight >= 1: a horizon of a few seconds
// weighs the errors it cannot see past its end by the last one it sees, so that it does not
// trade a lasting small offset for the turn that would remove it (a short horizon's optimum
// leaves a lateral offset to decay over tens of seconds).
// where q_0 is the pose the controller knows at k, q_{j+1} the paper's Euler step of q_j under
// u_j (eq. 17-19, nominal robot), the heading error wrapped (eq. 38's error of the predicted
// poses), and u_{-1} the command of step k-1 (the wheel-rate term of the objective). On a robot
// whose servos lag (actuator.h), the step moves by the servos' mean speed over the period, the
// lag's state carried from the wheels' speeds at t_k, which the loop estimates from the
// commands it applied (the lag's own recursion): the horizon predicts the case's actuators,
// not an ideal servo. It starts
// a bounded Gauss-Newton (Levenberg-Marquardt) from the controller's own commands over the
// horizon and from the previous step's solution shifted by one step, and applies the first
// command of the better one: the controller is the optimiser's start and fallback, so the
// applied commands never predict a higher cost than the controller's own.
//
// The horizon counts only poses the loop's J counts (h <= N - 1 - k). The optimiser has no
// derivatives with respect to the controller's parameters: a loop with a receding horizon is
// evaluated, not differentiated (a design trains the controller without it).

#include <array>
#include <span>
#include <string>

#include "kinetune/models/actuator.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/pose.h"
#include "kinetune/models/trajectory.h"

namespace kinetune::models {

struct RecedingHorizonParams {
  static constexpr int kMaxSteps = 40;

  int steps = 0;             ///< h, 1..kMaxSteps; 0: no receding horizon (the commands as they are)
  double rate_weight = 0.0;  ///< weight of the wheel-rate term, >= 0
  int max_iterations = 30;   ///< Gauss-Newton iterations per start, 1..1000
  double terminal_weight = 1.0;  ///< W_h >= 1: the weight of the last pose's error

  bool Enabled() const { return steps > 0; }
  /// steps in 0..kMaxSteps, rate_weight finite >= 0, max_iterations 1..1000; else names the
  /// field (receding_horizon.*) in `error`.
  bool IsValid(std::string* error) const;
};

/// One step's problem: where the robot is, what it commanded last, the poses to reach.
struct HorizonProblem {
  Pose<double> pose;                    ///< q_0: the pose the controller knows at step k
  WheelSpeeds<double> previous;         ///< u_{-1}
  std::span<const ReferenceSample> targets;  ///< r[k+1+lead .. k+h+lead]: h samples
  double dt_s = 0.5;
  DiffDriveParams robot;                ///< the nominal robot the horizon predicts
  double wheel_limit_mps = 5.0;         ///< the box |VR|, |VL| <= this
  double rate_weight = 0.0;
  double terminal_weight = 1.0;         ///< W_h, the last pose's weight
  ServoLagFactors lag{};                ///< the servos' lag over a period; {0, 0}: ideal
  WheelSpeeds<double> servo{};          ///< the wheels' speeds at t_k: the lag's state

  int Steps() const { return static_cast<int>(targets.size()); }
  bool Lagged() const { return lag.last > 0.0; }
};

/// q_{j+1} from q_j under u_j: the paper's Euler step (EulerIntegrator) of the nominal robot,
/// moved by the servos' mean speeds when they lag; `servo` (the wheels' speeds at the step's
/// start) is advanced to the step's end.
Pose<double> PredictStep(const HorizonProblem& problem, const Pose<double>& q,
                         const WheelSpeeds<double>& u, WheelSpeeds<double>* servo);

/// The wheels' speeds a lagging servo makes from `from` towards the target `u` (actuator.h):
/// factor = lag.mean gives the period's mean speed, lag.last its speed at the period's end.
inline WheelSpeeds<double> LagTowards(const WheelSpeeds<double>& u,
                                      const WheelSpeeds<double>& from, double factor) {
  return {u.right + (from.right - u.right) * factor, u.left + (from.left - u.left) * factor};
}

/// cost(u) for u = (VR_0, VL_0, ..., VR_{h-1}, VL_{h-1}) (2h numbers).
double HorizonCost(const HorizonProblem& problem, std::span<const double> u);
/// d cost / d u (2h numbers), exact (forward sensitivities of the Euler step).
void HorizonGradient(const HorizonProblem& problem, std::span<const double> u,
                     std::span<double> gradient);
/// Minimises cost over the box from `u` (clipped into it first), in place, with at most
/// `max_iterations` Gauss-Newton steps; returns the cost of the result, never above the
/// clipped start's. Allocates nothing.
double MinimiseHorizon(const HorizonProblem& problem, int max_iterations, std::span<double> u);

/// What a rollout keeps from one step to the next: the last solution, shifted. Only the
/// first 2 * steps entries are ever read (left uninitialised: a rollout without a receding
/// horizon declares one too, and pays nothing for it).
struct HorizonMemory {
  std::array<double, 2 * RecedingHorizonParams::kMaxSteps> shifted;
  int steps = 0;  ///< valid entries / 2; 0 before the first step
  WheelSpeeds<double> servo{0.0, 0.0};  ///< the wheels' speeds now (lagging servos); at rest
};

}  // namespace kinetune::models

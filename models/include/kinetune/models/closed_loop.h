#pragma once
// The closed-loop rollout of the paper (figure 2): at every control step k = 0..N-1
//   e[k]  = r[k + lead] - q[k]           (eq. 21, heading wrapped)
//   em[k] = Rot(theta[k]) e[k]           (eq. 22)
//   (VR, VL)[k] = controller(em[k], em[k-1], VR[k-1], VL[k-1])
//   q[k+1] = integrator(q[k], twist(VR, VL)[k], dt)
// Parameters (robot, controller structure, reference samples) are immutable and shared;
// the rollout state lives on the stack of Run, so Run is const, thread-safe and allocates
// nothing.

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinetune/models/controller.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/integrator.h"
#include "kinetune/models/trajectory.h"
#include "kinetune/models/tracking_error.h"

namespace kinetune::models {

/// Everything the loop computed at step k; handed to the caller's visitor.
template <typename T>
struct StepRecord {
  int k;
  const Pose<T>& pose;                 ///< q[k]
  const ReferenceSample& reference;    ///< r[k + lead]
  const Pose<T>& error;                ///< e[k], global frame, heading wrapped
  const Pose<T>& error_robot;          ///< em[k]
  const WheelSpeeds<T>& wheels;        ///< (VR, VL)[k] applied over [t_k, t_k+1)
  const Twist<T>& twist;               ///< (V, Omega)[k]
};

/// The constant part of a case: how many steps, how often, where the robot starts.
struct LoopTiming {
  double dt_s = 0.5;
  int horizon = 126;         ///< N control steps
  int reference_lead = 1;    ///< compare q[k] with r[k + lead] (preset 1; 0 allowed)
};

template <typename T>
class ClosedLoop {
 public:
  /// `reference` must hold at least horizon + reference_lead samples taken every dt_s from
  /// t = 0. Throws std::invalid_argument otherwise.
  ClosedLoop(DiffDriveParams robot, std::shared_ptr<const Controller<T>> controller,
             std::shared_ptr<const Integrator<T>> integrator,
             std::shared_ptr<const std::vector<ReferenceSample>> reference,
             Pose<double> initial_pose, LoopTiming timing)
      : robot_(robot),
        controller_(std::move(controller)),
        integrator_(std::move(integrator)),
        reference_(std::move(reference)),
        initial_pose_(initial_pose),
        timing_(timing) {
    std::string error;
    if (!robot_.IsValid(&error)) throw std::invalid_argument(error);
    if (!controller_ || !integrator_ || !reference_) {
      throw std::invalid_argument("ClosedLoop: controller, integrator and reference are required");
    }
    if (timing_.horizon < 1) throw std::invalid_argument("horizon must be >= 1");
    if (timing_.reference_lead < 0) throw std::invalid_argument("reference_lead must be >= 0");
    if (static_cast<int>(reference_->size()) < timing_.horizon + timing_.reference_lead) {
      throw std::invalid_argument("ClosedLoop: reference has " +
                                  std::to_string(reference_->size()) + " samples; needs " +
                                  std::to_string(timing_.horizon + timing_.reference_lead));
    }
  }

  int NumParameters() const { return controller_->NumParameters(); }
  const Controller<T>& controller() const { return *controller_; }
  const Integrator<T>& integrator() const { return *integrator_; }
  const DiffDriveParams& robot() const { return robot_; }
  const LoopTiming& timing() const { return timing_; }
  const Pose<double>& initial_pose() const { return initial_pose_; }
  const std::vector<ReferenceSample>& reference() const { return *reference_; }

  /// Runs the N steps with controller parameters `params`, calling on_step(StepRecord<T>)
  /// after each control is chosen. Returns the final pose q[N].
  template <typename OnStep>
  Pose<T> Run(std::span<const T> params, OnStep&& on_step) const {
    using std::cos;
    using std::sin;
    Pose<T> q{T(initial_pose_.x), T(initial_pose_.y), T(initial_pose_.theta)};
    ControllerInput<T> input;
    input.previous_wheels = {T(0.0), T(0.0)};
    const std::vector<ReferenceSample>& reference = *reference_;
    for (int k = 0; k < timing_.horizon; ++k) {
      const ReferenceSample& r = reference[k + timing_.reference_lead];
      const Pose<T> error = GlobalError(r.pose, q);
      input.error = ToRobotFrame(error, T(cos(q.theta)), T(sin(q.theta)));
      if (k == 0) input.previous_error = input.error;
      input.reference_twist = r.twist;
      const WheelSpeeds<T> wheels = controller_->Compute(params, input);
      const Twist<T> twist = ToTwist(wheels, robot_);
      on_step(StepRecord<T>{k, q, r, error, input.error, wheels, twist});
      q = integrator_->Advance(q, twist, timing_.dt_s);
      input.previous_error = input.error;
      input.previous_wheels = wheels;
    }
    return q;
  }

 private:
  const DiffDriveParams robot_;
  const std::shared_ptr<const Controller<T>> controller_;
  const std::shared_ptr<const Integrator<T>> integrator_;
  const std::shared_ptr<const std::vector<ReferenceSample>> reference_;
  const Pose<double> initial_pose_;
  const LoopTiming timing_;
};

}  // namespace kinetune::models

#pragma once
// The closed-loop rollout of the paper (figure 2): at every control step k = 0..N-1
//   e[k]  = r[k + lead] - q[k]           (eq. 21, heading wrapped)
//   em[k] = Rot(theta[k]) e[k]           (eq. 22)
//   c[k] = controller(em[k], em[k-1], c[k-1], twist of r[k + lead], of r[k + lead + preview])
//                                               (the commanded wheel speeds; c[-1] = 0)
//   (VR, VL)[k] = actuators(c[k], ...)          (the robot's limits and delay, actuator.h;
//                                                c[k] itself unless the case sets them)
//   q[k+1] = integrator(q[k], twist(VR, VL)[k], dt)
// Run(params, perturbation, on_step) runs the same loop on a real robot that differs from the
// model (perturbation.h: measured-pose noise, wheel-speed gains and noise), for robustness
// evaluation; without one the loop is exactly the above.
// Parameters (robot, controller structure, reference samples) are immutable and shared;
// the rollout state lives on the stack of Run, so Run is const, thread-safe and allocates
// nothing.

#include <array>
#include <memory>
#include <type_traits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinetune/models/actuator.h"
#include "kinetune/models/controller.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/integrator.h"
#include "kinetune/models/perturbation.h"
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
  const WheelSpeeds<T>& command;       ///< c[k], what the controller commanded at k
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
  /// t = 0; `actuators` valid. Throws std::invalid_argument otherwise.
  ClosedLoop(DiffDriveParams robot, std::shared_ptr<const Controller<T>> controller,
             std::shared_ptr<const Integrator<T>> integrator,
             std::shared_ptr<const std::vector<ReferenceSample>> reference,
             Pose<double> initial_pose, LoopTiming timing, ActuatorParams actuators = {})
      : robot_(robot),
        controller_(std::move(controller)),
        integrator_(std::move(integrator)),
        reference_(std::move(reference)),
        initial_pose_(initial_pose),
        timing_(timing),
        actuators_(actuators) {
    std::string error;
    if (!robot_.IsValid(&error)) throw std::invalid_argument(error);
    if (!actuators_.IsValid(&error)) throw std::invalid_argument(error);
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
  const ActuatorParams& actuators() const { return actuators_; }
  const Pose<double>& initial_pose() const { return initial_pose_; }
  const std::vector<ReferenceSample>& reference() const { return *reference_; }

  /// Runs the N steps with controller parameters `params`, calling on_step(StepRecord<T>)
  /// after each control is chosen and applied. Returns the final pose q[N].
  template <typename OnStep>
  Pose<T> Run(std::span<const T> params, OnStep&& on_step) const {
    return RunWith(params, nullptr, on_step);
  }

  /// Run on a real robot that differs from the model as `perturbation` says (perturbation.h);
  /// the StepRecords hold the true pose and its error, the error the controller saw (of the
  /// measured pose) as error_robot, and the wheel speeds the real wheels made. Throws
  /// std::invalid_argument when the perturbation does not fit the horizon.
  template <typename OnStep>
  Pose<T> Run(std::span<const T> params, const LoopPerturbation& perturbation,
              OnStep&& on_step) const {
    std::string error;
    if (!perturbation.IsValid(timing_.horizon, &error)) throw std::invalid_argument(error);
    return RunWith(params, &perturbation, on_step);
  }

 private:
  template <typename OnStep>
  Pose<T> RunWith(std::span<const T> params, const LoopPerturbation* perturbation,
                  OnStep& on_step) const {
    const int workspace_size = controller_->WorkspaceSize();
    if constexpr (std::is_arithmetic_v<T>) {
      if (workspace_size > 0) {
        // On the stack: a rollout allocates nothing. Only plain scalars get a workspace;
        // a buffer of derivative-carrying scalars would not fit a thread's stack.
        std::array<T, Controller<T>::kMaxWorkspace> workspace;
        const std::span<T> used(workspace.data(), static_cast<std::size_t>(workspace_size));
        controller_->Prepare(params, used);
        return RunSteps(params, used, perturbation, on_step);
      }
    }
    return RunSteps(params, std::span<const T>(), perturbation, on_step);
  }

  // `perturbation` null: the nominal loop, exactly the paper's arithmetic.
  template <typename OnStep>
  Pose<T> RunSteps(std::span<const T> params, std::span<const T> workspace,
                   const LoopPerturbation* perturbation, OnStep& on_step) const {
    Pose<T> q{T(initial_pose_.x), T(initial_pose_.y), T(initial_pose_.theta)};
    ControllerInput<T> input;
    input.previous_wheels = {T(0.0), T(0.0)};
    ActuatorState<T> actuator_state{{T(0.0), T(0.0)}, {T(0.0), T(0.0)}};
    const std::vector<ReferenceSample>& reference = *reference_;
    const int preview = controller_->PreviewSteps();
    const int samples = static_cast<int>(reference.size());
    for (int k = 0; k < timing_.horizon; ++k) {
      const ReferenceSample& r = reference[k + timing_.reference_lead];
      const Pose<T> error = GlobalError(r.pose, q);
      const HeadingTrig<T> trig = TrigOf(q.theta);
      if (perturbation != nullptr && !perturbation->pose_noise.empty()) {
        // The controller sees the error of the measured pose, in the measured frame.
        const Pose<T> measured = MeasuredPose(*perturbation, k, q);
        const HeadingTrig<T> measured_trig = TrigOf(measured.theta);
        input.error = ToRobotFrame(GlobalError(r.pose, measured), measured_trig.cos,
                                   measured_trig.sin);
      } else {
        input.error = ToRobotFrame(error, trig.cos, trig.sin);
      }
      if (k == 0) input.previous_error = input.error;
      input.reference_twist = r.twist;
      input.reference_twist_ahead =
          reference[PreviewIndex(k + timing_.reference_lead, preview, samples)].twist;
      const WheelSpeeds<T> command = controller_->Compute(params, workspace, input);
      WheelSpeeds<T> wheels =
          ApplyActuators(actuators_, timing_.dt_s, command, &actuator_state, nullptr);
      if (perturbation != nullptr) wheels = RealWheelSpeeds(*perturbation, k, wheels);
      const Twist<T> twist = ToTwist(wheels, robot_);
      on_step(StepRecord<T>{k, q, r, error, input.error, wheels, twist, command});
      q = integrator_->Advance(q, trig, twist, timing_.dt_s);
      input.previous_error = input.error;
      input.previous_wheels = command;
    }
    return q;
  }

  const DiffDriveParams robot_;
  const std::shared_ptr<const Controller<T>> controller_;
  const std::shared_ptr<const Integrator<T>> integrator_;
  const std::shared_ptr<const std::vector<ReferenceSample>> reference_;
  const Pose<double> initial_pose_;
  const LoopTiming timing_;
  const ActuatorParams actuators_;
};

}  // namespace kinetune::models

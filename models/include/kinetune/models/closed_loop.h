#pragma once
// The closed-loop rollout of the paper (figure 2): at every control step k = 0..N-1
//   e[k]  = r[k + lead] - q[k]           (eq. 21, heading wrapped)
//   em[k] = Rot(theta[k]) e[k]           (eq. 22)
//   ea[k] = Rot(theta[k]) (r[k + lead + preview] - q[k])   (the error ahead, when it is read)
//   c[k] = controller(em[k], em[k-1], c[k-1], ea[k], twist of r[k + lead], of
//                     r[k + lead + preview])   (the commanded wheel speeds; c[-1] = 0)
//   (VR, VL)[k] = actuators(c[k], ...)          (the robot's limits and delay, actuator.h;
//                                                c[k] itself unless the case sets them)
//   q[k+1] = integrator(q[k], twist(VR, VL)[k], dt)
// Run(params, perturbation, on_step) runs the same loop on a real robot that differs from the
// model (perturbation.h: measured-pose noise, wheel-speed gains and noise), for robustness
// evaluation; without one the loop is exactly the above. Run(params, plant, on_step) runs it
// on a physics plant (plant.h; T = double only): the plant's step replaces "twist + integrator"
// (q[k+1] is the pose it measures, (VR, VL)[k] the wheel speeds its wheels made), the rest of
// the loop is the same code. With a receding horizon
// (receding_horizon.h; T = double only) c[k] is the first command of the horizon's optimum,
// started from the controller's own commands.
// Parameters (robot, controller structure, reference samples) are immutable and shared;
// the rollout state lives on the stack of Run, so Run is const, thread-safe and allocates
// nothing.

#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <type_traits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinetune/models/actuator.h"
#include "kinetune/models/controller.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/integrator.h"
#include "kinetune/models/loop_step.h"
#include "kinetune/models/perturbation.h"
#include "kinetune/models/plant.h"
#include "kinetune/models/receding_horizon.h"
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

/// What a closed loop is made of, each part by name. toolbox/config's LoopBuilder makes one
/// from a case (and is the only place that should): a loop assembled by hand can drop a part of
/// its case (its actuators, its receding horizon) without a test noticing.
template <typename T>
struct LoopParts {
  DiffDriveParams robot{};  ///< the robot the loop drives: its kinematics turn wheels into a twist
  std::shared_ptr<const Controller<T>> controller{};
  std::shared_ptr<const Integrator<T>> integrator{};
  /// At least timing.horizon + timing.reference_lead samples taken every dt_s from t = 0.
  std::shared_ptr<const std::vector<ReferenceSample>> reference{};
  Pose<double> initial_pose{};
  LoopTiming timing{};
  ActuatorParams actuators{};  ///< the robot's limits and delay; none by default
  RecedingHorizonParams receding_horizon{};  ///< off by default
  /// The robot the controller was designed for, which its receding horizon predicts with; the
  /// loop's own robot when unset. A perturbed loop drives a real robot that differs from it,
  /// and an online optimiser must not know the real robot's geometry.
  std::optional<DiffDriveParams> design_robot{};
};

template <typename T>
class ClosedLoop {
 public:
  /// Throws std::invalid_argument when a part is missing or invalid, or the reference is short.
  explicit ClosedLoop(LoopParts<T> parts)
      : robot_(parts.robot),
        controller_(std::move(parts.controller)),
        integrator_(std::move(parts.integrator)),
        reference_(std::move(parts.reference)),
        initial_pose_(parts.initial_pose),
        timing_(parts.timing),
        actuators_(parts.actuators),
        plant_actuators_(parts.actuators.WithoutServoLag()),
        servo_lag_(ServoLagOver(parts.actuators.servo_time_constant_s, parts.timing.dt_s)),
        receding_horizon_(parts.receding_horizon),
        design_robot_(parts.design_robot.value_or(parts.robot)) {
    std::string error;
    if (!robot_.IsValid(&error)) throw std::invalid_argument(error);
    if (!design_robot_.IsValid(&error)) throw std::invalid_argument(error);
    if (!actuators_.IsValid(&error)) throw std::invalid_argument(error);
    if (!receding_horizon_.IsValid(&error)) throw std::invalid_argument(error);
    if (receding_horizon_.Enabled()) {
      if (!std::is_same_v<T, double>) {
        throw std::invalid_argument(
            "ClosedLoop: a receding horizon runs on plain numbers (it has no derivatives)");
      }
      // It predicts a servo lag (receding_horizon.h), not commands held back by periods.
      if (actuators_.delay_steps != 0 || actuators_.max_wheel_acceleration_mps2 != 0) {
        throw std::invalid_argument(
            "receding_horizon: its model has no actuation delay or wheel-acceleration limit; "
            "set robot.actuation_delay_steps and robot.max_wheel_acceleration_mps2 to 0");
      }
    }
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
  const RecedingHorizonParams& receding_horizon() const { return receding_horizon_; }
  const DiffDriveParams& design_robot() const { return design_robot_; }
  const std::vector<ReferenceSample>& reference() const { return *reference_; }

  /// Runs the N steps with controller parameters `params`, calling on_step(StepRecord<T>)
  /// after each control is chosen and applied. Returns the final pose q[N].
  template <typename OnStep>
  Pose<T> Run(std::span<const T> params, OnStep&& on_step) const {
    return RunWith(params, nullptr, nullptr, on_step);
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
    return RunWith(params, &perturbation, nullptr, on_step);
  }

  /// Run on the physics plant `plant` (plant.h), first reset to the initial pose: each period
  /// the plant gets the actuators' (VR, VL)[k] as its servo targets and returns the pose it
  /// measures at the next control instant. The StepRecords hold the wheel speeds the wheels
  /// made and their twist; on_step of step k sees that step's extras in plant.Last().
  template <typename OnStep>
    requires std::is_same_v<T, double>
  Pose<T> Run(std::span<const T> params, PlantSession& plant, OnStep&& on_step) const {
    plant.Reset(initial_pose_);
    return RunWith(params, nullptr, &plant, on_step);
  }

  /// Run on the physics plant `plant` with the measurement and wheel noise of `perturbation`
  /// (perturbation.h): the controller sees the measured pose, the plant gets the noisy
  /// speeds as its servo targets. The plant is the real robot: its own wheels make its wheel
  /// radii, so a perturbation's wheel_speed_gain must be 1 (std::invalid_argument otherwise,
  /// as for one that does not fit the horizon).
  template <typename OnStep>
    requires std::is_same_v<T, double>
  Pose<T> Run(std::span<const T> params, const LoopPerturbation& perturbation,
              PlantSession& plant, OnStep&& on_step) const {
    std::string error;
    if (!perturbation.IsValid(timing_.horizon, &error)) throw std::invalid_argument(error);
    if (perturbation.wheel_speed_gain != std::array<double, 2>{1.0, 1.0}) {
      throw std::invalid_argument("LoopPerturbation: wheel_speed_gain must be 1 on a plant "
                                  "(the plant's wheels have their own radii)");
    }
    plant.Reset(initial_pose_);
    return RunWith(params, &perturbation, &plant, on_step);
  }

 private:
  template <typename OnStep>
  Pose<T> RunWith(std::span<const T> params, const LoopPerturbation* perturbation,
                  PlantSession* plant, OnStep& on_step) const {
    const int workspace_size = controller_->WorkspaceSize();
    if constexpr (std::is_arithmetic_v<T>) {
      if (workspace_size > 0) {
        // On the stack: a rollout allocates nothing. Only plain scalars get a workspace;
        // a buffer of derivative-carrying scalars would not fit a thread's stack.
        std::array<T, Controller<T>::kMaxWorkspace> workspace;
        const std::span<T> used(workspace.data(), static_cast<std::size_t>(workspace_size));
        controller_->Prepare(params, used);
        return RunSteps(params, used, perturbation, plant, on_step);
      }
    }
    return RunSteps(params, std::span<const T>(), perturbation, plant, on_step);
  }

  // `perturbation` and `plant` null: the nominal loop, exactly the paper's arithmetic.
  template <typename OnStep>
  Pose<T> RunSteps(std::span<const T> params, std::span<const T> workspace,
                   const LoopPerturbation* perturbation, [[maybe_unused]] PlantSession* plant,
                   OnStep& on_step) const {
    Pose<T> q{T(initial_pose_.x), T(initial_pose_.y), T(initial_pose_.theta)};
    ControllerInput<T> input;
    input.previous_wheels = {T(0.0), T(0.0)};
    ActuatorState<T> actuator_state{{T(0.0), T(0.0)}, {T(0.0), T(0.0)}};
    const std::vector<ReferenceSample>& reference = *reference_;
    const int preview = controller_->PreviewSteps();
    const bool reads_ahead = controller_->ReadsErrorAhead();
    const int samples = static_cast<int>(reference.size());
    [[maybe_unused]] HorizonMemory memory;
    for (int k = 0; k < timing_.horizon; ++k) {
      const ReferenceSample& r = reference[k + timing_.reference_lead];
      const ReferenceSample& ahead =
          reference[PreviewIndex(k + timing_.reference_lead, preview, samples)];
      const Pose<double>* ahead_pose = reads_ahead ? &ahead.pose : nullptr;
      const HeadingTrig<T> trig = TrigOf(q.theta);
      const SeenErrors<T> seen = SeeFrom(q, trig.cos, trig.sin, r.pose, ahead_pose, ScalarWrap());
      const Pose<T>& error = seen.global;
      Pose<T> known = q;  // the pose the controller knows
      if (perturbation != nullptr && !perturbation->pose_noise.empty()) {
        // The controller sees the errors of the measured pose, in the measured frame.
        known = MeasuredPose(*perturbation, k, q);
        const HeadingTrig<T> measured_trig = TrigOf(known.theta);
        const SeenErrors<T> measured = SeeFrom(known, measured_trig.cos, measured_trig.sin,
                                               r.pose, ahead_pose, ScalarWrap());
        input.error = measured.robot;
        input.error_ahead = measured.ahead_robot;
      } else {
        input.error = seen.robot;
        input.error_ahead = seen.ahead_robot;
      }
      if (k == 0) input.previous_error = input.error;
      input.reference_twist = r.twist;
      input.reference_twist_ahead = ahead.twist;
      WheelSpeeds<T> command = controller_->Compute(params, workspace, input);
      if constexpr (std::is_same_v<T, double>) {
        if (receding_horizon_.Enabled()) {
          command = RecedingHorizonCommand(params, workspace, k, known, input, command, &memory);
        }
      }
      // On a plant the servo is the plant's own: the model's lag would lag it twice.
      WheelSpeeds<T> wheels =
          ApplyActuators(plant != nullptr ? plant_actuators_ : actuators_, timing_.dt_s,
                         servo_lag_, command, &actuator_state, nullptr);
      if (perturbation != nullptr) wheels = RealWheelSpeeds(*perturbation, k, wheels);
      [[maybe_unused]] const PlantStep* measured = nullptr;
      if constexpr (std::is_same_v<T, double>) {
        if (plant != nullptr) {
          measured = &plant->Step(wheels, timing_.dt_s);
          wheels = measured->wheels;
        }
      }
      const Twist<T> twist = ToTwist(wheels, robot_);
      on_step(StepRecord<T>{k, q, r, error, input.error, wheels, twist, command});
      q = NextPose(q, trig, twist, measured);
      input.previous_error = input.error;
      input.previous_wheels = command;
    }
    return q;
  }

  // q[k+1]: the pose the plant measured, or the integrator's step of the model.
  Pose<T> NextPose(const Pose<T>& q, const HeadingTrig<T>& trig, const Twist<T>& twist,
                   [[maybe_unused]] const PlantStep* measured) const {
    if constexpr (std::is_same_v<T, double>) {
      if (measured != nullptr) return measured->pose;
    }
    return integrator_->Advance(q, trig, twist, timing_.dt_s);
  }

  // The first command of the horizon's optimum at step k (receding_horizon.h), started from
  // the controller's `command` and its rollout on the Euler model from the pose it knows, and
  // from the previous step's solution in `memory`.
  WheelSpeeds<double> RecedingHorizonCommand(std::span<const double> params,
                                             std::span<const double> workspace, int k,
                                             const Pose<double>& known,
                                             ControllerInput<double> input,
                                             WheelSpeeds<double> command,
                                             HorizonMemory* memory) const {
    const int h = std::min(receding_horizon_.steps, timing_.horizon - 1 - k);
    if (h <= 0) return command;  // the last step moves no pose J counts
    const std::vector<ReferenceSample>& reference = *reference_;
    const int lead = timing_.reference_lead;
    const int preview = controller_->PreviewSteps();
    const bool reads_ahead = controller_->ReadsErrorAhead();
    const int samples = static_cast<int>(reference.size());
    const double limit =
        actuators_.max_wheel_speed_mps > 0 ? actuators_.max_wheel_speed_mps : 5.0;
    const HorizonProblem problem{
        known, input.previous_wheels,
        std::span<const ReferenceSample>(reference).subspan(static_cast<std::size_t>(k + 1 + lead),
                                                            static_cast<std::size_t>(h)),
        timing_.dt_s, design_robot_, limit, receding_horizon_.rate_weight,
        receding_horizon_.terminal_weight,
        // The case's servos (also on a plant: they are the case's model of its servos).
        servo_lag_, memory->servo};
    const std::size_t n = static_cast<std::size_t>(2 * h);
    std::array<double, 2 * RecedingHorizonParams::kMaxSteps> own{};
    Pose<double> q = known;
    WheelSpeeds<double> u = command;
    WheelSpeeds<double> servo = memory->servo;
    for (int j = 0; j < h; ++j) {
      if (j > 0) {
        const ReferenceSample& r = reference[k + j + lead];
        const ReferenceSample& ahead = reference[PreviewIndex(k + j + lead, preview, samples)];
        const HeadingTrig<double> trig = TrigOf(q.theta);
        // The loop's own step of the controller's view (SeeFrom), on the predicted pose.
        const SeenErrors<double> seen = SeeFrom(q, trig.cos, trig.sin, r.pose,
                                                reads_ahead ? &ahead.pose : nullptr, ScalarWrap());
        input.previous_error = input.error;
        input.previous_wheels = u;
        input.error = seen.robot;
        input.error_ahead = seen.ahead_robot;
        input.reference_twist = r.twist;
        input.reference_twist_ahead = ahead.twist;
        u = controller_->Compute(params, workspace, input);
      }
      u = {std::clamp(u.right, -limit, limit), std::clamp(u.left, -limit, limit)};
      own[2 * j] = u.right;
      own[2 * j + 1] = u.left;
      q = PredictStep(problem, q, u, &servo);
    }
    const double* best = own.data();
    double best_cost = MinimiseHorizon(problem, receding_horizon_.max_iterations,
                                       std::span<double>(own.data(), n));
    std::array<double, 2 * RecedingHorizonParams::kMaxSteps> previous;
    if (memory->steps >= h) {
      std::copy_n(memory->shifted.begin(), n, previous.begin());
      const double cost = MinimiseHorizon(problem, receding_horizon_.max_iterations,
                                          std::span<double>(previous.data(), n));
      if (cost < best_cost) best = previous.data();
    }
    // The solution shifted by one step, its last command held, starts the next step.
    for (std::size_t i = 0; i + 2 < n; ++i) memory->shifted[i] = best[i + 2];
    memory->shifted[n - 2] = best[n - 2];
    memory->shifted[n - 1] = best[n - 1];
    memory->steps = h;
    // The servos' speeds at the next step, moved by the command applied now.
    memory->servo = LagTowards({best[0], best[1]}, memory->servo, servo_lag_.last);
    return {best[0], best[1]};
  }

  const DiffDriveParams robot_;
  const std::shared_ptr<const Controller<T>> controller_;
  const std::shared_ptr<const Integrator<T>> integrator_;
  const std::shared_ptr<const std::vector<ReferenceSample>> reference_;
  const Pose<double> initial_pose_;
  const LoopTiming timing_;
  const ActuatorParams actuators_;
  const ActuatorParams plant_actuators_;  // actuators_ with an ideal servo: a plant has its own
  const ServoLagFactors servo_lag_;       // actuators_' lag over a period, computed once
  const RecedingHorizonParams receding_horizon_;
  const DiffDriveParams design_robot_;
};

}  // namespace kinetune::models

#include "kinetune/toolbox/problem/rollout_derivatives.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/tracking_error.h"

namespace kinetune::toolbox {

namespace {

// The loop's own fields of a step's tape; the controller's tape follows, then the integrator's.
enum TapeField : int {
  kX,     // q[k]
  kY,
  kTheta,
  kCos,   // cos theta[k]
  kSin,   // sin theta[k]
  kEx,    // global error e[k]
  kEy,
  kEth,
  kEmx,   // robot-frame error em[k]
  kEmy,
  kEmth,
  kRight,  // the wheel speeds the robot makes, u[k] after the actuators (u~[k] = g u[k] + n[k]
  kLeft,   // on a perturbed robot)
  kSpeed,  // twist (V, Omega) of u[k]
  kTurnRate,
  kCommandRight,  // commanded wheel speeds c[k] (the controller's output)
  kCommandLeft,
  kPreviousRight,  // u[k-1] (u~[k-1] on a perturbed robot)
  kPreviousLeft,
  kDriveSlopeRight,  // the actuators' slopes (models::ActuatorSlopes)
  kDriveSlopeLeft,
  kHoldSlopeRight,
  kHoldSlopeLeft,
  kNextDriveSlopeRight,  // the servo's next speed w[k+1] = a' d + b' w[k] (a lag's; else a, b)
  kNextDriveSlopeLeft,
  kNextHoldSlopeRight,
  kNextHoldSlopeLeft,
  kMeasuredCos,  // cos and sin of the measured heading, the measured pose's global error:
  kMeasuredSin,  // what the controller's error em[k] is computed from (the true pose's
  kMeasuredEx,   // values when the pose is not noisy)
  kMeasuredEy,
  kAheadEx,  // the global error to the sample ahead (of the measured pose) and the same in the
  kAheadEy,  // robot's frame: what ex_ahead, ey_ahead read (zero when they are not read)
  kEmAheadX,
  kEmAheadY,
  kLoopFixed
};

// The loop state a step carries to the next.
enum StateField : int {
  kStateX,  // q[k]
  kStateY,
  kStateTheta,
  kStatePreviousEmx,  // em[k-1]
  kStatePreviousEmy,
  kStatePreviousEmth,
  kStateCommandRight,  // c[k-1], the controller's "previous wheel speeds"
  kStateCommandLeft,
  kStatePendingRight,  // the actuators' pending command
  kStatePendingLeft,
  kStateAppliedRight,  // w[k], the wheels' speeds at t_k (u[k-1], the actuators' output, with
  kStateAppliedLeft,   // an ideal servo)
  kStateRealRight,  // u~[k-1], what the wheels made of it (u[k-1] on the nominal robot)
  kStateRealLeft,
  kStateSize
};

models::ActuatorSlopes SlopesOf(const double* t) {
  models::ActuatorSlopes s;
  s.drive[0] = t[kDriveSlopeRight];
  s.drive[1] = t[kDriveSlopeLeft];
  s.previous[0] = t[kHoldSlopeRight];
  s.previous[1] = t[kHoldSlopeLeft];
  s.next_drive[0] = t[kNextDriveSlopeRight];
  s.next_drive[1] = t[kNextDriveSlopeLeft];
  s.next_previous[0] = t[kNextHoldSlopeRight];
  s.next_previous[1] = t[kNextHoldSlopeLeft];
  return s;
}

bool AllFinite(const double* v, int n) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += v[i] * 0.0;  // NaN or inf anywhere makes the sum NaN
  return sum == 0.0;
}

}  // namespace

std::string RolloutDerivatives::Unsupported(const models::ClosedLoop<double>& loop) {
  if (loop.controller().Derivatives() == nullptr) {
    return "the '" + std::string(loop.controller().Name()) +
           "' controller has no exact derivatives";
  }
  if (loop.integrator().Derivatives() == nullptr) {
    return "the '" + std::string(loop.integrator().Name()) +
           "' integrator has no exact derivatives";
  }
  return "";
}

RolloutDerivatives::RolloutDerivatives(std::shared_ptr<const models::ClosedLoop<double>> loop,
                                       ObjectiveTerms terms,
                                       std::shared_ptr<const CasePerturbation> perturbation)
    : loop_(std::move(loop)), terms_(terms), perturbation_(std::move(perturbation)) {
  if (!loop_) throw std::invalid_argument("RolloutDerivatives: no loop");
  if (loop_->receding_horizon().Enabled()) {
    throw std::invalid_argument(
        "the controller's commands go through a receding horizon, which has no derivatives");
  }
  if (perturbation_) {
    std::string why;
    if (!perturbation_->loop.IsValid(loop_->timing().horizon, &why)) {
      throw std::invalid_argument("RolloutDerivatives: " + why);
    }
    pose_noise_ = !perturbation_->loop.pose_noise.empty();
  }
  for (double w : {terms_.control_effort_weight, terms_.wheel_rate_weight}) {
    if (!(w >= 0) || !std::isfinite(w)) {
      throw std::invalid_argument("RolloutDerivatives: objective term weights must be finite "
                                  "and >= 0");
    }
  }
  actuators_ = loop_->actuators();
  const std::string why = Unsupported(*loop_);
  if (!why.empty()) throw std::invalid_argument("RolloutDerivatives: " + why);
  controller_ = loop_->controller().Derivatives();
  integrator_ = loop_->integrator().Derivatives();
  controller_tape_ = controller_->TapeSize();
  integrator_tape_ = integrator_->TapeSize();
  num_parameters_ = loop_->NumParameters();
  horizon_ = loop_->timing().horizon;
  lead_ = loop_->timing().reference_lead;
  preview_ = loop_->controller().PreviewSteps();
  reads_ahead_ = loop_->controller().ReadsErrorAhead();
  dt_s_ = loop_->timing().dt_s;
  servo_lag_ = models::ServoLagOver(actuators_.servo_time_constant_s, dt_s_);
  axle_length_m_ = loop_->robot().axle_length_m;
  // Traces are of nominal rollouts: a perturbed loop computes its own.
  trace_stride_ = perturbation_ ? 0 : models::BatchTraceStride(*loop_);

  // The passes reproduce the rollout's bits only if the controller's Forward computes what its
  // Compute does: check on a probe input.
  std::vector<double> params(num_parameters_);
  for (int i = 0; i < num_parameters_; ++i) params[i] = 0.3 * std::sin(1.3 * i + 0.2) + 0.35;
  models::ControllerInput<double> probe;
  probe.error = {0.11, -0.23, 0.31};
  probe.previous_error = {0.05, 0.13, -0.21};
  probe.previous_wheels = {0.17, -0.09};
  probe.error_ahead = {0.19, -0.27, 0.43};
  probe.reference_twist = {0.1, 0.12};
  probe.reference_twist_ahead = {0.07, -0.15};
  std::vector<double> tape(std::max(controller_tape_, 1));
  const models::WheelSpeeds<double> derived =
      controller_->Forward(params, models::SignalsOf(probe), tape.data());
  const models::WheelSpeeds<double> expected =
      loop_->controller().Compute(params, std::span<const double>(), probe);
  if (derived.right != expected.right || derived.left != expected.left) {
    std::ostringstream os;
    os.precision(17);
    os << "RolloutDerivatives: the '" << loop_->controller().Name() << "' controller computes ("
       << expected.right << ", " << expected.left
       << ") on a probe input where its derivatives' forward pass computes (" << derived.right
       << ", " << derived.left << ")";
    throw std::invalid_argument(os.str());
  }
}

int RolloutDerivatives::NumResiduals() const {
  return 3 * horizon_ + (terms_.control_effort_weight > 0 ? 2 * horizon_ : 0) +
         (terms_.wheel_rate_weight > 0 ? 2 * horizon_ : 0);
}

void RolloutDerivatives::CheckTrace(const double* trace, const char* method) const {
  if (trace != nullptr && trace_stride_ == 0) {
    throw std::invalid_argument(std::string("RolloutDerivatives::") + method +
                                ": a trace for a loop that does not run in SIMD lanes or is "
                                "perturbed");
  }
}

const double* RolloutDerivatives::RecordOf(const double* trace, int k) const {
  return trace != nullptr ? trace + static_cast<std::size_t>(k) * trace_stride_ : nullptr;
}

std::size_t RolloutDerivatives::TraceSize() const {
  return static_cast<std::size_t>(horizon_) * trace_stride_;
}

int RolloutDerivatives::TapeBlock() const {
  return kLoopFixed + controller_tape_ + integrator_tape_;
}

models::StepPoint RolloutDerivatives::PointOf(const double* t, int /*k*/) const {
  return {{t[kX], t[kY], t[kTheta]}, {t[kCos], t[kSin]}, {t[kSpeed], t[kTurnRate]}, dt_s_};
}

void RolloutDerivatives::Step(std::span<const double> params, int k, bool with_derivatives,
                              double* state, double* t, const double* recorded) const {
  const std::vector<models::ReferenceSample>& reference = loop_->reference();
  const models::ReferenceSample& r = reference[k + lead_];
  const models::ReferenceSample& ahead_sample =
      reference[models::PreviewIndex(k + lead_, preview_, static_cast<int>(reference.size()))];
  const models::Twist<double> ahead = ahead_sample.twist;
  const models::Pose<double>* ahead_pose = reads_ahead_ ? &ahead_sample.pose : nullptr;
  const models::Pose<double> q{state[0], state[1], state[2]};
  // The loop's step (models/loop_step.h), as ClosedLoop::RunSteps runs it.
  const models::HeadingTrig<double> trig =
      recorded != nullptr
          ? models::HeadingTrig<double>{recorded[models::kTraceCos], recorded[models::kTraceSin]}
          : models::TrigOf(q.theta);
  const models::SeenErrors<double> truth =
      models::SeeFrom(q, trig.cos, trig.sin, r.pose, ahead_pose, models::ScalarWrap());
  const models::Pose<double>& e = truth.global;
  // The controller's errors: of the measured pose, in the measured frame; the true pose's
  // without pose noise (no copy of them on this hot path).
  models::SeenErrors<double> measured_errors;
  const models::SeenErrors<double>* seen_errors = &truth;
  models::HeadingTrig<double> seen_trig = trig;
  if (pose_noise_) {
    const models::Pose<double> measured = models::MeasuredPose(perturbation_->loop, k, q);
    seen_trig = models::TrigOf(measured.theta);
    measured_errors = models::SeeFrom(measured, seen_trig.cos, seen_trig.sin, r.pose,
                                      ahead_pose, models::ScalarWrap());
    seen_errors = &measured_errors;
  }
  const models::SeenErrors<double>& seen = *seen_errors;
  const models::Pose<double>& em = seen.robot;
  if (k == 0) {
    state[3] = em.x;
    state[4] = em.y;
    state[5] = em.theta;
  }
  t[kX] = q.x;
  t[kY] = q.y;
  t[kTheta] = q.theta;
  t[kCos] = trig.cos;
  t[kSin] = trig.sin;
  t[kEx] = e.x;
  t[kEy] = e.y;
  t[kEth] = e.theta;
  t[kEmx] = em.x;
  t[kEmy] = em.y;
  t[kEmth] = em.theta;
  t[kMeasuredCos] = seen_trig.cos;
  t[kMeasuredSin] = seen_trig.sin;
  t[kMeasuredEx] = seen.global.x;
  t[kMeasuredEy] = seen.global.y;
  if (reads_ahead_) {
    t[kAheadEx] = seen.ahead_global.x;
    t[kAheadEy] = seen.ahead_global.y;
    t[kEmAheadX] = seen.ahead_robot.x;
    t[kEmAheadY] = seen.ahead_robot.y;
  }
  const models::ControllerSignals signals = models::SignalArray(
      em, models::Pose<double>{state[3], state[4], state[5]},
      models::WheelSpeeds<double>{state[6], state[7]}, seen.ahead_robot, r.twist, ahead);
  const models::WheelSpeeds<double> command =
      recorded != nullptr
          ? controller_->Replay(params, signals, recorded + models::kTraceNetwork, t + kLoopFixed)
          : controller_->Forward(params, signals, t + kLoopFixed);
  models::ActuatorState<double> actuator{{state[kStatePendingRight], state[kStatePendingLeft]},
                                         {state[kStateAppliedRight], state[kStateAppliedLeft]}};
  models::ActuatorSlopes slopes;
  const models::WheelSpeeds<double> wheels =
      models::ApplyActuators(actuators_, dt_s_, servo_lag_, command, &actuator, &slopes);
  t[kCommandRight] = command.right;
  t[kCommandLeft] = command.left;
  t[kPreviousRight] = state[kStateRealRight];
  t[kPreviousLeft] = state[kStateRealLeft];
  t[kDriveSlopeRight] = slopes.drive[0];
  t[kDriveSlopeLeft] = slopes.drive[1];
  t[kHoldSlopeRight] = slopes.previous[0];
  t[kHoldSlopeLeft] = slopes.previous[1];
  t[kNextDriveSlopeRight] = slopes.next_drive[0];
  t[kNextDriveSlopeLeft] = slopes.next_drive[1];
  t[kNextHoldSlopeRight] = slopes.next_previous[0];
  t[kNextHoldSlopeLeft] = slopes.next_previous[1];
  const models::WheelSpeeds<double> real =
      perturbation_ ? models::RealWheelSpeeds(perturbation_->loop, k, wheels) : wheels;
  t[kRight] = real.right;
  t[kLeft] = real.left;
  const models::Twist<double> twist = models::ToTwist(real, loop_->robot());
  t[kSpeed] = twist.v;
  t[kTurnRate] = twist.omega;
  const models::Pose<double> next = integrator_->Forward(
      {q, trig, twist, dt_s_}, with_derivatives, t + kLoopFixed + controller_tape_);
  state[0] = next.x;
  state[1] = next.y;
  state[2] = next.theta;
  state[3] = em.x;
  state[4] = em.y;
  state[5] = em.theta;
  state[kStateCommandRight] = command.right;
  state[kStateCommandLeft] = command.left;
  state[kStatePendingRight] = actuator.pending.right;
  state[kStatePendingLeft] = actuator.pending.left;
  state[kStateAppliedRight] = actuator.applied.right;  // wheels, bit for bit, without a lag
  state[kStateAppliedLeft] = actuator.applied.left;
  state[kStateRealRight] = real.right;
  state[kStateRealLeft] = real.left;
}

double RolloutDerivatives::CostAndGradient(std::span<const double> params, double scale,
                                           std::span<double> gradient,
                                           DerivativeWorkspace* workspace,
                                           const double* trace) const {
  if (static_cast<int>(params.size()) != num_parameters_ ||
      static_cast<int>(gradient.size()) != num_parameters_) {
    throw std::invalid_argument("RolloutDerivatives::CostAndGradient: params and gradient must "
                                "have " + std::to_string(num_parameters_) + " entries");
  }
  CheckTrace(trace, "CostAndGradient");
  const int n = horizon_;
  const int block = TapeBlock();
  double* tape = workspace->Get(static_cast<std::size_t>(block) * n);

  // ---- forward sweep: the rollout, recording the tape ----
  const models::Pose<double>& q0 = loop_->initial_pose();
  double state[kStateSize] = {q0.x, q0.y, q0.theta};
  const bool terms = terms_.Any();
  double sum_sq = 0.0;
  double sum_u2 = 0.0;
  double sum_du2 = 0.0;
  for (int k = 0; k < n; ++k) {
    double* t = tape + static_cast<std::size_t>(k) * block;
    Step(params, k, /*with_derivatives=*/true, state, t, RecordOf(trace, k));
    sum_sq += t[kEx] * t[kEx] + t[kEy] * t[kEy] + t[kEth] * t[kEth];  // as TrackingCost
    if (terms) {  // as TrackingObjective
      sum_u2 += t[kRight] * t[kRight] + t[kLeft] * t[kLeft];
      const double d_right = t[kRight] - t[kPreviousRight];
      const double d_left = t[kLeft] - t[kPreviousLeft];
      sum_du2 += d_right * d_right + d_left * d_left;
    }
  }
  const double mean = 0.5 / n;
  const double cost =
      terms ? sum_sq * mean +
                  (terms_.control_effort_weight * sum_u2 + terms_.wheel_rate_weight * sum_du2) *
                      mean
            : sum_sq * (0.5 / n);
  if (!std::isfinite(cost)) return cost;

  // ---- backward sweep: adjoints of q[k+1], em[k] (as step k+1's previous error), c[k] (as
  // step k+1's previous wheel speeds) and the actuators' state after step k (the pending
  // command, u[k] as step k+1's u[k-1]) ----
  const double inv_axle = 1.0 / axle_length_m_;
  const double seed = scale / n;  // dJ/de[k] = e[k] / N
  const double effort_seed = scale * terms_.control_effort_weight / n;
  const double rate_seed = scale * terms_.wheel_rate_weight / n;
  const bool transparent = actuators_.IsTransparent();
  // With a servo lag the next state's wheel speeds w[k+1] are not u[k]: applied_bar is then
  // w[k+1]'s adjoint alone, and output_bar carries u[k]'s from step k+1's rate term.
  const bool lag = actuators_.HasServoLag();
  double output_bar[2] = {0.0, 0.0};
  double q_bar[3] = {0.0, 0.0, 0.0};
  double prev_em_bar[3] = {0.0, 0.0, 0.0};
  double prev_wheel_bar[2] = {0.0, 0.0};
  double pending_bar[2] = {0.0, 0.0};
  double applied_bar[2] = {0.0, 0.0};
  for (int k = n - 1; k >= 0; --k) {
    const double* t = tape + static_cast<std::size_t>(k) * block;
    const double c = t[kCos];
    const double s = t[kSin];
    // Integrator: q[k+1] = g(q[k], cos, sin, V, Omega).
    double trig_bar[2];
    double twist_bar[2];
    integrator_->Reverse(PointOf(t, k), t + kLoopFixed + controller_tape_, q_bar, trig_bar,
                         twist_bar);
    double c_bar = trig_bar[0];
    double s_bar = trig_bar[1];
    // u[k]: its twist, its uses at step k+1 and the objective's terms; then the actuators
    // (c[k] itself when they are transparent: then both adjoints are c[k]'s) and the
    // command's use at step k+1; then the controller.
    const double* carry = lag ? output_bar : applied_bar;
    const double carried[2] = {transparent ? prev_wheel_bar[0] + carry[0] : carry[0],
                               transparent ? prev_wheel_bar[1] + carry[1] : carry[1]};
    // The objective terms' shares of the adjoints of u~[k] (the wheels the robot makes) and of
    // u~[k-1] (the rate term's).
    double term_bar[2] = {0.0, 0.0};
    double previous_u_bar[2] = {0.0, 0.0};
    if (terms) {
      const double d_right = t[kRight] - t[kPreviousRight];
      const double d_left = t[kLeft] - t[kPreviousLeft];
      term_bar[0] = effort_seed * t[kRight] + rate_seed * d_right;
      term_bar[1] = effort_seed * t[kLeft] + rate_seed * d_left;
      previous_u_bar[0] = -rate_seed * d_right;
      previous_u_bar[1] = -rate_seed * d_left;
    }
    models::WheelSpeeds<double> u_bar;
    if (!perturbation_) {
      u_bar = {carried[0] + 0.5 * twist_bar[0] + twist_bar[1] * inv_axle,
               carried[1] + 0.5 * twist_bar[0] - twist_bar[1] * inv_axle};
      if (terms) {
        u_bar.right += term_bar[0];
        u_bar.left += term_bar[1];
      }
    } else {
      // The twist and the terms read u~ = g u + n: their adjoint reaches u scaled by g.
      const std::array<double, 2>& g = perturbation_->loop.wheel_speed_gain;
      double real_bar[2] = {0.5 * twist_bar[0] + twist_bar[1] * inv_axle,
                            0.5 * twist_bar[0] - twist_bar[1] * inv_axle};
      if (terms) {
        real_bar[0] += term_bar[0];
        real_bar[1] += term_bar[1];
        previous_u_bar[0] *= g[0];
        previous_u_bar[1] *= g[1];
      }
      u_bar = {carried[0] + g[0] * real_bar[0], carried[1] + g[1] * real_bar[1]};
    }
    models::WheelSpeeds<double> wheel_bar = u_bar;
    if (transparent) {
      applied_bar[0] = previous_u_bar[0];
      applied_bar[1] = previous_u_bar[1];
    } else {
      models::WheelSpeeds<double> command_bar;
      models::ActuatorState<double> state_bar;
      models::ActuatorReverse(actuators_, SlopesOf(t), u_bar, {pending_bar[0], pending_bar[1]},
                              &command_bar, &state_bar,
                              lag ? models::WheelSpeeds<double>{applied_bar[0], applied_bar[1]}
                                  : models::WheelSpeeds<double>{0.0, 0.0});
      wheel_bar = {prev_wheel_bar[0] + command_bar.right, prev_wheel_bar[1] + command_bar.left};
      pending_bar[0] = state_bar.pending.right;
      pending_bar[1] = state_bar.pending.left;
      if (lag) {
        applied_bar[0] = state_bar.applied.right;
        applied_bar[1] = state_bar.applied.left;
        output_bar[0] = previous_u_bar[0];
        output_bar[1] = previous_u_bar[1];
      } else {
        applied_bar[0] = state_bar.applied.right + previous_u_bar[0];
        applied_bar[1] = state_bar.applied.left + previous_u_bar[1];
      }
    }
    double signal_bar[models::kNumStateSignals] = {};
    controller_->Reverse(params, t + kLoopFixed, wheel_bar, gradient, signal_bar);
    const double em_bar[3] = {prev_em_bar[0] + signal_bar[0], prev_em_bar[1] + signal_bar[1],
                              prev_em_bar[2] + signal_bar[2]};
    const double* ahead_bar = signal_bar + static_cast<int>(models::ControllerSignal::kErrorAheadX);
    // em = Rot(theta_m) e_m, of the measured pose m = q + n (m = q without pose noise, and then
    // the measured heading's cos and sin are theta[k]'s own).
    const double mc = t[kMeasuredCos];
    const double ms = t[kMeasuredSin];
    const double mex = t[kMeasuredEx];
    const double mey = t[kMeasuredEy];
    double ex_bar = mc * em_bar[0] - ms * em_bar[1];
    double ey_bar = ms * em_bar[0] + mc * em_bar[1];
    double eth_bar = em_bar[2];
    double mc_bar = 0.0;
    double ms_bar = 0.0;
    if (pose_noise_) {
      mc_bar = mex * em_bar[0] + mey * em_bar[1];
      ms_bar = mey * em_bar[0] - mex * em_bar[1];
    } else {
      c_bar += mex * em_bar[0] + mey * em_bar[1];
      s_bar += mey * em_bar[0] - mex * em_bar[1];
    }
    if (reads_ahead_) {
      // The error ahead, ea = Rot(theta_m) (r_ahead - m): the same rotation of another error.
      const double aex = t[kAheadEx];
      const double aey = t[kAheadEy];
      ex_bar += mc * ahead_bar[0] - ms * ahead_bar[1];
      ey_bar += ms * ahead_bar[0] + mc * ahead_bar[1];
      eth_bar += ahead_bar[2];
      (pose_noise_ ? mc_bar : c_bar) += aex * ahead_bar[0] + aey * ahead_bar[1];
      (pose_noise_ ? ms_bar : s_bar) += aey * ahead_bar[0] - aex * ahead_bar[1];
    }
    // The objective's own term.
    ex_bar += seed * t[kEx];
    ey_bar += seed * t[kEy];
    eth_bar += seed * t[kEth];
    // e = r - q and e_m = r - m (wrap: slope 1; dm/dq = I), cos and sin of theta[k] (and of
    // the measured heading).
    q_bar[0] = q_bar[0] - ex_bar;
    q_bar[1] = q_bar[1] - ey_bar;
    q_bar[2] = q_bar[2] - eth_bar - s * c_bar + c * s_bar;
    if (pose_noise_) q_bar[2] += -ms * mc_bar + mc * ms_bar;
    for (int i = 0; i < 3; ++i) prev_em_bar[i] = signal_bar[3 + i];
    prev_wheel_bar[0] = signal_bar[6];
    prev_wheel_bar[1] = signal_bar[7];
  }
  return cost;
}

bool RolloutDerivatives::Forward(std::span<const double> params, const ForwardOutputs& out,
                                 DerivativeWorkspace* workspace) const {
  const int n = horizon_;
  const int p = num_parameters_;
  auto check = [&](std::span<double> span, std::size_t expected, const char* name) {
    if (!span.empty() && span.size() != expected) {
      throw std::invalid_argument(std::string("RolloutDerivatives::Forward: ") + name + " has " +
                                  std::to_string(span.size()) + " entries; expected " +
                                  std::to_string(expected));
    }
  };
  if (static_cast<int>(params.size()) != p) {
    throw std::invalid_argument("RolloutDerivatives::Forward: params has " +
                                std::to_string(params.size()) + " entries; expected " +
                                std::to_string(p));
  }
  const std::size_t num_residuals = static_cast<std::size_t>(NumResiduals());
  check(out.residuals, num_residuals, "residuals");
  check(out.residual_jacobian, num_residuals * p, "residual_jacobian");
  check(out.wheels, static_cast<std::size_t>(2) * n, "wheels");
  check(out.wheel_jacobian, static_cast<std::size_t>(2) * n * p, "wheel_jacobian");
  const bool sensitivities = !out.residual_jacobian.empty() || !out.wheel_jacobian.empty();
  CheckTrace(out.trace, "Forward");

  // Workspace: one tape block, then (with sensitivities) the rows of dS/dw.
  const int block = TapeBlock();
  // The error ahead's three rows only for a controller that reads it; a servo lag's four (the
  // wheels' speeds at t_k+1 and u[k-1], which it tells apart) only with a lag.
  const int lag_row = reads_ahead_ ? 28 : 25;
  const int num_rows = lag_row + (actuators_.HasServoLag() ? 4 : 0);
  double* t = workspace->Get(block + (sensitivities ? static_cast<std::size_t>(num_rows) * p : 0));
  double* rows = t + block;
  double* sq[3] = {rows, rows + p, rows + 2 * p};                 // dq[k]/dw
  double* sem[3] = {rows + 3 * p, rows + 4 * p, rows + 5 * p};    // dem[k]/dw
  double* sprev[3] = {rows + 6 * p, rows + 7 * p, rows + 8 * p};  // dem[k-1]/dw
  double* swheel[2] = {rows + 9 * p, rows + 10 * p};              // d(VR, VL)[k-1]/dw
  double* sout[2] = {rows + 11 * p, rows + 12 * p};               // d(VR, VL)[k]/dw
  double* stwist[2] = {rows + 13 * p, rows + 14 * p};             // d(V, Omega)[k]/dw
  double* spending[2] = {rows + 15 * p, rows + 16 * p};           // the pending command's
  double* sapplied[2] = {rows + 17 * p, rows + 18 * p};           // du[k-1]/dw
  double* su[2] = {rows + 19 * p, rows + 20 * p};                 // du[k]/dw
  double* sreal[2] = {rows + 21 * p, rows + 22 * p};              // du~[k]/dw (perturbed)
  double* sreal_previous[2] = {rows + 23 * p, rows + 24 * p};     // du~[k-1]/dw (perturbed)
  double* sahead[3] = {rows + 25 * p, rows + 26 * p, rows + 27 * p};  // dea[k]/dw
  // With a servo lag sapplied is dw[k]/dw, the wheels' speeds at t_k, which are not u[k-1]:
  double* snext[2] = {rows + lag_row * p, rows + (lag_row + 1) * p};            // dw[k+1]/dw
  double* sprevious_u[2] = {rows + (lag_row + 2) * p, rows + (lag_row + 3) * p};  // du[k-1]/dw
  if (sensitivities) std::fill(rows, rows + static_cast<std::size_t>(num_rows) * p, 0.0);

  const double residual_factor = out.residual_scale / std::sqrt(2.0 * n);
  const double inv_axle = 1.0 / axle_length_m_;
  // The objective terms' residuals follow the 3N tracking ones, 2N per term.
  const double effort_factor =
      out.residual_scale * std::sqrt(terms_.control_effort_weight / (2.0 * n));
  const double rate_factor = out.residual_scale * std::sqrt(terms_.wheel_rate_weight / (2.0 * n));
  const int effort_row = terms_.control_effort_weight > 0 ? 3 * n : -1;
  const int rate_row = terms_.wheel_rate_weight > 0
                           ? 3 * n + (terms_.control_effort_weight > 0 ? 2 * n : 0)
                           : -1;
  const bool transparent = actuators_.IsTransparent();
  const bool lag = actuators_.HasServoLag();

  const models::Pose<double>& q0 = loop_->initial_pose();
  double state[kStateSize] = {q0.x, q0.y, q0.theta};
  bool finite = true;
  double sum_sq = 0.0;  // J's sum: finite residuals whose squares overflow are not finite
  for (int k = 0; k < n; ++k) {
    Step(params, k, sensitivities, state, t, RecordOf(out.trace, k));
    sum_sq += t[kEx] * t[kEx] + t[kEy] * t[kEy] + t[kEth] * t[kEth];
    const double d_right = t[kRight] - t[kPreviousRight];
    const double d_left = t[kLeft] - t[kPreviousLeft];
    if (!out.residuals.empty()) {
      out.residuals[3 * k] = residual_factor * t[kEx];
      out.residuals[3 * k + 1] = residual_factor * t[kEy];
      out.residuals[3 * k + 2] = residual_factor * t[kEth];
      if (effort_row >= 0) {
        out.residuals[effort_row + 2 * k] = effort_factor * t[kRight];
        out.residuals[effort_row + 2 * k + 1] = effort_factor * t[kLeft];
      }
      if (rate_row >= 0) {
        out.residuals[rate_row + 2 * k] = rate_factor * d_right;
        out.residuals[rate_row + 2 * k + 1] = rate_factor * d_left;
      }
    }
    if (!out.wheels.empty()) {
      out.wheels[2 * k] = t[kCommandRight];
      out.wheels[2 * k + 1] = t[kCommandLeft];
    }
    finite = finite && std::isfinite(t[kEx] + t[kEy] + t[kEth] + t[kRight] + t[kLeft] +
                                     t[kCommandRight] + t[kCommandLeft]);
    if (!sensitivities) continue;

    // The measured heading's cos and sin (theta[k]'s own without pose noise).
    const double c = t[kMeasuredCos];
    const double s = t[kMeasuredSin];
    // Residual rows: de[k]/dw = -dq[k]/dw (the wrap has slope 1).
    if (!out.residual_jacobian.empty()) {
      for (int a = 0; a < 3; ++a) {
        double* row = out.residual_jacobian.data() + static_cast<std::size_t>(3 * k + a) * p;
        const double* src = sq[a];
        for (int j = 0; j < p; ++j) row[j] = -residual_factor * src[j];
      }
    }
    // em = Rot(theta_m) (r - m), m = q + n:
    //   d emx = -c dx - s dy + emy dtheta,  d emy = s dx - c dy - emx dtheta,  d ethm = -dtheta;
    // the error ahead is the same rotation of another reference sample's error.
    const auto rotated_rows = [&](double ex, double ey, double* const* out_rows) {
      for (int j = 0; j < p; ++j) {
        const double dx = sq[0][j];
        const double dy = sq[1][j];
        const double dth = sq[2][j];
        out_rows[0][j] = -c * dx - s * dy + ey * dth;
        out_rows[1][j] = s * dx - c * dy - ex * dth;
        out_rows[2][j] = -dth;
      }
    };
    rotated_rows(t[kEmx], t[kEmy], sem);
    if (k == 0) {
      for (int a = 0; a < 3; ++a) std::copy(sem[a], sem[a] + p, sprev[a]);
    }
    if (reads_ahead_) rotated_rows(t[kEmAheadX], t[kEmAheadY], sahead);
    // Controller: d(VR, VL)[k]/dw from the state signals' rows.
    const double* signal_rows[models::kNumStateSignals] = {
        sem[0],    sem[1],    sem[2],    sprev[0],  sprev[1], sprev[2],
        swheel[0], swheel[1], sahead[0], sahead[1], sahead[2]};
    controller_->Tangent(params, t + kLoopFixed, signal_rows, sout[0], sout[1]);
    if (!out.wheel_jacobian.empty()) {
      for (int a = 0; a < 2; ++a) {
        std::copy(sout[a], sout[a] + p,
                  out.wheel_jacobian.data() + static_cast<std::size_t>(2 * k + a) * p);
      }
    }
    // The actuators: du[k]/dw (c[k]'s rows when they are transparent; then u[k-1] = c[k-1]).
    double* const* u_rows = sout;
    const double* const* previous_u_rows = swheel;
    if (!transparent) {
      models::ActuatorTangent(actuators_, SlopesOf(t), p, sout, spending, sapplied, su, snext);
      u_rows = su;
      previous_u_rows = lag ? sprevious_u : sapplied;
    }
    if (perturbation_) {
      // What the real wheels make of u: du~ = g du (the noise does not depend on w).
      const std::array<double, 2>& g = perturbation_->loop.wheel_speed_gain;
      for (int a = 0; a < 2; ++a) {
        for (int j = 0; j < p; ++j) {
          sreal[a][j] = g[a] * u_rows[a][j];
          sreal_previous[a][j] = g[a] * previous_u_rows[a][j];
        }
      }
      u_rows = sreal;
      previous_u_rows = sreal_previous;
    }
    if (!out.residual_jacobian.empty()) {
      for (int a = 0; a < 2; ++a) {
        if (effort_row >= 0) {
          double* row =
              out.residual_jacobian.data() + static_cast<std::size_t>(effort_row + 2 * k + a) * p;
          for (int j = 0; j < p; ++j) row[j] = effort_factor * u_rows[a][j];
        }
        if (rate_row >= 0) {
          double* row =
              out.residual_jacobian.data() + static_cast<std::size_t>(rate_row + 2 * k + a) * p;
          for (int j = 0; j < p; ++j) row[j] = rate_factor * (u_rows[a][j] - previous_u_rows[a][j]);
        }
      }
    }
    // The robot: d(V, Omega) = (d(VR + VL) / 2, d(VR - VL) / L); then the integrator:
    // dq[k+1]/dw.
    for (int j = 0; j < p; ++j) {
      stwist[0][j] = 0.5 * (u_rows[0][j] + u_rows[1][j]);
      stwist[1][j] = (u_rows[0][j] - u_rows[1][j]) * inv_axle;
    }
    integrator_->Tangent(PointOf(t, k), t + kLoopFixed + controller_tape_, p, sq, stwist[0],
                         stwist[1]);
    // Step k+1's previous error and wheel speeds are this step's.
    std::swap(sprev[0], sem[0]);
    std::swap(sprev[1], sem[1]);
    std::swap(sprev[2], sem[2]);
    std::swap(swheel[0], sout[0]);
    std::swap(swheel[1], sout[1]);
    if (lag) {
      std::swap(sapplied[0], snext[0]);
      std::swap(sapplied[1], snext[1]);
      std::swap(sprevious_u[0], su[0]);
      std::swap(sprevious_u[1], su[1]);
    } else if (!transparent) {
      std::swap(sapplied[0], su[0]);
      std::swap(sapplied[1], su[1]);
    }
  }
  finite = finite && std::isfinite(sum_sq);
  if (sensitivities && finite) {
    // The sensitivities are linear recurrences: a non-finite entry anywhere stays non-finite
    // in the final pose's rows.
    finite = AllFinite(sq[0], p) && AllFinite(sq[1], p) && AllFinite(sq[2], p) &&
             AllFinite(swheel[0], p) && AllFinite(swheel[1], p) &&
             AllFinite(sapplied[0], p) && AllFinite(sapplied[1], p);
  }
  return finite;
}

}  // namespace kinetune::toolbox

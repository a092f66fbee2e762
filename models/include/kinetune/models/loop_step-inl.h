// The closed loop's step, written once for every execution of the loop (no include guard, on
// purpose: see loop_step.h, which includes it into kinetune::models for plain scalars and
// Jets, and models/src/batch_rollout.cc, which includes it once per SIMD instruction set into
// that target's namespace, where Highway's vectors have their operators, lane_ops-inl.h).
// Everything here is written with +, -, *, /, comparisons, && and || on one scalar type V
// (double, ceres::Jet, a Highway vector of lanes), so each execution computes the same
// operations in the same order, and a lane gets the single rollout's bits. A choice by value
// is `(Select)(condition, a, b)`: `condition ? a : b` on scalars (a Jet keeps the derivative of
// the branch taken), IfThenElse on lanes; && and || on lanes' masks evaluate both sides, which
// the expressions here allow (no side effects, nothing read out of bounds). A step's constant
// of the case (an actuator limit, the time step) is a number N: a double in the scalar
// executions, a vector of each lane's own in the batch; a flag F likewise a bool or a mask.
// What differs by the representation of a number is passed in: the angle wrap (`wrap`), cos
// and sin (computed by the caller, whose libm-exact lane version is its own), sinc. The calls
// between these functions are written `(Name)(...)`, which turns off argument-dependent lookup:
// in a target's namespace it would also find kinetune::models' copy (Pose lives there),
// compiled without the target's vectors.

/// The errors of step k seen from a pose (eq. 21-22): to the reference sample chased and, when
/// the controller reads it, to the sample PreviewSteps() ahead, each as a global error
/// (r - pose, heading wrapped) and in the pose's frame. Seen from the pose the controller knows
/// (the measured one on a noisy robot), `robot` and `ahead_robot` are its error inputs.
template <typename V>
struct SeenErrors {
  Pose<V> global;        ///< e = r - pose, heading wrapped
  Pose<V> robot;         ///< Rot(theta) e: em[k] (ex, ey, eth)
  Pose<V> ahead_global;  ///< r_ahead - pose (zero when the sample ahead is not read)
  Pose<V> ahead_robot;   ///< Rot(theta) (r_ahead - pose): ex_ahead, ey_ahead, eth_ahead
};

/// The global error to `reference` seen from `pose`, and the same in the pose's frame
/// (cos_theta, sin_theta of its heading): GlobalError and ToRobotFrame (tracking_error.h).
template <typename V, typename R, typename Wrap>
inline void ErrorsFrom(const Pose<V>& pose, const V& cos_theta, const V& sin_theta,
                       const Pose<R>& reference, const Wrap& wrap, Pose<V>* global,
                       Pose<V>* robot) {
  global->x = reference.x - pose.x;
  global->y = reference.y - pose.y;
  global->theta = wrap(reference.theta - pose.theta);
  robot->x = cos_theta * global->x + sin_theta * global->y;
  robot->y = cos_theta * global->y - sin_theta * global->x;
  robot->theta = global->theta;
}

/// SeenErrors of `pose` (heading cos, sin) to `chased`, and to `*ahead` unless it is null.
template <typename V, typename R, typename Wrap>
inline SeenErrors<V> SeeFrom(const Pose<V>& pose, const V& cos_theta, const V& sin_theta,
                             const Pose<R>& chased, const Pose<R>* ahead, const Wrap& wrap) {
  SeenErrors<V> seen;
  (ErrorsFrom)(pose, cos_theta, sin_theta, chased, wrap, &seen.global, &seen.robot);
  if (ahead != nullptr) {
    (ErrorsFrom)(pose, cos_theta, sin_theta, *ahead, wrap, &seen.ahead_global, &seen.ahead_robot);
  }
  return seen;
}

/// The controller's signals of step k in ControllerSignal's order, from what the loop keeps:
/// em[k], em[k-1], the wheel speeds commanded at k-1, the error ahead, the reference's twists.
/// The one list a controller's inputs are picked from, in every execution.
template <typename V, typename R>
inline std::array<V, kNumControllerSignals> SignalArray(const Pose<V>& error,
                                                        const Pose<V>& previous_error,
                                                        const WheelSpeeds<V>& previous_wheels,
                                                        const Pose<V>& error_ahead,
                                                        const Twist<R>& reference,
                                                        const Twist<R>& reference_ahead) {
  static_assert(kNumControllerSignals == 15, "a new signal belongs in this list");
  return {error.x,
          error.y,
          error.theta,
          previous_error.x,
          previous_error.y,
          previous_error.theta,
          previous_wheels.right,
          previous_wheels.left,
          error_ahead.x,
          error_ahead.y,
          error_ahead.theta,
          static_cast<V>(reference.v),
          static_cast<V>(reference.omega),
          static_cast<V>(reference_ahead.v),
          static_cast<V>(reference_ahead.omega)};
}

// ---- After the controller: output stage, actuators, real wheels, twist, integrator ----

/// The two wheels' flags of a stage (whether each was clamped).
template <typename F>
struct WheelFlags {
  F right;
  F left;
};

/// Whether v lies strictly outside the symmetric limit |v| <= limit (a limit of 0: none).
template <typename V, typename N>
inline auto OutsideLimit(const V& v, const N& limit) {
  return limit > 0.0 && (v > limit || v < -limit);
}

/// v saturated at the limit where `outside` (OutsideLimit) says so.
template <typename V, typename N, typename F>
inline V ClampTo(const V& v, const N& limit, const F& outside) {
  return (Select)(outside, (Select)(v > limit, V(limit), V(-limit)), v);
}

/// The wheel speeds of an output stage (output_stage.h) and which of them it clamped.
template <typename V, typename F>
struct StagedWheels {
  WheelSpeeds<V> wheels;
  WheelFlags<F> clamped;
};

/// The output stage of the configurable controllers: the two raw outputs as wheel speeds, a
/// twist or a correction to the reference's twist (turned into wheel speeds with the robot's
/// half axle), then each wheel saturated at `limit`.
template <typename V, typename N, typename A, typename R>
inline auto OutputStageOf(ControllerOutput output, const A& half_axle, const N& limit,
                          const Twist<R>& reference, const V& o0, const V& o1) {
  WheelSpeeds<V> wheels{o0, o1};
  if (output != ControllerOutput::kWheelSpeeds) {
    const bool feedforward = output == ControllerOutput::kFeedforwardTwist;
    const V speed = feedforward ? V(reference.v + o0) : o0;
    const V turn_rate = feedforward ? V(reference.omega + o1) : o1;
    const V half_turn = turn_rate * half_axle;
    wheels = {speed + half_turn, speed - half_turn};
  }
  const auto right = (OutsideLimit)(wheels.right, limit);
  const auto left = (OutsideLimit)(wheels.left, limit);
  using Flag = std::remove_cv_t<decltype(right)>;
  return StagedWheels<V, Flag>{
      {(ClampTo)(wheels.right, limit, right), (ClampTo)(wheels.left, limit, left)},
      {right, left}};
}

/// The actuators' constants (actuator.h) as an execution holds them.
template <typename N, typename F>
struct ActuatorTerms {
  N max_speed;  ///< 0: no limit
  N max_step;   ///< max_wheel_acceleration_mps2 * dt; 0: no limit
  F delayed;    ///< one-step actuation delay
  F lagged;     ///< the servo lags (ServoLagFactors below)
  N lag_mean;
  N lag_last;
};

/// One wheel through the actuators: u[k], its speed w[k+1] at the period's end, which clamps
/// acted.
template <typename V, typename F>
struct ActuatedWheel {
  V u;
  V next;
  F speed_clamped;
  F rate_clamped;
};

/// actuator.h's step for one wheel: the command (or the pending one), its speed clamp, its
/// acceleration clamp about the wheel's speed `applied` = w[k], its servo lag.
template <typename V, typename N, typename F>
inline auto ActuateWheel(const V& command, const V& pending, const V& applied,
                         const ActuatorTerms<N, F>& p) {
  V target = (Select)(p.delayed, pending, command);
  const auto speed_clamped = (OutsideLimit)(target, p.max_speed);
  target = (ClampTo)(target, p.max_speed, speed_clamped);
  const V high = applied + p.max_step;
  const V low = applied - p.max_step;
  const auto rate_clamped = p.max_step > 0.0 && (target > high || target < low);
  target = (Select)(rate_clamped, (Select)(target > high, high, low), target);
  // The lag: the period's mean speed moves the robot, its last is the next period's start.
  const V gap = applied - target;
  using Flag = std::remove_cv_t<decltype(speed_clamped)>;
  return ActuatedWheel<V, Flag>{(Select)(p.lagged, V(target + gap * p.lag_mean), target),
                                (Select)(p.lagged, V(target + gap * p.lag_last), target),
                                speed_clamped, rate_clamped};
}

/// u~ = g u + n per wheel (perturbation.h): what the real wheels make of the actuators' u;
/// the noise is added where `noisy` holds.
template <typename V, typename N, typename F, typename Z>
inline WheelSpeeds<V> RealWheelsOf(const WheelSpeeds<V>& u, const N& gain_right,
                                   const N& gain_left, const F& noisy, const Z& noise_right,
                                   const Z& noise_left) {
  const V right = u.right * gain_right;
  const V left = u.left * gain_left;
  return {(Select)(noisy, V(right + noise_right), right),
          (Select)(noisy, V(left + noise_left), left)};
}

/// The robot's twist from its wheel speeds (diff_drive.h): V = (VR + VL) / 2, Omega =
/// (VR - VL) / L.
template <typename V, typename A>
inline Twist<V> TwistOf(const WheelSpeeds<V>& wheels, const A& axle_length) {
  return {(wheels.right + wheels.left) * 0.5, (wheels.right - wheels.left) / axle_length};
}

/// The Euler step (euler_integrator.h) from q with the heading's cos and sin.
template <typename V, typename D>
inline Pose<V> EulerStepOf(const Pose<V>& q, const V& cos_theta, const V& sin_theta,
                           const Twist<V>& u, const D& dt) {
  const V step = u.v * dt;
  return {q.x + step * cos_theta, q.y + step * sin_theta, q.theta + u.omega * dt};
}

/// The exact arc's step (exact_zoh_integrator.h) and what it computed on the way.
template <typename V>
struct ArcStep {
  V half_turn;  ///< a = Omega dt / 2
  V half_cos;
  V half_sin;
  V sinc;
  V chord;
  V mid_cos;  ///< cos and sin of theta + a
  V mid_sin;
  Pose<V> next;
};

/// The exact arc from q with the heading's cos and sin: `half_trig(a)` computes cos and sin of
/// the half turn a (a HeadingTrig), `sinc(a, sin a)` its sinc. Each value is constructed once
/// (a Jet's default construction would zero its derivatives first).
template <typename V, typename D, typename HalfTrig, typename SincOf>
inline ArcStep<V> ArcStepOf(const Pose<V>& q, const V& cos_theta, const V& sin_theta,
                            const Twist<V>& u, const D& dt, const HalfTrig& half_trig,
                            const SincOf& sinc) {
  const V half_turn = u.omega * (0.5 * dt);
  const auto half = half_trig(half_turn);
  const V sinc_a = sinc(half_turn, half.sin);
  const V chord = u.v * dt * sinc_a;
  const V mid_cos = cos_theta * half.cos - sin_theta * half.sin;
  const V mid_sin = sin_theta * half.cos + cos_theta * half.sin;
  return {half_turn, half.cos, half.sin, sinc_a, chord, mid_cos, mid_sin,
          {q.x + chord * mid_cos, q.y + chord * mid_sin, q.theta + u.omega * dt}};
}

#pragma once
// The robot's wheel actuators, between the controller and the kinematics, with their
// derivatives beside them (a model owns its derivatives). At control step k the controller
// commands c[k]; the motors apply
//   d[k] = c[k]            (no delay)    or    d[k] = c[k-1]   (one-step actuation delay)
//   s[k] = clamp(d[k], -vmax, vmax)                              (wheel-speed limit)
//   s[k] = clamp(s[k], w[k] - amax dt, w[k] + amax dt)           (wheel-acceleration limit)
// per wheel, where w[k] is the wheel's speed at t_k, with c[-1] = w[0] = 0: the robot starts
// at rest, nothing commanded before t = 0. The speed clamp comes first, so s[k] lies between
// w[k] and the clamped command and keeps both limits. s[k] is the wheel-speed servo's target.
//
// An ideal servo makes the target at once: u[k] = s[k] over [t_k, t_k+1), w[k+1] = u[k]. A
// servo with time constant tau (first-order lag, `servo_time_constant_s`) moves the wheel as
// w(t) = s + (w[k] - s) exp(-(t - t_k) / tau), so over the period
//   u[k]   = s[k] + (w[k] - s[k]) m,   m = tau / dt (1 - exp(-dt / tau))   (its mean speed)
//   w[k+1] = s[k] + (w[k] - s[k]) e,   e = exp(-dt / tau)                  (its last speed)
// and the pose is stepped with the mean speeds u[k] (a constant twist over the period: the
// exact arc's assumption; the lag's own curvature within a period is second order in dt).
// The lag is a model of the motors' physics: a physics plant in the loop has its own servo
// and drops this one (ClosedLoop::Run with a plant).
// A limit of 0 means none; with no limit, no lag and no delay u[k] = c[k], bit for bit (the
// paper).
//
// These are the robot's limits, not the controller's: a controller's own
// `wheel_speed_limit_mps` saturates what it commands (output_stage.h), and the controller
// reads its own previous command c[k-1] as "previous wheel speeds", as a controller on the
// robot knows it (the exported code keeps it in its state), not the u[k-1] the motors made.
//
// The actuator's state (the pending command, the wheels' speeds w[k]) is carried by the
// loop. Perturbations of the real robot (a wheel-speed gain from a wheel radius off nominal,
// wheel-speed noise) belong here, as further terms on u[k] with slopes of their own.
//
// Derivatives. The step maps (c[k], pending, w[k]) to u[k] and the next state
// (pending' = c[k] with a delay, w[k+1]); per wheel, locally
//   u[k] = a d[k] + b w[k],   w[k+1] = a' d[k] + b' w[k]
// with the slopes that Forward records (without a lag a' = a, b' = b: w[k+1] = u[k]).
// Conventions at the kinks are the ones automatic differentiation makes: a clamp passes its
// value (slope 1) while inside its limits, ends included, and is its limit strictly outside;
// the acceleration clamp's limits move with w[k], so there the target's slope on w[k] is 1.

#include <cmath>
#include <sstream>
#include <string>

#include "kinetune/models/loop_step.h"
#include "kinetune/models/pose.h"

namespace kinetune::models {

struct ActuatorParams {
  double max_wheel_speed_mps = 0.0;         ///< |u| <= this (m/s); 0: no limit (the paper)
  double max_wheel_acceleration_mps2 = 0.0; ///< |u[k] - u[k-1]| <= this * dt; 0: no limit
  int delay_steps = 0;                      ///< 0, or 1: c[k] is applied over [t_k+1, t_k+2)
  double servo_time_constant_s = 0.0;       ///< first-order lag of the wheel servos; 0: none

  /// True when the actuators apply every command as it is, at once.
  bool IsTransparent() const {
    return max_wheel_speed_mps == 0.0 && max_wheel_acceleration_mps2 == 0.0 &&
           delay_steps == 0 && servo_time_constant_s == 0.0;
  }
  bool HasServoLag() const { return servo_time_constant_s > 0.0; }
  /// The same actuators with an ideal servo: what a physics plant, which has its own, is given.
  ActuatorParams WithoutServoLag() const {
    ActuatorParams p = *this;
    p.servo_time_constant_s = 0.0;
    return p;
  }

  /// Limits finite and >= 0, delay 0 or 1; otherwise names the field (robot.*) in `error`.
  bool IsValid(std::string* error) const {
    const auto reject = [error](const char* field, double value, const char* rule) {
      if (error != nullptr) {
        std::ostringstream os;
        os.precision(17);
        os << "robot." << field << " = " << value << "; must be " << rule;
        *error = os.str();
      }
      return false;
    };
    if (!(max_wheel_speed_mps >= 0) || !std::isfinite(max_wheel_speed_mps)) {
      return reject("max_wheel_speed_mps", max_wheel_speed_mps,
                    "a finite number >= 0 (m/s; 0: no limit)");
    }
    if (!(max_wheel_acceleration_mps2 >= 0) || !std::isfinite(max_wheel_acceleration_mps2)) {
      return reject("max_wheel_acceleration_mps2", max_wheel_acceleration_mps2,
                    "a finite number >= 0 (m/s^2; 0: no limit)");
    }
    if (!(servo_time_constant_s >= 0) || !std::isfinite(servo_time_constant_s)) {
      return reject("servo_time_constant_s", servo_time_constant_s,
                    "a finite number >= 0 (s; 0: an ideal servo)");
    }
    if (delay_steps != 0 && delay_steps != 1) {
      return reject("actuation_delay_steps", delay_steps, "0 or 1 (control steps)");
    }
    return true;
  }
};

/// What the actuators remember between steps; zero at k = 0 (the robot at rest).
template <typename T>
struct ActuatorState {
  WheelSpeeds<T> pending;  ///< c[k-1], applied at k when delay_steps = 1
  WheelSpeeds<T> applied;  ///< w[k], the wheels' speeds at t_k (u[k-1] with an ideal servo)
};

/// The servo lag's two factors over a period dt (see the top of this file).
struct ServoLagFactors {
  double mean = 0.0;  ///< m: u = s + (w - s) m
  double last = 0.0;  ///< e: w' = s + (w - s) e
};
inline ServoLagFactors ServoLagOver(double tau_s, double dt_s) {
  if (!(tau_s > 0)) return {};
  const double x = dt_s / tau_s;
  // expm1: 1 - e to rounding when the servo is slow (tau >> dt) and e near 1.
  return {-std::expm1(-x) / x, std::exp(-x)};
}

/// The local slopes of one step, per wheel (0: right, 1: left):
///   u = drive * d + previous * w,   w' = next_drive * d + next_previous * w.
struct ActuatorSlopes {
  double drive[2] = {1.0, 1.0};
  double previous[2] = {0.0, 0.0};
  double next_drive[2] = {1.0, 1.0};
  double next_previous[2] = {0.0, 0.0};
};

/// u[k] from the command c[k]; `state` goes from step k's to step k+1's. `slopes` (may be
/// null) gets the step's slopes. `lag` is ServoLagOver(p.servo_time_constant_s, dt_s), which a
/// loop computes once rather than an exp and an expm1 every step.
template <typename T>
WheelSpeeds<T> ApplyActuators(const ActuatorParams& p, double dt_s, const ServoLagFactors& lag,
                              const WheelSpeeds<T>& command, ActuatorState<T>* state,
                              ActuatorSlopes* slopes) {
  if (p.IsTransparent()) {
    if (slopes != nullptr) *slopes = ActuatorSlopes{};
    return command;
  }
  // The step's own actuators (loop_step-inl.h), which the SIMD lanes run too.
  const bool lagged = p.HasServoLag();
  const ActuatorTerms<double, bool> terms{p.max_wheel_speed_mps,
                                          p.max_wheel_acceleration_mps2 * dt_s,
                                          p.delay_steps == 1,
                                          lagged,
                                          lag.mean,
                                          lag.last};
  const ActuatedWheel<T, bool> wheel[2] = {
      ActuateWheel(command.right, state->pending.right, state->applied.right, terms),
      ActuateWheel(command.left, state->pending.left, state->applied.left, terms)};
  if (slopes != nullptr) {
    for (int w = 0; w < 2; ++w) {
      double drive = wheel[w].speed_clamped ? 0.0 : 1.0;
      double from_previous = 0.0;
      if (wheel[w].rate_clamped) {
        drive = 0.0;
        from_previous = 1.0;
      }
      double next_drive = drive;
      double next_previous = from_previous;
      if (lagged) {
        next_drive = (1.0 - lag.last) * drive;
        next_previous = (1.0 - lag.last) * from_previous + lag.last;
        drive = (1.0 - lag.mean) * drive;
        from_previous = (1.0 - lag.mean) * from_previous + lag.mean;
      }
      slopes->drive[w] = drive;
      slopes->previous[w] = from_previous;
      slopes->next_drive[w] = next_drive;
      slopes->next_previous[w] = next_previous;
    }
  }
  state->pending = command;
  state->applied = {wheel[0].next, wheel[1].next};
  return {wheel[0].u, wheel[1].u};
}

/// As above, the lag's factors computed here (one step alone: a test, a hand check).
template <typename T>
WheelSpeeds<T> ApplyActuators(const ActuatorParams& p, double dt_s, const WheelSpeeds<T>& command,
                              ActuatorState<T>* state, ActuatorSlopes* slopes) {
  return ApplyActuators(p, dt_s, ServoLagOver(p.servo_time_constant_s, dt_s), command, state,
                        slopes);
}

/// Reverse pass of one step. In: u_bar, the adjoint of u[k] (all of its uses at step k and
/// after; with an ideal servo the next state's w[k+1] = u[k], so its adjoint is included
/// here), next_wheel_bar, that of the next state's w[k+1] apart from u[k]'s (zero with an
/// ideal servo), and pending_next_bar, that of the next state's pending command. Out: the
/// adjoints of c[k] and of the step's state (pending, w[k]).
inline void ActuatorReverse(const ActuatorParams& p, const ActuatorSlopes& slopes,
                            const WheelSpeeds<double>& u_bar,
                            const WheelSpeeds<double>& pending_next_bar,
                            WheelSpeeds<double>* command_bar, ActuatorState<double>* state_bar,
                            const WheelSpeeds<double>& next_wheel_bar = {0.0, 0.0}) {
  WheelSpeeds<double> drive_bar{slopes.drive[0] * u_bar.right, slopes.drive[1] * u_bar.left};
  state_bar->applied = {slopes.previous[0] * u_bar.right, slopes.previous[1] * u_bar.left};
  if (p.HasServoLag()) {
    drive_bar.right += slopes.next_drive[0] * next_wheel_bar.right;
    drive_bar.left += slopes.next_drive[1] * next_wheel_bar.left;
    state_bar->applied.right += slopes.next_previous[0] * next_wheel_bar.right;
    state_bar->applied.left += slopes.next_previous[1] * next_wheel_bar.left;
  }
  if (p.delay_steps == 1) {
    state_bar->pending = drive_bar;
    *command_bar = pending_next_bar;
  } else {
    state_bar->pending = {0.0, 0.0};
    *command_bar = drive_bar;
  }
}

/// Tangent of one step over n parameters. command_rows: dc[k]/dw; applied_rows: dw[k]/dw;
/// u_rows: du[k]/dw (written). pending_rows: in, the pending command's rows at step k; out, at
/// step k+1. With an ideal servo the next state's applied rows are u_rows: the caller keeps
/// them (a swap of row pointers, as the loop does with its other state, spares a copy); with a
/// lag they are written to next_rows (which must then not be null).
inline void ActuatorTangent(const ActuatorParams& p, const ActuatorSlopes& slopes, int n,
                            const double* const* command_rows, double* const* pending_rows,
                            const double* const* applied_rows, double* const* u_rows,
                            double* const* next_rows = nullptr) {
  for (int w = 0; w < 2; ++w) {
    const double* drive = p.delay_steps == 1 ? pending_rows[w] : command_rows[w];
    const double a = slopes.drive[w];
    const double b = slopes.previous[w];
    for (int j = 0; j < n; ++j) u_rows[w][j] = a * drive[j] + b * applied_rows[w][j];
    if (p.HasServoLag()) {
      const double a_next = slopes.next_drive[w];
      const double b_next = slopes.next_previous[w];
      for (int j = 0; j < n; ++j) {
        next_rows[w][j] = a_next * drive[j] + b_next * applied_rows[w][j];
      }
    }
    if (p.delay_steps == 1) {
      for (int j = 0; j < n; ++j) pending_rows[w][j] = command_rows[w][j];
    }
  }
}

}  // namespace kinetune::models

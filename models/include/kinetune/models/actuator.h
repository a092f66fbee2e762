#pragma once
// The robot's wheel actuators, between the controller and the kinematics, with their
// derivatives beside them (a model owns its derivatives). At control step k the controller
// commands c[k]; the motors apply
//   d[k] = c[k]            (no delay)    or    d[k] = c[k-1]   (one-step actuation delay)
//   s[k] = clamp(d[k], -vmax, vmax)                              (wheel-speed limit)
//   u[k] = clamp(s[k], u[k-1] - amax dt, u[k-1] + amax dt)       (wheel-acceleration limit)
// per wheel, with c[-1] = u[-1] = 0: the robot starts at rest, nothing commanded before t = 0.
// The speed clamp comes first, so u[k] lies between u[k-1] and s[k] and keeps both limits.
// A limit of 0 means none; with no limit and no delay u[k] = c[k], bit for bit (the paper).
//
// These are the robot's limits, not the controller's: a controller's own
// `wheel_speed_limit_mps` saturates what it commands (output_stage.h), and the controller
// reads its own previous command c[k-1] as "previous wheel speeds", as a controller on the
// robot knows it (the exported code keeps it in its state), not the u[k-1] the motors made.
//
// The actuator's state (the pending command, the last applied speeds) is carried by the
// loop. Perturbations of the real robot (a wheel-speed gain from a wheel radius off nominal,
// wheel-speed noise) belong here, as further terms on u[k] with slopes of their own.
//
// Derivatives. The step maps (c[k], pending, u[k-1]) to u[k] and the next state
// (pending' = c[k] with a delay, u[k]); per wheel, u[k] = a d[k] + b u[k-1] locally with the
// slopes a = du/dd, b = du/du[k-1] that Forward records. Conventions at the kinks are the
// ones automatic differentiation makes: a clamp passes its value (slope 1) while inside its
// limits, ends included, and is its limit strictly outside; the acceleration clamp's limits
// move with u[k-1], so there b = 1.

#include <cmath>
#include <sstream>
#include <string>

#include "kinetune/models/pose.h"

namespace kinetune::models {

struct ActuatorParams {
  double max_wheel_speed_mps = 0.0;         ///< |u| <= this (m/s); 0: no limit (the paper)
  double max_wheel_acceleration_mps2 = 0.0; ///< |u[k] - u[k-1]| <= this * dt; 0: no limit
  int delay_steps = 0;                      ///< 0, or 1: c[k] is applied over [t_k+1, t_k+2)

  /// True when the actuators apply every command as it is, at once.
  bool IsTransparent() const {
    return max_wheel_speed_mps == 0.0 && max_wheel_acceleration_mps2 == 0.0 && delay_steps == 0;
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
  WheelSpeeds<T> applied;  ///< u[k-1]
};

/// The local slopes of one step, per wheel (0: right, 1: left): u = drive * d + previous * u[k-1].
struct ActuatorSlopes {
  double drive[2] = {1.0, 1.0};
  double previous[2] = {0.0, 0.0};
};

/// u[k] from the command c[k]; `state` goes from step k's to step k+1's. `slopes` (may be
/// null) gets the step's slopes.
template <typename T>
WheelSpeeds<T> ApplyActuators(const ActuatorParams& p, double dt_s, const WheelSpeeds<T>& command,
                              ActuatorState<T>* state, ActuatorSlopes* slopes) {
  if (p.IsTransparent()) {
    if (slopes != nullptr) *slopes = ActuatorSlopes{};
    return command;
  }
  WheelSpeeds<T> u = p.delay_steps == 1 ? state->pending : command;
  T* wheel[2] = {&u.right, &u.left};
  const T* previous[2] = {&state->applied.right, &state->applied.left};
  const double vmax = p.max_wheel_speed_mps;
  const double max_step = p.max_wheel_acceleration_mps2 * dt_s;
  for (int w = 0; w < 2; ++w) {
    T& v = *wheel[w];
    double drive = 1.0;
    double from_previous = 0.0;
    if (vmax > 0 && (v > vmax || v < -vmax)) {
      v = T(v > vmax ? vmax : -vmax);
      drive = 0.0;
    }
    if (max_step > 0) {
      const T high = *previous[w] + max_step;
      const T low = *previous[w] - max_step;
      if (v > high || v < low) {
        v = v > high ? high : low;
        drive = 0.0;
        from_previous = 1.0;
      }
    }
    if (slopes != nullptr) {
      slopes->drive[w] = drive;
      slopes->previous[w] = from_previous;
    }
  }
  state->pending = command;
  state->applied = u;
  return u;
}

/// Reverse pass of one step. In: u_bar, the adjoint of u[k] (all of its uses at step k and
/// after, as the state's u[k-1] at k+1 included) and pending_next_bar, that of the next state's
/// pending command. Out: the adjoints of c[k] and of the step's state (pending, u[k-1]).
inline void ActuatorReverse(const ActuatorParams& p, const ActuatorSlopes& slopes,
                            const WheelSpeeds<double>& u_bar,
                            const WheelSpeeds<double>& pending_next_bar,
                            WheelSpeeds<double>* command_bar, ActuatorState<double>* state_bar) {
  const WheelSpeeds<double> drive_bar{slopes.drive[0] * u_bar.right, slopes.drive[1] * u_bar.left};
  state_bar->applied = {slopes.previous[0] * u_bar.right, slopes.previous[1] * u_bar.left};
  if (p.delay_steps == 1) {
    state_bar->pending = drive_bar;
    *command_bar = pending_next_bar;
  } else {
    state_bar->pending = {0.0, 0.0};
    *command_bar = drive_bar;
  }
}

/// Tangent of one step over n parameters. command_rows: dc[k]/dw; applied_rows: du[k-1]/dw;
/// u_rows: du[k]/dw (written). pending_rows: in, the pending command's rows at step k; out, at
/// step k+1. The next state's applied rows are u_rows: the caller keeps them (a swap of row
/// pointers, as the loop does with its other state, spares a copy).
inline void ActuatorTangent(const ActuatorParams& p, const ActuatorSlopes& slopes, int n,
                            const double* const* command_rows, double* const* pending_rows,
                            const double* const* applied_rows, double* const* u_rows) {
  for (int w = 0; w < 2; ++w) {
    const double* drive = p.delay_steps == 1 ? pending_rows[w] : command_rows[w];
    const double a = slopes.drive[w];
    const double b = slopes.previous[w];
    for (int j = 0; j < n; ++j) u_rows[w][j] = a * drive[j] + b * applied_rows[w][j];
    if (p.delay_steps == 1) {
      for (int j = 0; j < n; ++j) pending_rows[w][j] = command_rows[w][j];
    }
  }
}

}  // namespace kinetune::models

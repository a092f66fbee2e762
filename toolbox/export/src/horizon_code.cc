// The receding horizon as exported code (horizon_code.h), in the order of
// models/src/receding_horizon.cc (Evaluate, MinimiseHorizon), models/cholesky_solve.h and
// models/closed_loop.h (RecedingHorizonCommand).

#include "kinetune/toolbox/export/horizon_code.h"

#include <numbers>
#include <string>

#include "kinetune/models/receding_horizon.h"
#include "kinetune/toolbox/io/version.h"

namespace kinetune::toolbox {

namespace {

using models::ControllerSignal;

bool Reads(const ControlLawCode& law, ControllerSignal signal) {
  return law.reads[static_cast<int>(signal)];
}
bool ReadsPreviousWheels(const ControlLawCode& law) {
  return Reads(law, ControllerSignal::kPreviousWheelRight) ||
         Reads(law, ControllerSignal::kPreviousWheelLeft);
}
bool ReadsPreview(const ControlLawCode& law) {
  return Reads(law, ControllerSignal::kReferenceSpeedAhead) ||
         Reads(law, ControllerSignal::kReferenceTurnRateAhead);
}
bool ReadsErrorAhead(const ControlLawCode& law) {
  return Reads(law, ControllerSignal::kErrorAheadX) ||
         Reads(law, ControllerSignal::kErrorAheadY) ||
         Reads(law, ControllerSignal::kErrorAheadTheta);
}

// The types and the interface; @sample_ahead@ adds the preview's twist to a sample.
constexpr const char* kInterface =
    "/* The horizon's capacity and its optimiser's iteration cap, as designed. */\n"
    R"(enum {
  KT_HORIZON_STEPS = @steps@,          /* h: the commands it chooses ahead (at most) */
  KT_HORIZON_VARIABLES = @variables@,     /* 2 h: a right and a left wheel speed per step */
  KT_HORIZON_MAX_ITERATIONS = @max_iterations@ /* Levenberg-Marquardt iterations per start */
};
@servo_define@
/* One reference sample: its pose (m, m, rad) and twist (m/s, rad/s). */
@typedef_sample@struct kt_reference_sample {
  double x, y, theta;
  double v, w;@sample_ahead@
};

/* What the horizon keeps from one step to the next, and its working memory: plain data,
   nothing allocated. One per robot; kt_horizon_reset sets it up. */
@typedef_state@struct kt_horizon_state {
  kt_controller_state controller; /* the controller's own state */
  kt_real vr_applied, vl_applied;  /* the command the previous step applied (m/s) */@servo_state@
  int shifted_steps;               /* steps of the previous solution kept; 0: none */
  kt_real shifted[KT_HORIZON_VARIABLES]; /* the previous solution shifted by one step */
  /* Working memory of one step: the two starts, a trial point, J^T r and J^T J, the
     damped system and its solution, the poses' sensitivities to the commands. */
  kt_real own[KT_HORIZON_VARIABLES], previous[KT_HORIZON_VARIABLES];
  kt_real trial[KT_HORIZON_VARIABLES], jtr[KT_HORIZON_VARIABLES], b[KT_HORIZON_VARIABLES];
  kt_real jtj[KT_HORIZON_VARIABLES][KT_HORIZON_VARIABLES];
  kt_real a[KT_HORIZON_VARIABLES][KT_HORIZON_VARIABLES];
  kt_real sx[KT_HORIZON_VARIABLES], sy[KT_HORIZON_VARIABLES], sth[KT_HORIZON_VARIABLES];
  kt_real dv[KT_HORIZON_VARIABLES], domega[KT_HORIZON_VARIABLES];@servo_slope_state@
  int free_index[KT_HORIZON_VARIABLES];
};

/* What one step did. */
@typedef_result@struct kt_horizon_result {
  int steps;      /* h of this step: min(count, KT_HORIZON_STEPS) */
  int iterations; /* Levenberg-Marquardt iterations, both starts together */
  int solves;     /* damped linear systems solved (an iteration retries with more damping
                     until a step lowers the cost): the step's time is about proportional */
  int fell_back;  /* 1: it applied the controller's own command (clipped to the wheel box) */
};
)";

constexpr const char* kResetComment =
    R"(/* Forgets the earlier steps (the controller's state too): call it before the first step
   and whenever the robot restarts. */
)";

constexpr const char* kStepComment =
    R"(/* One control step of the controller under its receding horizon. (x, y, theta): the
   measured pose; now: the reference sample the controller chases at this step (KT_REFERENCE_
   LEAD_STEPS periods ahead of the pose, as in kt_controller.h); next: the `count` samples after
   it, one period apart (the horizon uses min(count, KT_HORIZON_STEPS) of them; on a path of N
   steps, at step k, count = N - 1 - k: only poses the design's J counts); max_iterations: the
   optimiser's cap per start, at most KT_HORIZON_MAX_ITERATIONS (lower it to bound the time; 0
   applies the better start as it is).@ahead_comment@ Writes the wheel linear speeds (m/s) and,
   in result, what it did. */
)";

// The horizon's helpers: models/tracking_error.h's WrapAngle, receding_horizon.cc's Evaluate and
// MinimiseHorizon, cholesky_solve.h's CholeskySolve.
constexpr const char* kHelpers =
    "/* The horizon's constants: the robot it predicts (eq. 17-19), its wheel box, its weight. "
    "*/\n"
    R"(@constant@ kt_real kt_horizon_axle = @axle@;   /* L (m) */
@constant@ kt_real kt_horizon_dt = @dt@;     /* dt (s) */
@constant@ kt_real kt_horizon_limit = @limit@;  /* |VR|, |VL| <= this (m/s) */
@constant@ kt_real kt_horizon_rate_weight = @rate_weight@; /* of the wheel-rate term */
@constant@ kt_real kt_horizon_terminal_weight = @terminal_weight@; /* W_h, the last pose's */
@lag_constants@

)";
// Then the angle wrap (WrapAngleCode), then these.
constexpr const char* kHelpersAfterWrap =
    R"(
/* A command clipped into the wheel box. */
@helper@kt_real kt_horizon_clip(kt_real u) {
  return u < -kt_horizon_limit ? -kt_horizon_limit : (kt_horizon_limit < u ? kt_horizon_limit : u);
}

/* q_{j+1} from q_j under the command (right, left): the paper's Euler step
   (eq. 17-19).@predict_comment@ */
@helper@void kt_horizon_predict(kt_real *q, kt_real right, kt_real left@servo_param@) {
@servo_move@  const kt_real v = (right + left) * @half@;
  const kt_real omega = (right - left) / kt_horizon_axle;
  const kt_real c = @cos@(q[2]);
  const kt_real sn = @sin@(q[2]);
  const kt_real step = v * kt_horizon_dt;
  q[0] = q[0] + step * c;
  q[1] = q[1] + step * sn;
  q[2] = q[2] + omega * kt_horizon_dt;
}

/* The horizon's cost of the h commands u (VR_0, VL_0, ..., VR_{h-1}, VL_{h-1}) from the pose
     cost = sum_{j=1..h} W_j |next[j-1] - q_j|^2 + w sum_{j=0..h-1} |u_j - u_{j-1}|^2,
   heading wrapped, u_{-1} the command applied last, W_j 1 but W_h the terminal weight. With
   with_jacobian, also the Gauss-Newton terms of its residuals: J^T r (half the gradient) in
   s->jtr and J^T J in s->jtj, from the poses' sensitivities to the commands carried forward
   by the Euler step's tangent. */
@helper@kt_real kt_horizon_cost(kt_horizon_state *s, const kt_reference_sample *next, int h,
                               const kt_real *pose, const kt_real *u, int with_jacobian) {
  const int n = 2 * h;
  const kt_real w = kt_horizon_rate_weight;
  kt_real q[3];
  kt_real last_right = s->vr_applied;
  kt_real last_left = s->vl_applied;
  kt_real cost = @zero@;@servo_declare@
  int j, a, b;
  q[0] = pose[0];
  q[1] = pose[1];
  q[2] = pose[2];
  if (with_jacobian) {
    for (a = 0; a < n; ++a) {
      s->jtr[a] = @zero@;
      s->sx[a] = @zero@;
      s->sy[a] = @zero@;
      s->sth[a] = @zero@;
      s->dv[a] = @zero@;
      s->domega[a] = @zero@;@servo_slope_zero@
      for (b = 0; b < n; ++b) {
        s->jtj[a][b] = @zero@;
      }
    }
  }
  for (j = 0; j < h; ++j) {
    const int r = 2 * j;
    const int l = 2 * j + 1;
    const kt_real right = u[r];
    const kt_real left = u[l];
    const kt_real d_right = right - last_right;
    const kt_real d_left = left - last_left;
    kt_real ex, ey, eth, weight;
    cost += w * (d_right * d_right + d_left * d_left);
    if (with_jacobian && w != @zero@) {
      s->jtr[r] += w * d_right;
      s->jtr[l] += w * d_left;
      s->jtj[r][r] += w;
      s->jtj[l][l] += w;
      if (j > 0) {
        s->jtr[r - 2] -= w * d_right;
        s->jtr[l - 2] -= w * d_left;
        s->jtj[r - 2][r - 2] += w;
        s->jtj[l - 2][l - 2] += w;
        s->jtj[r][r - 2] -= w;
        s->jtj[l][l - 2] -= w;
      }
    }
    last_right = right;
    last_left = left;
@jacobian@
    kt_horizon_predict(q, right, left@servo_arg@);
    ex = @target_x@ - q[0];
    ey = @target_y@ - q[1];
    eth = kt_horizon_wrap(@target_theta@ - q[2]);
    /* W_j: 1 but for the last pose. */
    weight = j == h - 1 ? kt_horizon_terminal_weight : @one@;
    cost += weight * (ex * ex + ey * ey + eth * eth);
    if (with_jacobian) {
      /* e = r - q: its Jacobian is -S; the columns after u_j are still zero. */
      for (a = 0; a <= l; ++a) {
        s->jtr[a] -= weight * (s->sx[a] * ex + s->sy[a] * ey + s->sth[a] * eth);
        for (b = 0; b <= a; ++b) {
          s->jtj[a][b] +=
              weight * (s->sx[a] * s->sx[b] + s->sy[a] * s->sy[b] + s->sth[a] * s->sth[b]);
        }
      }
    }
  }
  if (with_jacobian) {
    /* Only the lower triangle was summed. */
    for (a = 0; a < n; ++a) {
      for (b = a + 1; b < n; ++b) {
        s->jtj[a][b] = s->jtj[b][a];
      }
    }
  }
  return cost;
}

/* s->a x = s->b for the first n rows and columns, in place, by Cholesky a = L L^T (lower
   triangle read, overwritten by L; b by x). 0 when a pivot is not > 0. */
@helper@int kt_horizon_cholesky_solve(kt_horizon_state *s, int n) {
  int i, j, k;
  for (j = 0; j < n; ++j) {
    kt_real d = s->a[j][j];
    for (k = 0; k < j; ++k) {
      d -= s->a[j][k] * s->a[j][k];
    }
    if (!(d > @zero@)) {
      return 0;
    }
    d = @sqrt@(d);
    s->a[j][j] = d;
    for (i = j + 1; i < n; ++i) {
      kt_real sum = s->a[i][j];
      for (k = 0; k < j; ++k) {
        sum -= s->a[i][k] * s->a[j][k];
      }
      s->a[i][j] = sum / d;
    }
  }
  for (i = 0; i < n; ++i) {
    kt_real sum = s->b[i];
    for (k = 0; k < i; ++k) {
      sum -= s->a[i][k] * s->b[k];
    }
    s->b[i] = sum / s->a[i][i];
  }
  for (i = n - 1; i >= 0; --i) {
    kt_real sum = s->b[i];
    for (k = i + 1; k < n; ++k) {
      sum -= s->a[k][i] * s->b[k];
    }
    s->b[i] = sum / s->a[i][i];
  }
  return 1;
}

/* Minimises the cost over the wheel box from u (clipped into it first), in place, with at most
   max_iterations Levenberg-Marquardt steps on the free commands (a command held at a bound by
   a gradient pointing out of the box stays there). Returns the cost of the result, never above
   the clipped start's; adds its iterations and solves to *result and its accepted steps to
   *accepted. */
@helper@kt_real kt_horizon_minimise(kt_horizon_state *s, const kt_reference_sample *next, int h,
                                   const kt_real *pose, int max_iterations, kt_real *u,
                                   kt_horizon_result *result, int *accepted) {
  const int n = 2 * h;
  const kt_real limit = kt_horizon_limit;
  kt_real cost;
  kt_real damping = @damping_start@;
  int iteration, i, j;
  for (i = 0; i < n; ++i) {
    u[i] = kt_horizon_clip(u[i]);
  }
  cost = kt_horizon_cost(s, next, h, pose, u, 1);
  for (iteration = 0; iteration < max_iterations; ++iteration) {
    int num_free = 0;
    int improved = 0;
    kt_real largest = @zero@;
    kt_real decrease = @zero@;
    for (i = 0; i < n; ++i) {
      const kt_real g = s->jtr[i];
      if ((u[i] <= -limit && g > @zero@) || (u[i] >= limit && g < @zero@)) {
        continue;
      }
      s->free_index[num_free++] = i;
      largest = largest < @fabs@(g) ? @fabs@(g) : largest;
    }
    if (num_free == 0 || largest <= @stationary@ * (@one@ < cost ? cost : @one@)) {
      break;
    }
    ++result->iterations;
    while (damping < @damping_end@) {
      kt_real c;
      for (i = 0; i < num_free; ++i) {
        const int fi = s->free_index[i];
        for (j = 0; j < num_free; ++j) {
          s->a[i][j] = s->jtj[fi][s->free_index[j]];
        }
        s->a[i][i] += damping * (s->jtj[fi][fi] + @diagonal_floor@);
        s->b[i] = -s->jtr[fi];
      }
      ++result->solves;
      if (!kt_horizon_cholesky_solve(s, num_free)) {
        damping *= @ten@;
        continue;
      }
      for (i = 0; i < n; ++i) {
        s->trial[i] = u[i];
      }
      for (i = 0; i < num_free; ++i) {
        const int fi = s->free_index[i];
        s->trial[fi] = kt_horizon_clip(u[fi] + s->b[i]);
      }
      c = kt_horizon_cost(s, next, h, pose, s->trial, 0);
      if (c < cost) {
        decrease = cost - c;
        for (i = 0; i < n; ++i) {
          u[i] = s->trial[i];
        }
        cost = kt_horizon_cost(s, next, h, pose, u, 1);
        damping = damping / @three@ < @damping_floor@ ? @damping_floor@ : damping / @three@;
        improved = 1;
        ++*accepted;
        break;
      }
      damping *= @four@;
    }
    if (!improved || decrease <= @small_decrease@ * cost) {
      break;
    }
  }
  return cost;
}
)";

constexpr const char* kReset =
    "@reset_comment@@interface@void kt_horizon_reset(kt_horizon_state *s) {\n"
    R"(  kt_controller_reset(&s->controller);
  s->vr_applied = @zero@;
  s->vl_applied = @zero@;@servo_reset@
  s->shifted_steps = 0;
}
)";

// RecedingHorizonCommand: the controller's command, its own rollout over the horizon on the
// Euler model, both starts minimised, the better one's first command applied.
constexpr const char* kStep =
    "@step_comment@@interface@void kt_horizon_step(kt_horizon_state *s, double x, double y, "
    "double theta,\n"
    "                     const kt_reference_sample *now, const kt_reference_sample *next, "
    "int count,\n"
    R"(                     int max_iterations, double *vr, double *vl, kt_horizon_result *result) {
  kt_controller_state rollout;
  kt_real pose[3], q[3];
  kt_real right, left, own_cost;@step_servo_declare@
  const kt_real *best;
  double ex, ey, eth, vr_own, vl_own;@declare_ahead@
  int h = count < KT_HORIZON_STEPS ? count : KT_HORIZON_STEPS;
  int n, i, j, accepted = 0, ignored = 0;
  if (h < 0) {
    h = 0;
  }
  if (max_iterations > KT_HORIZON_MAX_ITERATIONS) {
    max_iterations = KT_HORIZON_MAX_ITERATIONS;
  }
  if (max_iterations < 0) {
    max_iterations = 0;
  }
  result->steps = h;
  result->iterations = 0;
  result->solves = 0;
  result->fell_back = 1;
  /* The controller's own command: its start and fallback. */
  kt_tracking_error(now->x, now->y, now->theta, x, y, theta, &ex, &ey, &eth);@now_error_ahead@
  kt_controller_step(&s->controller, ex, ey, eth, now->v, now->w@now_ahead@, &vr_own, &vl_own);
  if (h == 0) {
    /* No pose the design's J counts lies ahead: the controller's command as it is@robot_box@. */
    s->vr_applied = @vr_own@;
    s->vl_applied = @vl_own@;
@robot_clip@    *vr = vr_own;
    *vl = vl_own;
    return;
  }
  n = 2 * h;
  pose[0] = @x@;
  pose[1] = @y@;
  pose[2] = @theta@;
  q[0] = pose[0];
  q[1] = pose[1];
  q[2] = pose[2];
  /* The controller's own rollout over the horizon, on a copy of its state, its commands
     clipped into the wheel box. */
  rollout = s->controller;
  right = @vr_own@;
  left = @vl_own@;
  for (j = 0; j < h; ++j) {
    if (j > 0) {
      const kt_reference_sample *r = &next[j - 1];
      double rex, rey, reth, vr_j, vl_j;@declare_r_ahead@
@rollout_wheels@      kt_tracking_error(r->x, r->y, r->theta, q[0], q[1], q[2], &rex, &rey, &reth);
@r_e@      kt_controller_step(&rollout, rex, rey, reth, r->v, r->w@r_ahead@, &vr_j, &vl_j);
      right = @vr_j@;
      left = @vl_j@;
    }
    right = kt_horizon_clip(right);
    left = kt_horizon_clip(left);
    s->own[2 * j] = right;
    s->own[2 * j + 1] = left;
    kt_horizon_predict(q, right, left@servo_arg@);
  }
  /* Both starts minimised; the better one's first command is applied. */
  best = s->own;
  own_cost = kt_horizon_minimise(s, next, h, pose, max_iterations, s->own, result, &accepted);
  result->fell_back = accepted == 0;
  if (s->shifted_steps >= h) {
    kt_real cost;
    for (i = 0; i < n; ++i) {
      s->previous[i] = s->shifted[i];
    }
    cost = kt_horizon_minimise(s, next, h, pose, max_iterations, s->previous, result, &ignored);
    if (cost < own_cost) {
      best = s->previous;
      result->fell_back = 0;
    }
  }
  /* The solution shifted by one step, its last command held, starts the next step. */
  for (i = 0; i + 2 < n; ++i) {
    s->shifted[i] = best[i + 2];
  }
  s->shifted[n - 2] = best[n - 2];
  s->shifted[n - 1] = best[n - 1];
  s->shifted_steps = h;
  s->vr_applied = best[0];
  s->vl_applied = best[1];
@servo_update@@controller_wheels@  *vr = best[0];
  *vl = best[1];
}
)";

constexpr const char* kCppClass =
    R"(/* The controller under its receding horizon, for C++ callers: Step() once every
   kControlPeriodS seconds, Reset() when the robot restarts. Plain data: copyable, nothing
   allocated (its working memory is a member). */
class Horizon {
 public:
  Horizon() { Reset(); }
  /* kt_horizon_reset. */
  void Reset() { kt::kt_horizon_reset(&state_); }
  /* kt_horizon_step. */
  kt_horizon_result Step(double x, double y, double theta, const kt_reference_sample &now,
                         const kt_reference_sample *next, int count, int max_iterations,
                         double *vr, double *vl) {
    kt_horizon_result result;
    kt::kt_horizon_step(&state_, x, y, theta, &now, next, count, max_iterations, vr, vl, &result);
    return result;
  }
  const kt_horizon_state &state() const { return state_; }

 private:
  kt_horizon_state state_;
};
)";

// The Euler step's tangent (EulerDerivatives::Tangent) of the pose's sensitivities to the first
// l + 1 commands, given the step's d(V, Omega)/du in s->dv, s->domega.
constexpr const char* kEulerTangentRows = R"(      for (a = 0; a <= l; ++a) {
        const kt_real dva = s->dv[a];
        const kt_real dth = s->sth[a];
        s->sx[a] += kt_horizon_dt * (c * dva - vs * dth);
        s->sy[a] += kt_horizon_dt * (sn * dva + vc * dth);
        s->sth[a] = dth + kt_horizon_dt * s->domega[a];
      })";

// The Euler step's tangent in the horizon's cost: with an ideal servo u_j moves V and Omega of
// its own step only; behind a lagging servo every earlier command too (receding_horizon.cc).
constexpr const char* kIdealServoJacobian = R"(    if (with_jacobian) {
      /* The Euler step's tangent: u_j moves V and Omega of this step only. */
      const kt_real v = (right + left) * @half@;
      const kt_real c = @cos@(q[2]);
      const kt_real sn = @sin@(q[2]);
      const kt_real vs = v * sn;
      const kt_real vc = v * c;
      s->dv[r] = @half@;
      s->dv[l] = @half@;
      s->domega[r] = @one@ / kt_horizon_axle;
      s->domega[l] = -@one@ / kt_horizon_axle;
@tangent_rows@
      s->dv[r] = @zero@;
      s->dv[l] = @zero@;
      s->domega[r] = @zero@;
      s->domega[l] = @zero@;
    })";

constexpr const char* kLaggedServoJacobian = R"(    if (with_jacobian) {
      /* The Euler step's tangent, moved by the servos' mean speeds: (1 - m) on this step's
         command, m times the servo's slope on the earlier ones, whose own slopes then decay
         by e (d servo_j / d u_i = (1 - e) e^(j-1-i) for i < j, each wheel its own columns). */
      const kt_real moved_right = right + (servo[0] - right) * kt_horizon_lag_mean;
      const kt_real moved_left = left + (servo[1] - left) * kt_horizon_lag_mean;
      const kt_real v = (moved_right + moved_left) * @half@;
      const kt_real c = @cos@(q[2]);
      const kt_real sn = @sin@(q[2]);
      const kt_real vs = v * sn;
      const kt_real vc = v * c;
      const kt_real inverse_axle = @one@ / kt_horizon_axle;
      for (a = 0; a <= l; ++a) {
        const kt_real slope =
            a >= r ? @one@ - kt_horizon_lag_mean : kt_horizon_lag_mean * s->servo_slope[a];
        s->dv[a] = @half@ * slope;
        s->domega[a] = (a % 2 == 0 ? slope : -slope) * inverse_axle;
        s->servo_slope[a] =
            a >= r ? @one@ - kt_horizon_lag_last : kt_horizon_lag_last * s->servo_slope[a];
      }
@tangent_rows@
    })";

// The comment block that opens each file: what it is, where it came from, how to use it.
constexpr const char* kHeaderComment = R"(/*
 * @file@: the receding horizon over the controller of @controller@,
 * designed with kinetune and exported by
 * `kinetune export --language @language@ --precision @real@` (kinetune @version@).
 * @standard@; nothing is allocated, it keeps no state of its own.
 * Regenerate it rather than edit it.
 *
 * Where it came from:
@provenance@ *
 * The horizon (docs/receding-horizon.md): at every control step it minimises over the next
 * h = @steps@ wheel commands u_0..u_{h-1}, each wheel within +-@limit@ m/s,
 *   cost = sum_{j=1..h} W_j |r_j - q_j|^2 + @rate_weight@ sum_{j=0..h-1} |u_j - u_{j-1}|^2
 * (W_j = 1, W_h = @terminal_weight@)
 * (q_j the Euler model's poses, eq. 17-19@lag_header@, heading error wrapped), by a bounded
 * Levenberg-Marquardt (exact Jacobian by forward sensitivities, at most @max_iterations@
 * iterations per start) from two starts: the controller's own commands over the horizon and
 * the previous step's solution shifted. It applies the first command of the better one, so
 * it never predicts a higher cost than the controller's own commands.
 *   arithmetic: @arithmetic@
 *
 * Use, once every @period@ seconds, at step k of a path of N steps:
 *   @ns@kt_reference_sample now, next[@ns@KT_HORIZON_STEPS];
 *     now: the reference sample r[k + lead]; next[j]: r[k + lead + 1 + j]
 *   @step@
 * with @reset@ before the first step, count = min(N - 1 - k,
 * KT_HORIZON_STEPS) samples filled in next, and iterations <= KT_HORIZON_MAX_ITERATIONS (lower
 * it to bound the step's time). vr, vl are the wheels' linear speeds (m/s); result says how
 * many iterations the step took and whether it fell back to the controller's own command.
 */
)";

std::string HeaderComment(const std::string& file_name, const ExportSource& source,
                          const CodeDialect& d) {
  const models::RecedingHorizonParams& rh = source.config.controller.receding_horizon;
  const double limit = source.config.actuators.max_wheel_speed_mps;
  std::string provenance;
  for (const std::string& line : source.Provenance()) {
    provenance += " *   " + CommentSafe(line) + "\n";
  }
  return d.Fill(
      kHeaderComment,
      {{"file", file_name},
       {"controller", d.IsCpp() ? "kt_controller.hpp" : "kt_controller.h"},
       {"language", d.IsCpp() ? "cpp" : "c"},
       {"real", d.RealType()},
       {"version", kinetune::kVersion},
       {"standard", d.IsCpp() ? "C++17, header-only, on <cmath>" : "C99, on <math.h>"},
       {"provenance", provenance},
       {"steps", std::to_string(rh.steps)},
       {"limit", ShortestDecimal(limit > 0 ? limit : 5.0)},
       {"rate_weight", ShortestDecimal(rh.rate_weight)},
       {"terminal_weight", ShortestDecimal(rh.terminal_weight)},
       {"max_iterations", std::to_string(rh.max_iterations)},
       {"lag_header", source.config.actuators.HasServoLag()
                          ? ", moved by the servos' lagged mean speeds,\n * tau = " +
                                ShortestDecimal(source.config.actuators.servo_time_constant_s) +
                                " s"
                          : ""},
       {"arithmetic", d.IsFloat() ? "float"
                                  : "double; operation for operation the toolbox's: compiled "
                                    "without FMA\n *   contraction (-ffp-contract=off), it gives "
                                    "kinetune's wheel speeds bit for bit\n *   (up to the libm's "
                                    "cos and sin)"},
       {"period", d.IsCpp() ? "kt::kControlPeriodS" : "KT_CONTROL_PERIOD_S"},
       {"ns", d.IsCpp() ? "kt::" : ""},
       {"step", d.IsCpp() ? "kt::kt_horizon_result result =\n *       horizon.Step(x, y, theta, "
                            "now, next, count, iterations, &vr, &vl);"
                          : "kt_horizon_step(&state, x, y, theta, &now, next, count, "
                            "iterations, &vr, &vl,\n *                   &result);"},
       {"reset", d.IsCpp() ? "horizon a kt::Horizon, made (or Reset())"
                           : "kt_horizon_reset(&state) called"}});
}

std::string Interface(const ExportSource& source, const ControlLawCode& law, const CodeDialect& d) {
  const models::RecedingHorizonParams& rh = source.config.controller.receding_horizon;
  const bool c = !d.IsCpp();
  const bool lagged = source.config.actuators.HasServoLag();
  return d.Fill(
      kInterface,
      {{"steps", std::to_string(rh.steps)},
       {"variables", std::to_string(2 * rh.steps)},
       {"max_iterations", std::to_string(rh.max_iterations)},
       {"typedef_sample", c ? "typedef struct kt_reference_sample kt_reference_sample;\n" : ""},
       {"typedef_state", c ? "typedef struct kt_horizon_state kt_horizon_state;\n" : ""},
       {"typedef_result", c ? "typedef struct kt_horizon_result kt_horizon_result;\n" : ""},
       {"servo_define",
        lagged ? "\n/* The wheel servos' time constant (s) the horizon predicts (a first-order "
                 "lag): the robot's\n   servos, as the design modelled them. */\n"
                 "#define KT_HORIZON_SERVO_TIME_CONSTANT_S " +
                     ShortestDecimal(source.config.actuators.servo_time_constant_s) + "\n"
               : ""},
       {"servo_state", lagged ? "\n  kt_real vr_servo, vl_servo;      /* the wheels' speeds now, "
                                "as the servos' lag made them */"
                              : ""},
       {"servo_slope_state",
        lagged ? "\n  kt_real servo_slope[KT_HORIZON_VARIABLES]; /* d servo / d u, per wheel */"
               : ""},
       {"sample_ahead",
        std::string(ReadsPreview(law)
                        ? "\n  double v_ahead, w_ahead; /* the twist KT_PREVIEW_STEPS periods "
                          "later */"
                        : "") +
            (ReadsErrorAhead(law) ? "\n  double x_ahead, y_ahead, theta_ahead; /* the pose "
                                    "KT_PREVIEW_STEPS periods later */"
                                  : "")}});
}

std::string StepCommentText(const ControlLawCode& law, const CodeDialect& d) {
  return d.Fill(kStepComment,
                {{"ahead_comment",
                  std::string(ReadsPreview(law)
                                  ? "\n   Each sample's v_ahead, w_ahead: the twist of the "
                                    "sample KT_PREVIEW_STEPS periods after it."
                                  : "") +
                      (ReadsErrorAhead(law) ? "\n   Each sample's x_ahead, y_ahead, theta_ahead: "
                                              "the pose of the sample KT_PREVIEW_STEPS\n   periods "
                                              "after it."
                                            : "")}});
}

std::string Definitions(const ExportSource& source, const ControlLawCode& law,
                        const CodeDialect& d) {
  const CaseConfig& config = source.config;
  const double robot_limit = config.actuators.max_wheel_speed_mps;
  const double limit = robot_limit > 0 ? robot_limit : 5.0;
  const CodeDialect doubles({ExportLanguage::kC, ExportPrecision::kDouble});
  // Behind lagging servos the horizon predicts them (receding_horizon.h), with the loop's
  // factors over a period and its estimate of the wheels' speeds.
  const bool lagged = config.actuators.HasServoLag();
  const models::ServoLagFactors lag =
      models::ServoLagOver(config.actuators.servo_time_constant_s, config.timing.dt_s);
  CodeDialect::Values values = {
      {"axle", d.Real(config.robot.axle_length_m)},
      {"dt", d.Real(config.timing.dt_s)},
      {"limit", d.Real(limit)},
      {"rate_weight", d.Real(config.controller.receding_horizon.rate_weight)},
      {"terminal_weight", d.Real(config.controller.receding_horizon.terminal_weight)},
      {"pi", d.Real(std::numbers::pi)},
      {"two_pi", d.Real(2 * std::numbers::pi)},
      {"zero", d.Real(0.0)},
      {"half", d.Real(0.5)},
      {"one", d.Real(1.0)},
      {"three", d.Real(3.0)},
      {"four", d.Real(4.0)},
      {"ten", d.Real(10.0)},
      {"damping_start", d.Real(1e-3)},
      {"damping_end", d.Real(1e12)},
      {"damping_floor", d.Real(1e-9)},
      {"diagonal_floor", d.Real(1e-9)},
      {"stationary", d.Real(1e-14)},
      {"small_decrease", d.Real(1e-12)},
      {"sqrt", d.Math("sqrt")},
      {"fabs", d.Math("fabs")},
      {"target_x", d.FromDouble("next[j].x")},
      {"target_y", d.FromDouble("next[j].y")},
      {"target_theta", d.FromDouble("next[j].theta")},
      {"reset_comment", kResetComment},
      {"lag_constants",
       lagged ? "/* The servos' first-order lag over a period (tau = " +
                    ShortestDecimal(config.actuators.servo_time_constant_s) +
                    " s): the period's mean speed is u + (w - u) m, its last speed u + (w - u) "
                    "e. */\n@constant@ kt_real kt_horizon_lag_mean = " + d.Real(lag.mean) +
                    "; /* m */\n@constant@ kt_real kt_horizon_lag_last = " + d.Real(lag.last) +
                    "; /* e */\n"
              : ""},
      {"predict_comment", lagged ? "\n   Behind the lagging servos, whose speeds servo[0..1] "
                                   "are moved to the period's end."
                                 : ""},
      {"servo_param", lagged ? ", kt_real *servo" : ""},
      {"servo_arg", lagged ? ", servo" : ""},
      {"servo_move", lagged ? "  const kt_real target_right = right;\n"
                              "  const kt_real target_left = left;\n"
                              "  right = target_right + (servo[0] - target_right) * "
                              "kt_horizon_lag_mean;\n"
                              "  left = target_left + (servo[1] - target_left) * "
                              "kt_horizon_lag_mean;\n"
                              "  servo[0] = target_right + (servo[0] - target_right) * "
                              "kt_horizon_lag_last;\n"
                              "  servo[1] = target_left + (servo[1] - target_left) * "
                              "kt_horizon_lag_last;\n"
                            : ""},
      {"servo_declare", lagged ? "\n  kt_real servo[2] = {s->vr_servo, s->vl_servo};" : ""},
      {"servo_slope_zero", lagged ? "\n      s->servo_slope[a] = @zero@;" : ""},
      {"jacobian", lagged ? kLaggedServoJacobian : kIdealServoJacobian},
      {"tangent_rows", kEulerTangentRows},
      {"step_servo_declare", lagged ? "\n  kt_real servo[2] = {s->vr_servo, s->vl_servo};" : ""},
      {"servo_update",
       lagged ? "  /* The servos' speeds at the next step, moved by the command applied now. */\n"
                "  s->vr_servo = best[0] + (s->vr_servo - best[0]) * kt_horizon_lag_last;\n"
                "  s->vl_servo = best[1] + (s->vl_servo - best[1]) * kt_horizon_lag_last;\n"
              : ""},
      {"servo_reset", lagged ? "\n  s->vr_servo = @zero@;\n  s->vl_servo = @zero@;" : ""},
      {"step_comment", StepCommentText(law, d)},
      {"x", d.FromDouble("x")},
      {"y", d.FromDouble("y")},
      {"theta", d.FromDouble("theta")},
      {"vr_own", d.FromDouble("vr_own")},
      {"vl_own", d.FromDouble("vl_own")},
      {"vr_j", d.FromDouble("vr_j")},
      {"vl_j", d.FromDouble("vl_j")},
      // The robot's limit as its actuators apply it (models/actuator.h): the horizon's commands
      // are inside it already, the controller's own command at h = 0 need not be.
      {"robot_box", robot_limit > 0 ? ",\n       within the robot's wheel-speed limit" : ""},
      {"robot_clip",
       robot_limit > 0
           ? doubles.Fill("    vr_own = vr_own > @l@ ? @l@ : (vr_own < -@l@ ? -@l@ : vr_own);\n"
                          "    vl_own = vl_own > @l@ ? @l@ : (vl_own < -@l@ ? -@l@ : vl_own);\n",
                          {{"l", doubles.Real(robot_limit)}})
           : ""},
      {"now_ahead", std::string(ReadsPreview(law) ? ", now->v_ahead, now->w_ahead" : "") +
                        (ReadsErrorAhead(law) ? ", ex_ahead, ey_ahead, eth_ahead" : "")},
      {"r_ahead", std::string(ReadsPreview(law) ? ", r->v_ahead, r->w_ahead" : "") +
                      (ReadsErrorAhead(law) ? ", rex_ahead, rey_ahead, reth_ahead" : "")},
      // The error to the sample ahead, seen from the same pose as the error (loop_step.h);
      // r_e: the rollout's.
      {"declare_ahead", ReadsErrorAhead(law) ? "\n  double ex_ahead, ey_ahead, eth_ahead;" : ""},
      {"declare_r_ahead",
       ReadsErrorAhead(law) ? "\n      double rex_ahead, rey_ahead, reth_ahead;" : ""},
      {"now_error_ahead", ReadsErrorAhead(law)
                              ? "\n  kt_tracking_error(now->x_ahead, now->y_ahead, "
                                "now->theta_ahead, x, y, theta, &ex_ahead,\n"
                                "                    &ey_ahead, &eth_ahead);"
                              : ""},
      {"r_e", ReadsErrorAhead(law)
                  ? "      kt_tracking_error(r->x_ahead, r->y_ahead, r->theta_ahead, q[0], q[1], "
                    "q[2],\n                        &rex_ahead, &rey_ahead, &reth_ahead);\n"
                  : ""},
      // The controller's previous wheel speeds: in its rollout the clipped command before,
      // after the step the command applied (closed_loop.h: previous_wheels = command).
      {"rollout_wheels", ReadsPreviousWheels(law)
                             ? "      rollout.vr_prev = right;\n      rollout.vl_prev = left;\n"
                             : ""},
      {"controller_wheels",
       ReadsPreviousWheels(law)
           ? "  s->controller.vr_prev = best[0];\n  s->controller.vl_prev = best[1];\n"
           : ""}};
  // The lag's pieces are templates themselves: filled first, then set in the code.
  for (auto& [key, text] : values) {
    if (key == "lag_constants" || key == "servo_slope_zero" || key == "jacobian" ||
        key == "servo_reset") {
      text = d.Fill(text, values);
    }
  }
  return d.Fill(kHelpers + WrapAngleCode("kt_horizon_wrap") + kHelpersAfterWrap, values) + "\n" +
         d.Fill(kReset, values) + "\n" + d.Fill(kStep, values);
}

std::string Declarations(const ControlLawCode& law, const CodeDialect& d) {
  return std::string(kResetComment) + "void kt_horizon_reset(kt_horizon_state *s);\n\n" +
         StepCommentText(law, d) +
         "void kt_horizon_step(kt_horizon_state *s, double x, double y, double theta,\n"
         "                     const kt_reference_sample *now, const kt_reference_sample *next, "
         "int count,\n"
         "                     int max_iterations, double *vr, double *vl, kt_horizon_result "
         "*result);\n";
}

}  // namespace

std::vector<ExportedFile> HorizonFiles(const ExportSource& source, const ControlLawCode& law,
                                       const CodeDialect& d) {
  if (d.IsCpp()) {
    const std::string header =
        HeaderComment("kt_horizon.hpp", source, d) +
        "#ifndef KT_HORIZON_HPP\n#define KT_HORIZON_HPP\n\n#include <cmath>\n\n"
        "#include \"kt_controller.hpp\"\n\nnamespace kt {\n\n" +
        Interface(source, law, d) + "\n" + Definitions(source, law, d) + "\n" + kCppClass +
        "\n}  // namespace kt\n\n#endif  // KT_HORIZON_HPP\n";
    return {{"kt_horizon.hpp", header}};
  }
  const std::string header =
      HeaderComment("kt_horizon.h", source, d) +
      "#ifndef KT_HORIZON_H\n#define KT_HORIZON_H\n\n#include \"kt_controller.h\"\n\n"
      "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n" +
      Interface(source, law, d) + "\n" + Declarations(law, d) +
      "\n#ifdef __cplusplus\n}\n#endif\n\n#endif /* KT_HORIZON_H */\n";
  const std::string code =
      "/* kt_horizon.c: the receding horizon declared in kt_horizon.h, whose comment says where "
      "it came\n   from. Exported by kinetune " +
      std::string(kinetune::kVersion) +
      "; regenerate it rather than edit it. */\n\n"
      "#include \"kt_horizon.h\"\n\n#include <math.h>\n\n" +
      Definitions(source, law, d);
  return {{"kt_horizon.h", header}, {"kt_horizon.c", code}};
}

}  // namespace kinetune::toolbox

/* The paper's closed loop around an exported controller under its receding horizon, without
 * kinetune (tests/export).
 *
 *   horizon_driver SIMULATION.csv J WHEEL_TOLERANCE J_TOLERANCE [ITERATIONS]
 *
 * SIMULATION.csv is what `kinetune simulate` wrote for the same controller (Euler integrator),
 * J what `kinetune evaluate` printed for it. From the simulation's initial pose, along its
 * reference poses and twists, the robot is driven by the exported kt_horizon_step (which runs
 * kt_controller_step under the horizon) and moved by the paper's forward-Euler model
 * (eq. 17-19) integrated here. At step k of N the horizon is given the reference samples of
 * rows k+1 .. k+min(N-1-k, KT_HORIZON_STEPS). This loop computes its own J (eq. 38,
 * J = 1/(2N) sum_k |r[k+lead] - q[k]|^2, heading wrapped) and compares it with J, and compares
 * the wheel speeds with the simulation's at every step. Prints both largest relative
 * deviations and the iterations the horizon took; exits 1 when a deviation exceeds its
 * tolerance ("inf": only measured) or is NaN, or a step took more than 2 ITERATIONS (two
 * starts), 2 on bad input. ITERATIONS, the optimiser's cap per start given to every step at run
 * time, is KT_HORIZON_MAX_ITERATIONS when absent: with a lower one the loop must be the
 * toolbox's with that max_iterations.
 *
 * One source for both exports: compiled as C99 with kt_controller.c and kt_horizon.c, or as
 * C++17 (-x c++) with kt_horizon.hpp and its class kt::Horizon. A controller that previews the
 * reference is driven with -DPREVIEW_STEPS=<its KT_PREVIEW_STEPS>, and -DTWIST_AHEAD and/or
 * -DERROR_AHEAD when it reads the twist or the pose of the sample that many rows later.
 * A horizon that predicts lagging servos (its header defines KT_HORIZON_SERVO_TIME_CONSTANT_S)
 * drives a robot whose servos lag so (models/actuator.h): the Euler step moves by the period's
 * mean wheel speeds, which are also what the simulation's wheel columns hold. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef __cplusplus
#include "kt_horizon.hpp"
#define AXLE_LENGTH_M kt::kAxleLengthM
#define CONTROL_PERIOD_S kt::kControlPeriodS
#define HORIZON_STEPS kt::KT_HORIZON_STEPS
#define MAX_ITERATIONS kt::KT_HORIZON_MAX_ITERATIONS
typedef kt::kt_reference_sample Sample;
typedef kt::kt_horizon_result Result;
static kt::Horizon horizon;
static void Reset(void) { horizon.Reset(); }
static void Step(double x, double y, double theta, const Sample *now, const Sample *next,
                 int count, int cap, double *vr, double *vl, Result *result) {
  *result = horizon.Step(x, y, theta, *now, next, count, cap, vr, vl);
}
#else
#include "kt_horizon.h"
#define AXLE_LENGTH_M KT_AXLE_LENGTH_M
#define CONTROL_PERIOD_S KT_CONTROL_PERIOD_S
#define HORIZON_STEPS KT_HORIZON_STEPS
#define MAX_ITERATIONS KT_HORIZON_MAX_ITERATIONS
typedef kt_reference_sample Sample;
typedef kt_horizon_result Result;
static kt_horizon_state state;
static void Reset(void) { kt_horizon_reset(&state); }
static void Step(double x, double y, double theta, const Sample *now, const Sample *next,
                 int count, int cap, double *vr, double *vl, Result *result) {
  kt_horizon_step(&state, x, y, theta, now, next, count, cap, vr, vl, result);
}
#endif

/* The columns of `kinetune simulate` (toolbox::ToCsv) this driver reads. */
enum {
  kX = 2, kY, kTheta, kXRef, kYRef, kThetaRef,
  kVR = 14, kVL,
  kVRef = 20, kWRef,
  kColumns = 22,
  kMaxSteps = 1 << 16
};

static double reference[kMaxSteps][5]; /* x_ref, y_ref, theta_ref, v_ref, w_ref */
static double simulated[kMaxSteps][2]; /* VR, VL */
static int steps = 0;

/* Splits one CSV line into `fields` numbers; returns how many were numbers. */
static int ParseLine(char *line, double *fields) {
  int n = 0;
  char *p = line;
  while (n < kColumns) {
    char *end;
    fields[n] = strtod(p, &end);
    if (end == p) break;
    ++n;
    if (*end != ',') break;
    p = end + 1;
  }
  return n;
}

static double Relative(double mine, double theirs) {
  const double diff = fabs(mine - theirs);
  return diff == 0.0 ? 0.0 : diff / fabs(theirs);
}

/* An angle wrapped to (-pi, pi] as models/tracking_error.h's WrapAngle does. */
static double Wrap(double angle) {
  const double pi = 3.141592653589793;
  const double two_pi = 6.283185307179586;
  double wrapped;
  if ((angle > -pi && angle <= pi) || !isfinite(angle)) return angle;
  wrapped = angle - two_pi * ceil((angle - pi) / two_pi);
  if (wrapped > pi) wrapped -= two_pi;
  if (wrapped <= -pi) wrapped += two_pi;
  return wrapped;
}

/* The reference sample of row `row`. */
static Sample SampleOf(int row) {
  Sample s;
  s.x = reference[row][0];
  s.y = reference[row][1];
  s.theta = reference[row][2];
  s.v = reference[row][3];
  s.w = reference[row][4];
#ifdef PREVIEW_STEPS
  {
    const int ahead = row + PREVIEW_STEPS < steps ? row + PREVIEW_STEPS : steps - 1;
#ifdef TWIST_AHEAD
    s.v_ahead = reference[ahead][3];
    s.w_ahead = reference[ahead][4];
#endif
#ifdef ERROR_AHEAD
    s.x_ahead = reference[ahead][0];
    s.y_ahead = reference[ahead][1];
    s.theta_ahead = reference[ahead][2];
#endif
  }
#endif
  return s;
}

int main(int argc, char **argv) {
  FILE *csv;
  char line[4096];
  double fields[kColumns];
  double x = 0, y = 0, theta = 0, sum_sq = 0, j_mine, j_relative;
  double servo_right = 0, servo_left = 0; /* the wheels' speeds at t_k: the robot starts at rest */
  double worst_relative = 0;
  int worst_step = 0, iterations = 0, most_iterations = 0, fell_back = 0, k, j;
  int cap = MAX_ITERATIONS;
  Sample next[HORIZON_STEPS];
  if (argc != 5 && argc != 6) {
    fprintf(stderr, "usage: %s SIMULATION.csv J WHEEL_TOLERANCE J_TOLERANCE [ITERATIONS]\n",
            argv[0]);
    return 2;
  }
  if (argc == 6) cap = atoi(argv[5]);
  csv = fopen(argv[1], "r");
  if (csv == NULL || fgets(line, sizeof line, csv) == NULL ||
      strncmp(line, "k,t_s,x_m,y_m,theta_rad,xr_m", 28) != 0 || strstr(line, "vref_mps") == NULL) {
    fprintf(stderr, "%s: not a kinetune simulate CSV with the reference twist\n", argv[1]);
    return 2;
  }
  while (fgets(line, sizeof line, csv) != NULL && steps < kMaxSteps) {
    if (ParseLine(line, fields) != kColumns) break; /* the final pose has no controls */
    if (steps == 0) {
      x = fields[kX];
      y = fields[kY];
      theta = fields[kTheta];
    }
    reference[steps][0] = fields[kXRef];
    reference[steps][1] = fields[kYRef];
    reference[steps][2] = fields[kThetaRef];
    reference[steps][3] = fields[kVRef];
    reference[steps][4] = fields[kWRef];
    simulated[steps][0] = fields[kVR];
    simulated[steps][1] = fields[kVL];
    ++steps;
  }
  fclose(csv);
  if (steps == 0) {
    fprintf(stderr, "%s: no steps\n", argv[1]);
    return 2;
  }

  Reset();
  for (k = 0; k < steps; ++k) {
    const double *r = reference[k];
    const Sample now = SampleOf(k);
    const int count = steps - 1 - k < HORIZON_STEPS ? steps - 1 - k : HORIZON_STEPS;
    double vr, vl, v, omega, advance, c, s, ex, ey, eth;
    Result result;
    int w;
    /* eq. 38's error of this step: the global one, heading wrapped. */
    ex = r[0] - x;
    ey = r[1] - y;
    eth = Wrap(r[2] - theta);
    sum_sq += ex * ex + ey * ey + eth * eth;
    for (j = 0; j < count; ++j) next[j] = SampleOf(k + 1 + j);
    Step(x, y, theta, &now, next, count, cap, &vr, &vl, &result);
    iterations += result.iterations;
    if (result.iterations > most_iterations) most_iterations = result.iterations;
    fell_back += result.fell_back;
#ifdef KT_HORIZON_SERVO_TIME_CONSTANT_S
    {
      /* The servos: u = s + (w - s) m over the period, w' = s + (w - s) e at its end. The
         factors from the C library at run time, as the toolbox's: volatile, so that the
         compiler does not fold them into constants rounded otherwise. */
      volatile double tau = KT_HORIZON_SERVO_TIME_CONSTANT_S;
      const double ratio = CONTROL_PERIOD_S / tau;
      const double mean = -expm1(-ratio) / ratio, last = exp(-ratio);
      const double target_right = vr, target_left = vl;
      vr = target_right + (servo_right - target_right) * mean;
      vl = target_left + (servo_left - target_left) * mean;
      servo_right = target_right + (servo_right - target_right) * last;
      servo_left = target_left + (servo_left - target_left) * last;
    }
#else
    (void)servo_right;
    (void)servo_left;
#endif
    for (w = 0; w < 2; ++w) {
      const double relative = Relative(w == 0 ? vr : vl, simulated[k][w]);
      if (!(relative <= worst_relative)) {
        worst_relative = relative;
        worst_step = k;
      }
    }
    /* The robot (diff_drive.h, euler_integrator.h): twist from the wheels, one Euler step. */
    v = (vr + vl) * 0.5;
    omega = (vr - vl) / AXLE_LENGTH_M;
    advance = v * CONTROL_PERIOD_S;
    c = cos(theta);
    s = sin(theta);
    x = x + advance * c;
    y = y + advance * s;
    theta = theta + omega * CONTROL_PERIOD_S;
  }
  j_mine = sum_sq * (0.5 / steps);
  j_relative = Relative(j_mine, atof(argv[2]));
  printf("%d steps: wheel speeds' largest relative deviation %.3e (step %d); J %.17g, "
         "relative deviation %.3e; %d iterations (at most %d in a step, cap %d per start), "
         "%d fallbacks\n",
         steps, worst_relative, worst_step, j_mine, j_relative, iterations, most_iterations, cap,
         fell_back);
  if (most_iterations > 2 * cap) {
    fprintf(stderr, "a step took %d iterations; the cap is %d per start\n", most_iterations, cap);
    return 1;
  }
  if (!(worst_relative <= atof(argv[3]))) {
    fprintf(stderr, "wheel speeds: deviation %.3e above the tolerance %s\n", worst_relative,
            argv[3]);
    return 1;
  }
  if (!(j_relative <= atof(argv[4]))) {
    fprintf(stderr, "J: deviation %.3e above the tolerance %s\n", j_relative, argv[4]);
    return 1;
  }
  return 0;
}

/* The paper's closed loop around an exported controller, without kinetune (tests/export).
 *
 *   closed_loop_driver SIMULATION.csv TOLERANCE
 *
 * SIMULATION.csv is what `kinetune simulate` wrote for the same controller (Euler integrator).
 * From its initial pose, along its reference poses and twists, the robot is driven by the
 * exported kt_tracking_error and kt_controller_step and moved by the paper's forward-Euler
 * model (eq. 17-19) integrated here; at every step the wheel speeds are compared with the
 * simulation's. Prints the largest relative deviation |mine - simulated| / |simulated| (and
 * the largest absolute one); exits 1 when the relative one exceeds TOLERANCE ("inf": only
 * measured) or is NaN, 2 on bad input.
 *
 * One source for both exports: compiled as C99 with kt_controller.h and kt_controller.c, or as
 * C++17 (-x c++) with kt_controller.hpp and its class kt::Controller. A controller that
 * previews the reference is driven with -DPREVIEW_STEPS=<its KT_PREVIEW_STEPS>, and
 * -DTWIST_AHEAD when it reads the twist PREVIEW_STEPS rows later (v_ref_ahead, w_ref_ahead),
 * -DERROR_AHEAD when it reads the tracking error to that row's pose (ex_ahead, ey_ahead,
 * eth_ahead); the last row's near the end (the simulation's reference has exactly one sample
 * per row, lead included). */

#ifdef TWIST_AHEAD
#define TWIST_ARGUMENTS , v_ahead, w_ahead
#define TWIST_PARAMETERS , double v_ahead, double w_ahead
#else
#define TWIST_ARGUMENTS
#define TWIST_PARAMETERS
#endif
#ifdef ERROR_AHEAD
#define ERROR_ARGUMENTS , ex_ahead, ey_ahead, eth_ahead
#define ERROR_PARAMETERS , double ex_ahead, double ey_ahead, double eth_ahead
#else
#define ERROR_ARGUMENTS
#define ERROR_PARAMETERS
#endif
#define AHEAD_ARGUMENTS TWIST_ARGUMENTS ERROR_ARGUMENTS
#define AHEAD_PARAMETERS TWIST_PARAMETERS ERROR_PARAMETERS

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef __cplusplus
#include "kt_controller.hpp"
#define AXLE_LENGTH_M kt::kAxleLengthM
#define CONTROL_PERIOD_S kt::kControlPeriodS
#define TRACKING_ERROR kt::kt_tracking_error
static kt::Controller controller;
static void Reset(void) { controller.Reset(); }
static void Step(double ex, double ey, double eth, double v_ref, double w_ref AHEAD_PARAMETERS,
                 double *vr, double *vl) {
  controller.Step(ex, ey, eth, v_ref, w_ref AHEAD_ARGUMENTS, vr, vl);
}
#else
#include "kt_controller.h"
#define AXLE_LENGTH_M KT_AXLE_LENGTH_M
#define CONTROL_PERIOD_S KT_CONTROL_PERIOD_S
#define TRACKING_ERROR kt_tracking_error
static kt_controller_state state;
static void Reset(void) { kt_controller_reset(&state); }
static void Step(double ex, double ey, double eth, double v_ref, double w_ref AHEAD_PARAMETERS,
                 double *vr, double *vl) {
  kt_controller_step(&state, ex, ey, eth, v_ref, w_ref AHEAD_ARGUMENTS, vr, vl);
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

static double reference[kMaxSteps][5];  /* x_ref, y_ref, theta_ref, v_ref, w_ref */
static double simulated[kMaxSteps][2];  /* VR, VL */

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

int main(int argc, char **argv) {
  FILE *csv;
  char line[4096];
  double fields[kColumns];
  double x = 0, y = 0, theta = 0;
  double worst_relative = 0, worst_absolute = 0, largest_speed = 0;
  int steps = 0, worst_step = 0, k;
  if (argc != 3) {
    fprintf(stderr, "usage: %s SIMULATION.csv TOLERANCE\n", argv[0]);
    return 2;
  }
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
    double ex, ey, eth, vr, vl, v, omega, advance, c, s;
    const double *r = reference[k];
    int w;
    TRACKING_ERROR(r[0], r[1], r[2], x, y, theta, &ex, &ey, &eth);
#ifdef PREVIEW_STEPS
    {
      const double *ahead = reference[k + PREVIEW_STEPS < steps ? k + PREVIEW_STEPS : steps - 1];
      const double v_ahead = ahead[3], w_ahead = ahead[4];
      double ex_ahead, ey_ahead, eth_ahead;
      TRACKING_ERROR(ahead[0], ahead[1], ahead[2], x, y, theta, &ex_ahead, &ey_ahead, &eth_ahead);
      (void)v_ahead;
      (void)w_ahead;
      (void)ex_ahead;
      (void)ey_ahead;
      (void)eth_ahead;
      Step(ex, ey, eth, r[3], r[4] AHEAD_ARGUMENTS, &vr, &vl);
    }
#else
    Step(ex, ey, eth, r[3], r[4], &vr, &vl);
#endif
    for (w = 0; w < 2; ++w) {
      const double mine = w == 0 ? vr : vl;
      const double relative = Relative(mine, simulated[k][w]);
      const double absolute = fabs(mine - simulated[k][w]);
      if (!(relative <= worst_relative)) {
        worst_relative = relative;
        worst_step = k;
      }
      if (absolute > worst_absolute) worst_absolute = absolute;
      if (fabs(simulated[k][w]) > largest_speed) largest_speed = fabs(simulated[k][w]);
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
  printf("%d steps: largest relative deviation %.3e (step %d), largest absolute %.3e m/s "
         "(largest wheel speed %.3g m/s)\n",
         steps, worst_relative, worst_step, worst_absolute, largest_speed);
  if (!(worst_relative <= atof(argv[2]))) {
    fprintf(stderr, "deviation %.3e above the tolerance %s\n", worst_relative, argv[2]);
    return 1;
  }
  return 0;
}

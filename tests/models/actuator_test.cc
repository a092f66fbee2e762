// The robot's actuators (models/actuator.h): hand-computed sequences for each limit and the
// delay, their slopes, and the validation of their parameters.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "kinetune/models/actuator.h"

namespace kinetune::models {
namespace {

struct Applied {
  std::vector<WheelSpeeds<double>> u;
  std::vector<ActuatorSlopes> slopes;
};

Applied Drive(const ActuatorParams& p, double dt_s, const std::vector<WheelSpeeds<double>>& c) {
  Applied out;
  ActuatorState<double> state{{0.0, 0.0}, {0.0, 0.0}};
  for (const auto& command : c) {
    ActuatorSlopes s;
    out.u.push_back(ApplyActuators(p, dt_s, command, &state, &s));
    out.slopes.push_back(s);
  }
  return out;
}

TEST(Actuators, TransparentByDefault) {
  const ActuatorParams p;
  EXPECT_TRUE(p.IsTransparent());
  const Applied a = Drive(p, 0.5, {{0.3, -0.7}, {1e3, -1e3}});
  EXPECT_EQ(a.u[0].right, 0.3);
  EXPECT_EQ(a.u[0].left, -0.7);
  EXPECT_EQ(a.u[1].right, 1e3);
  EXPECT_EQ(a.slopes[1].drive[0], 1.0);
  EXPECT_EQ(a.slopes[1].previous[1], 0.0);
}

TEST(Actuators, WheelSpeedLimitClampsEachWheel) {
  ActuatorParams p;
  p.max_wheel_speed_mps = 0.5;
  const Applied a = Drive(p, 0.5, {{0.7, -0.2}, {-0.9, 0.5}});
  EXPECT_EQ(a.u[0].right, 0.5);
  EXPECT_EQ(a.u[0].left, -0.2);
  EXPECT_EQ(a.u[1].right, -0.5);
  EXPECT_EQ(a.u[1].left, 0.5);  // at the limit: inside, slope 1
  EXPECT_EQ(a.slopes[0].drive[0], 0.0);
  EXPECT_EQ(a.slopes[0].drive[1], 1.0);
  EXPECT_EQ(a.slopes[1].drive[1], 1.0);
}

// amax = 0.1 m/s^2 at dt = 0.5 s: at most 0.05 m/s per step, from rest.
TEST(Actuators, AccelerationLimitRampsFromRest) {
  ActuatorParams p;
  p.max_wheel_acceleration_mps2 = 0.1;
  const Applied a = Drive(p, 0.5, {{0.2, 0.1}, {0.2, 0.1}, {0.2, 0.1}, {0.0, 0.12}});
  const double expected_right[] = {0.05, 0.1, 0.15, 0.1};
  const double expected_left[] = {0.05, 0.1, 0.1, 0.12};
  for (int k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(a.u[k].right, expected_right[k]) << k;
    EXPECT_DOUBLE_EQ(a.u[k].left, expected_left[k]) << k;
  }
  // Clamped: the limit moves with u[k-1] (slope 1 to it), none to the command.
  EXPECT_EQ(a.slopes[0].drive[0], 0.0);
  EXPECT_EQ(a.slopes[0].previous[0], 1.0);
  EXPECT_EQ(a.slopes[2].drive[1], 1.0);  // 0.1 -> 0.1: inside
  EXPECT_EQ(a.slopes[2].previous[1], 0.0);
}

TEST(Actuators, SpeedLimitComesBeforeTheRamp) {
  ActuatorParams p;
  p.max_wheel_speed_mps = 0.12;
  p.max_wheel_acceleration_mps2 = 0.2;  // 0.1 m/s per step
  const Applied a = Drive(p, 0.5, {{1.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}});
  EXPECT_DOUBLE_EQ(a.u[0].right, 0.1);
  EXPECT_DOUBLE_EQ(a.u[1].right, 0.12);  // the ramp would allow 0.2; the speed limit holds
  EXPECT_DOUBLE_EQ(a.u[2].right, 0.12);
  EXPECT_EQ(a.slopes[1].drive[0], 0.0);
  EXPECT_EQ(a.slopes[1].previous[0], 0.0);
}

TEST(Actuators, OneStepDelayAppliesThePreviousCommand) {
  ActuatorParams p;
  p.delay_steps = 1;
  const Applied a = Drive(p, 0.5, {{0.3, 0.1}, {-0.2, 0.4}, {0.0, 0.0}});
  EXPECT_EQ(a.u[0].right, 0.0);  // nothing was commanded before t = 0
  EXPECT_EQ(a.u[0].left, 0.0);
  EXPECT_EQ(a.u[1].right, 0.3);
  EXPECT_EQ(a.u[1].left, 0.1);
  EXPECT_EQ(a.u[2].right, -0.2);
  EXPECT_EQ(a.u[2].left, 0.4);
}

// The reverse and tangent maps of one step are transposes of each other.
TEST(Actuators, ReverseIsTheTransposeOfTangent) {
  for (int delay : {0, 1}) {
    ActuatorParams p;
    p.delay_steps = delay;
    p.max_wheel_acceleration_mps2 = 0.1;
    ActuatorSlopes s;
    s.drive[0] = 0.0;
    s.previous[0] = 1.0;  // right clamped by the ramp, left free
    // Tangent over 3 "parameters": unit rows for c, pending and u[k-1].
    std::vector<double> c0{1, 0, 0}, c1{0, 1, 0}, p0{0, 0, 1}, p1{1, 1, 0}, a0{0, 1, 1},
        a1{1, 0, 1}, u0(3), u1(3);
    double* command_rows[2] = {c0.data(), c1.data()};
    double* pending_rows[2] = {p0.data(), p1.data()};
    const double* applied_rows[2] = {a0.data(), a1.data()};
    double* u_rows[2] = {u0.data(), u1.data()};
    const std::vector<double> pending_before[2] = {p0, p1};
    ActuatorTangent(p, s, 3, command_rows, pending_rows, applied_rows, u_rows);
    // Reverse with u_bar = (1, 2), pending' adjoint = (3, 4).
    WheelSpeeds<double> command_bar;
    ActuatorState<double> state_bar;
    ActuatorReverse(p, s, {1.0, 2.0}, {3.0, 4.0}, &command_bar, &state_bar);
    // <u_bar, du> + <pending'_bar, dpending'> = <c_bar, dc> + <pending_bar, dpending> + <a_bar, da>
    for (int j = 0; j < 3; ++j) {
      const double lhs = 1.0 * u0[j] + 2.0 * u1[j] +
                         (delay == 1 ? 3.0 * c0[j] + 4.0 * c1[j] : 0.0);
      const double rhs = command_bar.right * c0[j] + command_bar.left * c1[j] +
                         state_bar.pending.right * pending_before[0][j] +
                         state_bar.pending.left * pending_before[1][j] +
                         state_bar.applied.right * a0[j] + state_bar.applied.left * a1[j];
      EXPECT_DOUBLE_EQ(lhs, rhs) << "delay " << delay << " column " << j;
    }
  }
}

TEST(Actuators, InvalidParametersNameTheField) {
  std::string error;
  ActuatorParams p;
  p.max_wheel_speed_mps = -1;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error,
            "robot.max_wheel_speed_mps = -1; must be a finite number >= 0 (m/s; 0: no limit)");
  p = {};
  p.max_wheel_acceleration_mps2 = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "robot.max_wheel_acceleration_mps2 = inf; must be a finite number >= 0 "
                   "(m/s^2; 0: no limit)");
  p = {};
  p.delay_steps = 2;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "robot.actuation_delay_steps = 2; must be 0 or 1 (control steps)");
  p.delay_steps = 1;
  EXPECT_TRUE(p.IsValid(&error));
}

TEST(Actuators, InvalidServoTimeConstantNamesTheField) {
  std::string error;
  ActuatorParams p;
  p.servo_time_constant_s = -0.05;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "robot.servo_time_constant_s = -0.050000000000000003; must be a finite "
                   "number >= 0 (s; 0: an ideal servo)");
  p.servo_time_constant_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(p.IsValid(&error));
  p.servo_time_constant_s = 0.05;
  EXPECT_TRUE(p.IsValid(&error));
  EXPECT_FALSE(p.IsTransparent());
  EXPECT_TRUE(p.WithoutServoLag().IsTransparent());
}

// A step from rest under a first-order servo: the wheel's speed is c (1 - exp(-t / tau)), so
// the mean over period k is c (1 - tau / dt exp(-k dt / tau) (1 - exp(-dt / tau))), the
// continuous solution's own integral, not a discretisation of it.
TEST(Actuators, ServoLagMakesTheMeanSpeedsOfTheContinuousStepResponse) {
  ActuatorParams p;
  p.servo_time_constant_s = 0.05;
  const double dt = 0.1, c = 0.4;
  const Applied a = Drive(p, dt, std::vector<WheelSpeeds<double>>(6, {c, -c}));
  for (int k = 0; k < 6; ++k) {
    const double tau = p.servo_time_constant_s;
    const double mean =
        c * (1.0 - tau / dt * std::exp(-k * dt / tau) * (1.0 - std::exp(-dt / tau)));
    EXPECT_NEAR(a.u[k].right, mean, 1e-15) << k;
    EXPECT_NEAR(a.u[k].left, -mean, 1e-15) << k;
  }
  // A slow servo (tau = 10 dt) as well.
  p.servo_time_constant_s = 1.0;
  const Applied slow = Drive(p, dt, std::vector<WheelSpeeds<double>>(3, {c, c}));
  for (int k = 0; k < 3; ++k) {
    const double mean = c * (1.0 - 1.0 / dt * std::exp(-k * dt) * (1.0 - std::exp(-dt)));
    EXPECT_NEAR(slow.u[k].right, mean, 1e-15) << k;
  }
}

// The lag acts on the limited target: the ramp limits the target's step from the wheel's
// speed, and the slopes of the mean and of the next speed are the lag's blends of the clamps'.
TEST(Actuators, ServoLagFollowsTheRampedTargetWithItsSlopes) {
  ActuatorParams p;
  p.servo_time_constant_s = 0.1;
  p.max_wheel_acceleration_mps2 = 1.0;
  const double dt = 0.1;
  const ServoLagFactors f = ServoLagOver(p.servo_time_constant_s, dt);
  const Applied a = Drive(p, dt, {{1.0, 0.05}, {1.0, 0.05}});
  // Step 0: target 0.1 (ramped), the left wheel's 0.05 is inside the ramp.
  EXPECT_DOUBLE_EQ(a.u[0].right, 0.1 + (0.0 - 0.1) * f.mean);
  EXPECT_DOUBLE_EQ(a.u[0].left, 0.05 + (0.0 - 0.05) * f.mean);
  EXPECT_DOUBLE_EQ(a.slopes[0].drive[0], 0.0);
  EXPECT_DOUBLE_EQ(a.slopes[0].previous[0], (1.0 - f.mean) * 1.0 + f.mean);
  EXPECT_DOUBLE_EQ(a.slopes[0].drive[1], 1.0 - f.mean);
  EXPECT_DOUBLE_EQ(a.slopes[0].previous[1], f.mean);
  EXPECT_DOUBLE_EQ(a.slopes[0].next_drive[1], 1.0 - f.last);
  EXPECT_DOUBLE_EQ(a.slopes[0].next_previous[1], f.last);
  // Step 1: the ramp is relative to the wheel's speed at t_1, 0.1 (1 - e).
  const double w1 = 0.1 + (0.0 - 0.1) * f.last;
  const double target = w1 + 0.1;
  EXPECT_DOUBLE_EQ(a.u[1].right, target + (w1 - target) * f.mean);
}

// With a lag, the reverse map (u_bar, next wheels' bar) and the tangent map are transposes.
TEST(Actuators, ServoLagReverseIsTheTransposeOfTangent) {
  for (int delay : {0, 1}) {
    ActuatorParams p;
    p.delay_steps = delay;
    p.servo_time_constant_s = 0.07;
    ActuatorSlopes s;
    s.drive[0] = 0.3;
    s.previous[0] = 0.9;
    s.drive[1] = 0.6;
    s.previous[1] = 0.4;
    s.next_drive[0] = 0.2;
    s.next_previous[0] = 0.95;
    s.next_drive[1] = 0.8;
    s.next_previous[1] = 0.2;
    std::vector<double> c0{1, 0, 0}, c1{0, 1, 0}, p0{0, 0, 1}, p1{1, 1, 0}, a0{0, 1, 1},
        a1{1, 0, 1}, u0(3), u1(3), n0(3), n1(3);
    double* command_rows[2] = {c0.data(), c1.data()};
    double* pending_rows[2] = {p0.data(), p1.data()};
    const double* applied_rows[2] = {a0.data(), a1.data()};
    double* u_rows[2] = {u0.data(), u1.data()};
    double* next_rows[2] = {n0.data(), n1.data()};
    const std::vector<double> pending_before[2] = {p0, p1};
    ActuatorTangent(p, s, 3, command_rows, pending_rows, applied_rows, u_rows, next_rows);
    WheelSpeeds<double> command_bar;
    ActuatorState<double> state_bar;
    ActuatorReverse(p, s, {1.0, 2.0}, {3.0, 4.0}, &command_bar, &state_bar, {5.0, 6.0});
    for (int j = 0; j < 3; ++j) {
      const double lhs = 1.0 * u0[j] + 2.0 * u1[j] + 5.0 * n0[j] + 6.0 * n1[j] +
                         (delay == 1 ? 3.0 * c0[j] + 4.0 * c1[j] : 0.0);
      const double rhs = command_bar.right * c0[j] + command_bar.left * c1[j] +
                         state_bar.pending.right * pending_before[0][j] +
                         state_bar.pending.left * pending_before[1][j] +
                         state_bar.applied.right * a0[j] + state_bar.applied.left * a1[j];
      EXPECT_NEAR(lhs, rhs, 1e-14 * std::abs(lhs)) << "delay " << delay << " column " << j;
    }
  }
}

}  // namespace
}  // namespace kinetune::models

// The reference drives forwards along its own heading, for every built-in path: the heading is
// atan2 of the path's velocity (checked by central differences of the position), the speed is
// >= 0 and matches |velocity|, and the turn rate is the heading's derivative. The twist-profile
// path is checked against closed forms (a circle, a straight line) and for its validation.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "kinetune/models/circle_trajectory.h"
#include "kinetune/models/lemniscate_trajectory.h"
#include "kinetune/models/twist_profile_trajectory.h"

namespace kinetune::models {
namespace {

double Wrap(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// Central differences of the path over +-h against its heading, speed and turn rate.
void ExpectDrivesForwards(const Trajectory& path, double t0, double t1, double tolerance) {
  const double h = 1e-4;
  for (double t = t0 + 0.5; t < t1 - 0.5; t += 0.73) {
    const ReferenceSample r = path.At(t);
    const Pose<double> a = path.At(t - h).pose;
    const Pose<double> b = path.At(t + h).pose;
    const double vx = (b.x - a.x) / (2 * h), vy = (b.y - a.y) / (2 * h);
    const double speed = std::hypot(vx, vy);
    EXPECT_GE(r.twist.v, 0.0) << path.Name() << " at t = " << t;
    EXPECT_NEAR(r.twist.v, speed, tolerance) << path.Name() << " at t = " << t;
    if (speed > 1e-3) {
      EXPECT_NEAR(Wrap(r.pose.theta - std::atan2(vy, vx)), 0.0, tolerance * 10)
          << path.Name() << " at t = " << t;
    }
    EXPECT_NEAR(r.twist.omega, Wrap(b.theta - a.theta) / (2 * h), tolerance * 10)
        << path.Name() << " at t = " << t;
  }
}

TEST(GeneratedPaths, CirclesDriveForwardsBothWays) {
  for (const double w : {0.1, -0.125, 0.8, -0.8}) {
    const CircleTrajectory circle{CircleParams{.radius_m = 1.5, .angular_rate_radps = w}};
    ExpectDrivesForwards(circle, 0.0, 60.0, 1e-6);
    EXPECT_DOUBLE_EQ(circle.At(3.0).twist.v, 1.5 * std::abs(w));
    EXPECT_EQ(circle.At(3.0).twist.omega, w);
  }
}

TEST(GeneratedPaths, TheCounterClockwiseCircleKeepsThePapersFormulas) {
  // paper-preset section 2, bit for bit: thetar = pi/2 + w t, vr = R w.
  const CircleTrajectory circle{CircleParams{}};
  const ReferenceSample r = circle.At(7.5);
  EXPECT_EQ(r.pose.theta, std::numbers::pi / 2 + 0.1 * 7.5);
  EXPECT_EQ(r.twist.v, 1.0 * 0.1);
}

TEST(GeneratedPaths, LemniscatesDriveForwards) {
  const LemniscateTrajectory paper{LemniscateParams{}};
  ExpectDrivesForwards(paper, 0.0, 100.0, 1e-6);
}

TEST(GeneratedPaths, AConstantTwistProfileIsACircle) {
  // v = 0.15 m/s, w = -0.3 rad/s from (1, 2, 0.4): a clockwise circle of radius 0.5 m.
  TwistProfileParams p;
  p.start = {1.0, 2.0, 0.4};
  p.duration_s = 80.0;
  p.speed_mps = 0.15;
  p.turn_rate_radps = -0.3;
  const TwistProfileTrajectory path{p};
  const double radius = 0.15 / 0.3;
  // The centre lies to the right of the start heading.
  const double cx = 1.0 + radius * std::sin(0.4), cy = 2.0 - radius * std::cos(0.4);
  for (double t : {0.0, 0.37, 5.0, 33.3, 79.99, 80.0}) {
    const ReferenceSample r = path.At(t);
    const double theta = 0.4 - 0.3 * t;
    EXPECT_NEAR(r.pose.x, cx - radius * std::sin(theta), 1e-12) << t;
    EXPECT_NEAR(r.pose.y, cy + radius * std::cos(theta), 1e-12) << t;
    EXPECT_NEAR(r.pose.theta, theta, 1e-14) << t;
    EXPECT_EQ(r.twist.v, 0.15);
    EXPECT_EQ(r.twist.omega, -0.3);
  }
  ExpectDrivesForwards(path, 0.0, 80.0, 1e-6);
}

TEST(GeneratedPaths, SineTermsIntegrateInClosedForm) {
  const SineTerm pulse{.amplitude = 0.4, .period_s = 10.0, .phase_rad = 0.3, .start_s = 2.0,
                       .end_s = 12.0};
  EXPECT_EQ(pulse.At(1.9), 0.0);
  EXPECT_EQ(pulse.At(12.1), 0.0);
  // Simpson's rule over the part of [0, t] inside the window (where the term is smooth; it
  // jumps at the window's start when the phase is not 0) as the oracle.
  for (double t : {1.0, 2.5, 7.0, 12.0, 20.0}) {
    const double a = std::max(0.0, pulse.start_s), b = std::min(t, pulse.end_s);
    double oracle = 0.0;
    if (b > a) {
      const int n = 2000;
      const double h = (b - a) / n;
      double sum = pulse.At(a) + pulse.At(b);
      for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * pulse.At(a + i * h);
      oracle = sum * h / 3;
    }
    EXPECT_NEAR(pulse.IntegralTo(t), oracle, 1e-12) << t;
  }
}

TEST(GeneratedPaths, AWeavingTwistProfileDrivesForwards) {
  TwistProfileParams p;
  p.duration_s = 90.0;
  p.speed_mps = 0.1;
  p.speed_terms = {{.amplitude = 0.05, .period_s = 30.0, .phase_rad = 1.0}};
  p.turn_rate_terms = {{.amplitude = 0.8, .period_s = 17.0},
                       {.amplitude = -0.3, .period_s = 8.0, .start_s = 20.0, .end_s = 28.0}};
  ExpectDrivesForwards(TwistProfileTrajectory{p}, 0.0, 90.0, 1e-6);
}

TEST(GeneratedPaths, InvalidTwistProfilesNameTheField) {
  auto error_of = [](TwistProfileParams p) {
    std::string error;
    EXPECT_FALSE(p.IsValid(&error));
    return error;
  };
  TwistProfileParams p;
  p.speed_terms = {{.amplitude = 0.2, .period_s = 10.0}};
  EXPECT_NE(error_of(p).find("trajectory.speed_mps = 0.10000000000000001; must be >= the sum of "
                             "|speed_terms amplitudes|"),
            std::string::npos)
      << error_of(p);
  p = {};
  p.turn_rate_terms = {{.amplitude = 0.2, .period_s = 0.0}};
  EXPECT_EQ(error_of(p), "trajectory.turn_rate_terms[0].period_s = 0; must be a finite number > 0");
  p = {};
  p.duration_s = 2e5;
  EXPECT_EQ(error_of(p), "trajectory.duration_s = 200000; must be at most 1e5 (s)");
  p = {};
  p.turn_rate_terms = {{.amplitude = 0.2, .period_s = 3.0, .start_s = 5.0, .end_s = 4.0}};
  EXPECT_EQ(error_of(p), "trajectory.turn_rate_terms[0].end_s = 4; must be a number >= start_s "
                         "(or absent)");
  EXPECT_THROW(TwistProfileTrajectory{p}, std::invalid_argument);
}

}  // namespace
}  // namespace kinetune::models

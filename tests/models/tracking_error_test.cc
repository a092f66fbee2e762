#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "kinetune/models/tracking_error.h"

namespace kinetune::models {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(WrapAngle, IdentityInsideTheInterval) {
  for (double a : {-3.1, -1e-17, 0.0, 1e-300, 0.3, 2.0, 3.14159}) EXPECT_EQ(WrapAngle(a), a);
  EXPECT_EQ(WrapAngle(kPi), kPi);  // (-pi, pi]: pi stays
}

TEST(WrapAngle, WrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-15);
  EXPECT_NEAR(WrapAngle(2 * kPi + 0.25), 0.25, 1e-15);
  EXPECT_NEAR(WrapAngle(-2 * kPi - 0.25), -0.25, 1e-15);
  EXPECT_NEAR(WrapAngle(101.0), 101.0 - 16 * 2 * kPi, 1e-13);
  for (double a = -50; a < 50; a += 0.37) {
    const double w = WrapAngle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12);
  }
}

TEST(WrapAngle, HugeAndNonFiniteValuesReturnWithoutLooping) {
  const double w = WrapAngle(1e300);
  EXPECT_TRUE(std::isfinite(w));
  EXPECT_TRUE(std::isnan(WrapAngle(std::nan(""))));
  EXPECT_TRUE(std::isinf(WrapAngle(INFINITY)));
}

TEST(TrackingError, GlobalAndRobotFrameByHand) {
  const Pose<double> reference{1.0, 2.0, 0.5};
  const Pose<double> robot{0.5, 1.0, kPi / 2};
  const Pose<double> e = GlobalError(reference, robot);
  EXPECT_DOUBLE_EQ(e.x, 0.5);
  EXPECT_DOUBLE_EQ(e.y, 1.0);
  EXPECT_DOUBLE_EQ(e.theta, 0.5 - kPi / 2);
  // Heading pi/2: the robot's forward axis is global y, its left axis is global -x.
  const Pose<double> em = ToRobotFrame(e, std::cos(robot.theta), std::sin(robot.theta));
  EXPECT_NEAR(em.x, 1.0, 1e-15);
  EXPECT_NEAR(em.y, -0.5, 1e-15);
  EXPECT_EQ(em.theta, e.theta);
}

TEST(TrackingError, HeadingErrorIsWrapped) {
  const Pose<double> e = GlobalError(Pose<double>{0, 0, 3.0}, Pose<double>{0, 0, -3.0});
  EXPECT_NEAR(e.theta, 6.0 - 2 * kPi, 1e-15);
}

}  // namespace
}  // namespace kinetune::models

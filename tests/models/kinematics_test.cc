#include <gtest/gtest.h>

#include "kinetune/models/diff_drive.h"

namespace kinetune::models {
namespace {

TEST(DiffDrive, WheelSpeedsToTwistByHand) {
  const DiffDriveParams robot;  // L = 0.36 m
  // VR = 0.3, VL = 0.1: V = 0.2 m/s, Omega = 0.2 / 0.36 rad/s.
  const Twist<double> twist = ToTwist(WheelSpeeds<double>{0.3, 0.1}, robot);
  EXPECT_DOUBLE_EQ(twist.v, 0.2);
  EXPECT_DOUBLE_EQ(twist.omega, 0.2 / 0.36);
}

TEST(DiffDrive, TwistToWheelSpeedsByHand) {
  const DiffDriveParams robot{.axle_length_m = 0.5, .wheel_radius_m = 0.1};
  // V = 1, Omega = 2: each wheel is Omega L / 2 = 0.5 m/s off the centre speed.
  const WheelSpeeds<double> w = ToWheelSpeeds(Twist<double>{1.0, 2.0}, robot);
  EXPECT_DOUBLE_EQ(w.right, 1.5);
  EXPECT_DOUBLE_EQ(w.left, 0.5);
  const WheelSpeeds<double> rates = ToWheelAngularSpeeds(w, robot);
  EXPECT_DOUBLE_EQ(rates.right, 15.0);
  EXPECT_DOUBLE_EQ(rates.left, 5.0);
}

TEST(DiffDrive, RoundTrip) {
  const DiffDriveParams robot;
  for (double vr : {-1.0, -0.2, 0.0, 0.37, 2.5}) {
    for (double vl : {-0.7, 0.0, 0.11, 1.9}) {
      const WheelSpeeds<double> back = ToWheelSpeeds(ToTwist(WheelSpeeds<double>{vr, vl}, robot),
                                                     robot);
      EXPECT_NEAR(back.right, vr, 1e-15);
      EXPECT_NEAR(back.left, vl, 1e-15);
    }
  }
}

TEST(DiffDrive, InvalidParamsNameTheField) {
  std::string error;
  EXPECT_TRUE(DiffDriveParams{}.IsValid(&error));
  EXPECT_FALSE((DiffDriveParams{.axle_length_m = 0.0}).IsValid(&error));
  EXPECT_NE(error.find("robot.axle_length_m = 0"), std::string::npos) << error;
  EXPECT_FALSE((DiffDriveParams{.axle_length_m = 0.3, .wheel_radius_m = -1}).IsValid(&error));
  EXPECT_NE(error.find("robot.wheel_radius_m = -1; must be a finite number > 0"),
            std::string::npos)
      << error;
}

}  // namespace
}  // namespace kinetune::models

// The loop builder: a loop of a case has every part of the case, and what it runs differently
// is only what its overrides say.

#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "kinetune/models/euler_integrator.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"

namespace kinetune::toolbox {
namespace {

// A case with every part a loop can drop: actuators, a receding horizon, its own start.
CaseConfig FullCase() {
  CaseConfig c = PresetCase("paper-circle");
  c.timing.horizon = 30;
  c.integrator = "exact_zoh";
  c.initial_pose = {1.05, 0.1, 1.4};
  c.actuators.max_wheel_speed_mps = 0.5;
  c.controller.kind = KanayamaKind{};
  c.controller.receding_horizon = {.steps = 6, .rate_weight = 1.0, .max_iterations = 20};
  return c;
}

const std::vector<double> kGains = {1.0, 4.0, 2.0};

TEST(LoopBuilder, ALoopHasEveryPartOfItsCase) {
  const CaseConfig c = FullCase();
  const models::ClosedLoop<double> loop = LoopBuilder<double>(c).Build();
  EXPECT_EQ(loop.controller().Name(), "kanayama");
  EXPECT_EQ(loop.integrator().Name(), "exact_zoh");
  EXPECT_EQ(loop.timing().horizon, 30);
  EXPECT_EQ(loop.initial_pose().x, 1.05);
  EXPECT_EQ(loop.actuators().max_wheel_speed_mps, 0.5);
  EXPECT_EQ(loop.receding_horizon().steps, 6);
  EXPECT_EQ(loop.receding_horizon().rate_weight, 1.0);
  EXPECT_EQ(loop.robot().axle_length_m, c.robot.axle_length_m);
  EXPECT_EQ(loop.design_robot().axle_length_m, c.robot.axle_length_m);
  // BuildClosedLoop is the same builder.
  EXPECT_EQ(TrackingCost<double>(loop, kGains),
            TrackingCost<double>(*BuildClosedLoop<double>(c), kGains));
}

TEST(LoopBuilder, OverridesChangeOnlyWhatTheyName) {
  const CaseConfig c = FullCase();
  const LoopBuilder<double> builder(c);
  models::DiffDriveParams real = c.robot;
  real.axle_length_m *= 1.1;
  const models::ClosedLoop<double> loop =
      builder.Build({.real_robot = real, .initial_pose = models::Pose<double>{1.0, 0.0, 1.5}});
  EXPECT_EQ(loop.robot().axle_length_m, real.axle_length_m);
  EXPECT_EQ(loop.design_robot().axle_length_m, c.robot.axle_length_m);
  EXPECT_EQ(loop.initial_pose().x, 1.0);
  EXPECT_EQ(loop.actuators().max_wheel_speed_mps, 0.5);
  EXPECT_EQ(loop.receding_horizon().steps, 6);
  EXPECT_EQ(&loop.reference(), &builder.Build().reference());  // shared, not resampled

  const models::ClosedLoop<double> alone = builder.Build({.without_receding_horizon = true});
  EXPECT_FALSE(alone.receding_horizon().Enabled());
  EXPECT_EQ(alone.actuators().max_wheel_speed_mps, 0.5);

  const models::ClosedLoop<double> euler =
      builder.Build({.integrator = std::make_shared<models::EulerIntegrator<double>>()});
  EXPECT_EQ(euler.integrator().Name(), "euler");
  EXPECT_EQ(euler.receding_horizon().steps, 6);

  // A real robot equal to the case's is the case's loop, bit for bit.
  EXPECT_EQ(TrackingCost<double>(builder.Build({.real_robot = c.robot}), kGains),
            TrackingCost<double>(builder.Build(), kGains));
}

// On a real robot that differs from the case's, the receding horizon still predicts with the
// robot it was designed for: an online optimiser on a robot does not know its true geometry.
TEST(LoopBuilder, RecedingHorizonPredictsWithTheDesignRobot) {
  const CaseConfig c = FullCase();
  models::DiffDriveParams real = c.robot;
  real.axle_length_m *= 1.15;
  const models::LoopParts<double> parts = LoopBuilder<double>(c).Parts({.real_robot = real});
  ASSERT_TRUE(parts.design_robot.has_value());
  EXPECT_EQ(parts.design_robot->axle_length_m, c.robot.axle_length_m);
  models::LoopParts<double> knowing = parts;
  knowing.design_robot = real;  // an optimiser that knew the real robot
  const double designed = TrackingCost<double>(models::ClosedLoop<double>(parts), kGains);
  const double omniscient = TrackingCost<double>(models::ClosedLoop<double>(knowing), kGains);
  ASSERT_TRUE(std::isfinite(designed));
  EXPECT_NE(designed, omniscient);
  // Without a horizon the design robot plays no part.
  models::LoopParts<double> alone = parts, alone_knowing = knowing;
  alone.receding_horizon = alone_knowing.receding_horizon = {};
  EXPECT_EQ(TrackingCost<double>(models::ClosedLoop<double>(alone), kGains),
            TrackingCost<double>(models::ClosedLoop<double>(alone_knowing), kGains));
}

}  // namespace
}  // namespace kinetune::toolbox

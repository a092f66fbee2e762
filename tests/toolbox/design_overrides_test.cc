// `kinetune design --robot/--rate`: every case a design names moves to the user's robot and
// control rate, durations kept, and bad values are refused naming the field.

#include <string>

#include <gtest/gtest.h>

#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/config/design_overrides.h"

namespace kinetune::toolbox {
namespace {

using nlohmann::json;

std::string ErrorOf(const auto& call) {
  try {
    call();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DesignOverrides, TheRobotReachesEveryTrainingAndValidationCaseAndTheControllerLimit) {
  const DesignConfig general = PresetDesign("general");
  const json robot = {{"axle_length_m", 0.3}, {"wheel_radius_m", 0.04},
                      {"max_wheel_speed_mps", 0.8}};
  const DesignConfig moved = WithRobot(general, robot, "robot.json");
  ASSERT_EQ(moved.cases.size(), general.cases.size());
  ASSERT_EQ(moved.validation_cases.size(), general.validation_cases.size());
  ASSERT_FALSE(moved.cases.empty());
  ASSERT_FALSE(moved.validation_cases.empty());
  for (const auto* list : {&moved.validation_cases}) {
    for (const CaseConfig& c : *list) {
      EXPECT_EQ(c.robot.axle_length_m, 0.3) << c.name;
      EXPECT_EQ(c.robot.wheel_radius_m, 0.04) << c.name;
      EXPECT_EQ(c.actuators.max_wheel_speed_mps, 0.8) << c.name;
      EXPECT_EQ(c.controller.WheelSpeedLimit(), 0.8) << c.name;
    }
  }
  for (std::size_t i = 0; i < moved.cases.size(); ++i) {
    const CaseConfig& c = moved.cases[i].config;
    EXPECT_EQ(c.robot.axle_length_m, 0.3) << c.name;
    EXPECT_EQ(c.controller.WheelSpeedLimit(), 0.8) << c.name;
    // The paths and starts are the suite's own: only the robot changed.
    EXPECT_EQ(c.initial_pose.x, general.cases[i].config.initial_pose.x) << c.name;
    EXPECT_EQ(c.timing.horizon, general.cases[i].config.timing.horizon) << c.name;
  }
}

TEST(DesignOverrides, ARateKeepsTheDurationsOfHorizonsAndPreviews) {
  const DesignConfig paper = PresetDesign("paper-circle-cfa-abc");
  const CaseConfig& before = paper.cases.front().config;
  const DesignConfig fast = WithControlRate(paper, 10.0);
  const CaseConfig& after = fast.cases.front().config;
  EXPECT_EQ(after.timing.dt_s, 0.1);
  EXPECT_EQ(after.timing.horizon, before.timing.horizon * 5);  // 126 steps of 0.5 s: 63 s

  const DesignConfig general = PresetDesign("general");
  const DesignConfig slow = WithControlRate(general, 2.0);
  for (std::size_t i = 0; i < slow.cases.size(); ++i) {
    const double before_s =
        general.cases[i].config.timing.horizon * general.cases[i].config.timing.dt_s;
    const double after_s = slow.cases[i].config.timing.horizon * slow.cases[i].config.timing.dt_s;
    EXPECT_NEAR(after_s, before_s, 0.5) << slow.cases[i].config.name;
    EXPECT_EQ(slow.cases[i].config.timing.dt_s, 0.5);
  }
}

TEST(DesignOverrides, BadRobotsAndRatesNameTheFieldAndTheRule) {
  const DesignConfig general = PresetDesign("general");
  EXPECT_NE(ErrorOf([&] { WithRobot(general, json{{"axle_m", 0.3}}, "r.json"); })
                .find("unknown key \"axle_m\"; allowed: axle_length_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { WithRobot(general, json{{"axle_length_m", -1}}, "r.json"); })
                .find("axle_length_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { WithRobot(general, json::array(), "r.json"); })
                .find("r.json: must be a JSON object"),
            std::string::npos);
  for (double hz : {0.0, -5.0, 5000.0}) {
    EXPECT_NE(ErrorOf([&] { WithControlRate(general, hz); }).find("--rate"), std::string::npos)
        << hz;
  }
}

}  // namespace
}  // namespace kinetune::toolbox

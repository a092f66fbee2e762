// The practical objective terms and the robot's limits as a case config carries them: JSON round
// trip, one-line errors naming each new field, and a hand-computed rollout (objective, side
// metrics) through TrackingProblem and the metrics.

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {
namespace {

using nlohmann::json;

std::string ErrorOf(const json& j) {
  try {
    ParseCaseConfig(j, "case.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

json Practical() {
  return json{{"extends", "paper-lemniscate"},
              {"robot",
               {{"max_wheel_speed_mps", 0.5},
                {"max_wheel_acceleration_mps2", 0.4},
                {"actuation_delay_steps", 1}}},
              {"objective", {{"control_effort_weight", 0.01}, {"wheel_rate_weight", 0.25}}}};
}

TEST(PracticalLimits, PresetsHaveNoneAndWriteTheFields) {
  for (const auto& name : PresetCaseNames()) {
    const CaseConfig c = PresetCase(name);
    EXPECT_TRUE(c.actuators.IsTransparent()) << name;
    EXPECT_FALSE(c.objective_terms.Any()) << name;
    const json j = c.ToJson();
    EXPECT_EQ(j["robot"]["max_wheel_speed_mps"], 0.0) << name;
    EXPECT_EQ(j["robot"]["max_wheel_acceleration_mps2"], 0.0) << name;
    EXPECT_EQ(j["robot"]["actuation_delay_steps"], 0) << name;
    EXPECT_EQ(j["objective"]["control_effort_weight"], 0.0) << name;
    EXPECT_EQ(j["objective"]["wheel_rate_weight"], 0.0) << name;
  }
}

// A config written with ToJson (as controller.json records it) reads back to the same case.
TEST(PracticalLimits, FieldsParseAndRoundTrip) {
  const CaseConfig c = ParseCaseConfig(Practical(), "mine.json");
  EXPECT_EQ(c.actuators.max_wheel_speed_mps, 0.5);
  EXPECT_EQ(c.actuators.max_wheel_acceleration_mps2, 0.4);
  EXPECT_EQ(c.actuators.delay_steps, 1);
  EXPECT_EQ(c.objective_terms.control_effort_weight, 0.01);
  EXPECT_EQ(c.objective_terms.wheel_rate_weight, 0.25);
  EXPECT_EQ(c.robot.axle_length_m, 0.36);  // the rest of the robot from the preset
  const json j = c.ToJson();
  const CaseConfig again = ParseCaseConfig(j, "again.json");
  EXPECT_EQ(again.ToJson(), j);
  EXPECT_EQ(again.actuators.delay_steps, 1);
  EXPECT_EQ(again.objective_terms.wheel_rate_weight, 0.25);
  // The loop built from it carries the limits.
  EXPECT_EQ(BuildClosedLoop<double>(again)->actuators().max_wheel_acceleration_mps2, 0.4);
  // The controller's own saturation is another field, kept apart.
  EXPECT_EQ(again.controller.Get<MlpKind>().wheel_speed_limit_mps, 0.0);
}

TEST(PracticalLimits, InvalidFieldsNameTheFieldAndTheRule) {
  auto robot = [](const json& value) {
    json j = Practical();
    j["robot"] = value;
    return ErrorOf(j);
  };
  auto objective = [](const json& value) {
    json j = Practical();
    j["objective"] = value;
    return ErrorOf(j);
  };
  EXPECT_EQ(robot({{"max_wheel_speed_mps", -0.5}}),
            "case.json: robot.max_wheel_speed_mps = -0.5; must be a finite number >= 0 (m/s; 0: "
            "no limit)");
  EXPECT_EQ(robot({{"max_wheel_speed_mps", "fast"}}),
            "case.json: robot.max_wheel_speed_mps = \"fast\"; must be a number");
  EXPECT_EQ(robot({{"max_wheel_acceleration_mps2", -2}}),
            "case.json: robot.max_wheel_acceleration_mps2 = -2; must be a finite number >= 0 "
            "(m/s^2; 0: no limit)");
  EXPECT_EQ(robot({{"actuation_delay_steps", 2}}),
            "case.json: robot.actuation_delay_steps = 2; must be 0 or 1 (control steps)");
  EXPECT_EQ(robot({{"actuation_delay_steps", 0.5}}),
            "case.json: robot.actuation_delay_steps = 0.5; must be an integer");
  EXPECT_EQ(objective({{"control_effort_weight", -0.1}}),
            "case.json: objective.control_effort_weight = -0.1; must be a finite number >= 0 "
            "(0: no effort term)");
  EXPECT_EQ(objective({{"wheel_rate_weight", -3}}),
            "case.json: objective.wheel_rate_weight = -3; must be a finite number >= 0 (0: no "
            "wheel-rate term)");
  EXPECT_EQ(objective({{"wheel_rate_weight", true}}),
            "case.json: objective.wheel_rate_weight = true; must be a number");
  EXPECT_EQ(objective({{"jerk_weight", 1}}),
            "case.json: objective.jerk_weight is not a known field; allowed here: "
            "control_effort_weight, heading, reference_lead, wheel_rate_weight");
}

// Commands (VR, VL) = (p0, p1) whatever the robot does; no derivatives.
class ConstantController final : public models::Controller<double> {
 public:
  std::string_view Name() const override { return "constant"; }
  int NumParameters() const override { return 2; }
  models::ParameterBox DefaultBox() const override { return {{-1, -1}, {1, 1}}; }
  models::WheelSpeeds<double> Compute(std::span<const double> p, std::span<const double>,
                                      const models::ControllerInput<double>&) const override {
    return {p[0], p[1]};
  }
};

// (VR, VL) = (0.2, 0.1) commanded from rest, amax = 0.1 m/s^2 at dt = 0.5 s (0.05 m/s per
// step) and a one-step delay, N = 4: the robot applies (0, 0), (0.05, 0.05), (0.1, 0.1),
// (0.15, 0.1).
TEST(PracticalLimits, HandComputedRollout) {
  CaseConfig c = PresetCase("paper-circle");
  c.timing.horizon = 4;
  c.actuators = {.max_wheel_acceleration_mps2 = 0.1, .delay_steps = 1};
  c.objective_terms = {.control_effort_weight = 2.0, .wheel_rate_weight = 10.0};
  const auto loop =
      BuildClosedLoop<double>(c, nullptr, {.controller = std::make_shared<ConstantController>()});
  const std::vector<double> w = {0.2, 0.1};
  const double right[] = {0.0, 0.05, 0.1, 0.15};
  const double left[] = {0.0, 0.05, 0.1, 0.1};
  loop->Run(std::span<const double>(w), [&](const models::StepRecord<double>& s) {
    EXPECT_DOUBLE_EQ(s.wheels.right, right[s.k]) << s.k;
    EXPECT_DOUBLE_EQ(s.wheels.left, left[s.k]) << s.k;
    EXPECT_EQ(s.command.right, 0.2);
    EXPECT_EQ(s.command.left, 0.1);
  });
  // sum u^2 = 2 (0.05^2 + 0.1^2) + 0.15^2 + 0.1^2 = 0.0575; sum of squared steps = 5 * 0.05^2.
  const double sum_u2 = 0.0575;
  const double sum_du2 = 5 * 0.0025;
  const TrackingMetrics m = ComputeMetrics(*loop, w, c.objective_terms);
  EXPECT_NEAR(m.objective, m.J + (2.0 * sum_u2 + 10.0 * sum_du2) / 8.0, 1e-15);
  EXPECT_NEAR(m.max_wheel_acceleration, 0.1, 1e-15);  // 0.05 m/s in 0.5 s
  EXPECT_NEAR(m.wheel_rate_rms, std::sqrt(sum_du2 / 8.0), 1e-15);
  EXPECT_DOUBLE_EQ(m.max_wheel_speed, 0.15);
  EXPECT_EQ(m.max_commanded_wheel_speed, 0.2);
  EXPECT_NEAR(m.effort_mean_sq_wheel, sum_u2 / 4.0, 1e-15);
  const TrackingProblem problem({TrackingCase("constant", loop, 1.0, c.objective_terms)});
  EXPECT_FALSE(problem.HasGradient());  // the constant law has no derivatives
  EXPECT_EQ(problem.Evaluate(w), m.objective);
}

}  // namespace
}  // namespace kinetune::toolbox

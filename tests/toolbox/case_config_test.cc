// Every invalid field gives one message naming the field and what is allowed (the text is
// part of the user interface, so it is tested verbatim where it is short).

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/temp_path.h"

#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/case_config.h"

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

json Circle() { return PresetCase("paper-circle").ToJson(); }

TEST(CaseConfig, PresetsMatchThePaper) {
  const CaseConfig circle = PresetCase("paper-circle");
  EXPECT_EQ(circle.timing.horizon, 126);
  EXPECT_EQ(circle.timing.dt_s, 0.5);
  EXPECT_EQ(circle.timing.reference_lead, 1);
  EXPECT_EQ(circle.initial_pose.x, 1.1);
  EXPECT_EQ(circle.robot.axle_length_m, 0.36);
  EXPECT_EQ(circle.controller.Get<MlpKind>().NumParameters(), 189);
  const CaseConfig lem = PresetCase("paper-lemniscate");
  EXPECT_EQ(lem.timing.horizon, 100);
  EXPECT_EQ(lem.initial_pose.y, -0.02);
  EXPECT_EQ(lem.trajectory.type, "lemniscate");
  EXPECT_NE(std::string(ErrorOf(json::object())).find("name"), std::string::npos);
}

TEST(CaseConfig, JsonRoundTripIsExact) {
  for (const auto& name : PresetCaseNames()) {
    const json j = PresetCase(name).ToJson();
    EXPECT_EQ(ParseCaseConfig(j, "x").ToJson(), j) << name;
    EXPECT_FALSE(j["controller"].contains("preview_steps")) << name;  // read by no input
  }
  // A previewing controller records how far it looks, and reads it back.
  json j = Circle();
  j["controller"]["inputs"] = {"ex", "ey", "eth", "w_ref_ahead"};
  j["controller"]["preview_steps"] = 3;
  const CaseConfig c = ParseCaseConfig(j, "x");
  EXPECT_EQ(c.controller.Get<MlpKind>().preview_steps, 3);
  EXPECT_EQ(c.ToJson(), j);
  EXPECT_EQ(BuildClosedLoop<double>(c)->controller().PreviewSteps(), 3);

  // Input scales are named by input; absent ones are 1 and are not written back.
  j = Circle();
  j["controller"]["input_scales"] = {{"ey", 4.0}, {"vl_prev", 0.5}};
  const CaseConfig scaled = ParseCaseConfig(j, "x");
  EXPECT_EQ(scaled.controller.Get<MlpKind>().input_scales,
            (std::vector<double>{1, 4, 1, 1, 1, 1, 1, 0.5}));
  EXPECT_EQ(scaled.ToJson(), j);
}

TEST(CaseConfig, ExtendsAPresetAndOverrides) {
  const CaseConfig c = ParseCaseConfig(
      json{{"extends", "paper-lemniscate"}, {"dt_s", 0.25}, {"horizon", 200},
           {"controller", {{"hidden_size", 5}}}},
      "mine.json");
  EXPECT_EQ(c.name, "paper-lemniscate");
  EXPECT_EQ(c.timing.dt_s, 0.25);
  EXPECT_EQ(c.trajectory.type, "lemniscate");
  EXPECT_EQ(c.controller.Get<MlpKind>().hidden_size, 5);
  EXPECT_EQ(c.controller.Get<MlpKind>().NumInputs(), 8);
}

TEST(CaseConfig, InvalidFieldsNameTheFieldAndTheRule) {
  auto with = [](const std::string& key, const json& value) {
    json j = Circle();
    j[key] = value;
    return ErrorOf(j);
  };
  EXPECT_EQ(with("dt_s", -0.5), "case.json: dt_s = -0.5; must be a finite number > 0 (seconds)");
  EXPECT_EQ(with("dt_s", 0), "case.json: dt_s = 0; must be a finite number > 0 (seconds)");
  EXPECT_EQ(with("dt_s", "fast"), "case.json: dt_s = \"fast\"; must be a number");
  EXPECT_EQ(with("horizon", 0),
            "case.json: horizon = 0; must be an integer between 1 and 10000000 (steps)");
  EXPECT_EQ(with("horizon", 12.5), "case.json: horizon = 12.5; must be an integer");
  std::string integrators;
  for (const auto& n : models::IntegratorNames())
    integrators += (integrators.empty() ? "" : ", ") + n;
  EXPECT_EQ(with("integrator", "rk4"),
            "case.json: integrator = \"rk4\"; must be one of: " + integrators);
  EXPECT_EQ(with("colour", "red"),
            "case.json: colour is not a known field; allowed here: controller, dt_s, extends, "
            "horizon, initial_pose, integrator, name, objective, robot, trajectory");
  EXPECT_EQ(with("robot", json{{"axle_length_m", -0.36}}),
            "case.json: robot.axle_length_m = -0.35999999999999999; must be a finite number > 0");
  EXPECT_EQ(with("robot", json{{"axle_m", 0.36}}),
            "case.json: robot.axle_m is not a known field; allowed here: actuation_delay_steps, "
            "axle_length_m, max_wheel_acceleration_mps2, max_wheel_speed_mps, "
            "servo_time_constant_s, wheel_radius_m");
  EXPECT_EQ(with("trajectory", json{{"type", "spiral"}}),
            "case.json: trajectory.type = \"spiral\"; must be one of: circle, lemniscate, "
            "twist_profile, csv");
  EXPECT_EQ(with("trajectory", json{{"type", "circle"}, {"period_s", 50}}),
            "case.json: trajectory.period_s is not a known field; allowed here: "
            "angular_rate_radps, center_x_m, center_y_m, radius_m, type");
  EXPECT_EQ(with("trajectory", json{{"type", "csv"}, {"file", "no-such.csv"}}),
            "case.json: trajectory.file = \"./no-such.csv\"; must name an existing CSV file "
            "with rows t,x,y,theta");
  EXPECT_EQ(with("controller", json{{"hidden_size", 0}}),
            "case.json: controller.hidden_size = 0; must be an integer between 1 and 256");
  EXPECT_EQ(with("controller", json{{"preview_steps", 0}}),
            "case.json: controller.preview_steps = 0; must be an integer between 1 and 100");
  EXPECT_EQ(with("controller", json{{"type", "linear"}, {"preview_steps", 101}}),
            "case.json: controller.preview_steps = 101; must be an integer between 1 and 100");
  EXPECT_EQ(with("controller", json{{"inputs", {"ex", "w_ref_later"}}}),
            "case.json: controller.inputs[] = \"w_ref_later\"; must be one of: ex, ey, eth, "
            "ex_prev, ey_prev, eth_prev, vr_prev, vl_prev, ex_ahead, ey_ahead, eth_ahead, "
            "v_ref, w_ref, v_ref_ahead, w_ref_ahead");
  EXPECT_EQ(with("controller", json{{"input_scales", {{"v_ref", 2}}}}),
            "case.json: controller.input_scales.v_ref is not a known field; allowed here: eth, "
            "eth_prev, ex, ex_prev, ey, ey_prev, vl_prev, vr_prev");
  EXPECT_EQ(with("controller", json{{"input_scales", {{"ex", -2}}}}),
            "case.json: controller.input_scales[] = -2; must be a finite number > 0");
  EXPECT_EQ(with("controller", json{{"activation", "relu"}}),
            "case.json: controller.activation = \"relu\"; must be one of: bipolar_sigmoid, "
            "tanh, logistic");
  EXPECT_EQ(with("controller", json{{"type", "pid"}}),
            "case.json: controller.type = \"pid\"; must be one of: mlp, linear, kanayama, "
            "kanayama_residual");
  EXPECT_EQ(with("controller", json{{"weight_bound", -1}}),
            "case.json: controller.weight_bound = -1; must be a finite number > 0");
  EXPECT_EQ(with("initial_pose", json{{"x_m", "left"}}),
            "case.json: initial_pose.x_m = \"left\"; must be a number");
  EXPECT_EQ(with("objective", json{{"reference_lead", -1}}),
            "case.json: objective.reference_lead = -1; must be an integer between 0 and 1000 "
            "(samples)");
  EXPECT_EQ(with("objective", json{{"heading", "spline"}}),
            "case.json: objective.heading = \"spline\"; must be one of: analytic, fd_backward, "
            "fd_forward, fd_central");
  EXPECT_EQ(with("extends", "paper-square"),
            "case \"paper-square\" is not a preset; presets: paper-circle, paper-lemniscate (or "
            "give the path of a JSON case file)");
  EXPECT_EQ(ErrorOf(json::array()), "case.json: the document is array; must be an object {...}");
}

TEST(CaseConfig, LoadFromFileAndCsvTrajectory) {
  const auto dir = kinetune::test_support::TestTempPath("kinetune-case-test");
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir / "path.csv");
    csv << "t,x,y,theta\n";
    for (int k = 0; k <= 20; ++k) csv << 0.5 * k << "," << 0.1 * k << ",0,0\n";
  }
  std::ofstream(dir / "case.json") << json{{"name", "line"},      {"dt_s", 0.5},
                                           {"horizon", 19},        {"trajectory", {{"type", "csv"},
                                                                     {"file", "path.csv"}}},
                                           {"initial_pose", {{"x_m", 0}, {"y_m", 0.1},
                                                             {"theta_rad", 0}}}}
                                          .dump();
  const CaseConfig c = LoadCaseConfig((dir / "case.json").string());
  EXPECT_EQ(c.trajectory.type, "csv");
  const auto reference = SampleCaseReference(c);
  EXPECT_EQ(reference->size(), 20u);
  EXPECT_DOUBLE_EQ((*reference)[3].pose.x, 0.3);
  EXPECT_DOUBLE_EQ((*reference)[3].twist.v, 0.2);
  // A horizon beyond the file's last sample is refused up front.
  CaseConfig longer = c;
  longer.timing.horizon = 25;
  EXPECT_THROW(SampleCaseReference(longer), ConfigError);
  std::ofstream(dir / "broken.json") << "{\"name\": ";
  try {
    LoadCaseConfig((dir / "broken.json").string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json: not valid JSON"), std::string::npos);
  }
  EXPECT_THROW(LoadCaseConfig((dir / "missing.json").string()), ConfigError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinetune::toolbox

// Bad plant configs are ConfigErrors in one line naming the field and the rule.

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/temp_path.h"
#include "kinetune/toolbox/plant/mujoco_plant.h"
#include "kinetune/toolbox/plant/plant_config.h"
#include "kinetune/toolbox/plant/robot_mjcf.h"

namespace kinetune::toolbox {
namespace {

// The message of the ConfigError that `f` throws ("" when it throws none).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string ParseError(const std::string& json) {
  return ErrorOf([&] { ParsePlantConfig(nlohmann::json::parse(json), "p.json"); });
}

void ExpectOneLine(const std::string& message) {
  EXPECT_FALSE(message.empty());
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(PlantConfig, DefaultsAreTheRealisticRobot) {
  const PlantConfig p = PresetPlant("mujoco");
  EXPECT_EQ(p.chassis_mass_kg, 4.6);
  EXPECT_EQ(p.wheel_mass_kg, 0.2);
  EXPECT_EQ(p.servo_time_constant_s, 0.05);
  EXPECT_EQ(p.torque_limit_nm, 1.0);
  EXPECT_EQ(p.tyre_friction, 1.0);
  EXPECT_EQ(p.physics_step_s, 0.001);
  EXPECT_GT(p.wheel_armature_kgm2, 0.0);
  EXPECT_LT(p.com_height_m, 0.05);  // near the floor, below the paper robot's axle
  std::string error;
  EXPECT_TRUE(p.IsValid(&error)) << error;
  EXPECT_TRUE(PresetPlant("mujoco-stiff").IsValid(&error)) << error;
}

TEST(PlantConfig, JsonRoundTripIsExact) {
  PlantConfig p = PresetPlant("mujoco-stiff");
  p.chassis_inertia_kgm2 = {0.1, 0.2, 0.30000000000000004};
  p.caster_count = 1;
  const PlantConfig q = ParsePlantConfig(p.ToJson(), "p.json");
  EXPECT_EQ(q.ToJson(), p.ToJson());
}

TEST(PlantConfig, BadValuesNameTheFieldAndTheRule) {
  struct Case {
    const char* json;
    const char* expected;
  };
  const Case cases[] = {
      {R"({"chassis_mass_kg": -1})", "p.json: chassis_mass_kg = -1; must be a finite number > 0"},
      {R"({"wheel_mass_kg": 0})", "wheel_mass_kg = 0; must be"},
      {R"({"wheel_armature_kgm2": 0})", "wheel_armature_kgm2 = 0; must be a finite number > 0"},
      {R"({"caster_gap_m": 0})", "caster_gap_m = 0; must be a number in (0, 0.05)"},
      {R"({"caster_count": 3})", "caster_count = 3; must be 0, 1 or 2"},
      {R"({"torque_limit_nm": 0})", "torque_limit_nm = 0; must be"},
      {R"({"tyre_friction": -0.5})", "tyre_friction = -0.5; must be a number in (0, 100]"},
      {R"({"com_height_m": -0.01})", "com_height_m = -0.01; must be a finite number >= 0"},
      {R"({"physics_step_s": 0})", "physics_step_s = 0; must be"},
      {R"({"contact_time_constant_s": 0.001})",
       "contact_time_constant_s = 0.001; must be a finite number >= 2 physics_step_s"},
      {R"({"servo_gain_nms": 3, "servo_time_constant_s": 0.05})",
       "servo_time_constant_s = 0.05; must be > 0 with servo_gain_nms = 0"},
      {R"({"chassis_inertia_kgm2": [1, 2]})", "chassis_inertia_kgm2 = [1,2]; must be an array"},
      {R"({"chassis_inertia_kgm2": [1, 2, -3]})", "chassis_inertia_kgm2[2] = -3; must be"},
      {R"({"chassis_mass_kg": "heavy"})", "chassis_mass_kg = \"heavy\"; must be a number"},
      {R"({"chasis_mass_kg": 4})", "chasis_mass_kg"},
      {R"({"extends": "segway"})", "extends = \"segway\"; must be one of: mujoco, mujoco-stiff"},
      {R"({"mjcf_file": "robot.xml", "chassis_mass_kg": 4})",
       "chassis_mass_kg = 4; must be absent with mjcf_file"},
  };
  for (const Case& c : cases) {
    const std::string message = ParseError(c.json);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.json << " -> " << message;
    ExpectOneLine(message);
  }
}

TEST(PlantConfig, TheGainAloneReplacesThePresetsTimeConstant) {
  const PlantConfig p = ParsePlantConfig(nlohmann::json::parse(R"({"servo_gain_nms": 2.5})"), "p");
  EXPECT_EQ(p.servo_time_constant_s, 0.0);
  EXPECT_EQ(ServoGain(models::DiffDriveParams{}, p), 2.5);
}

TEST(PlantConfig, UnknownPlantNamesAreErrors) {
  const std::string message = ErrorOf([] { LoadPlantConfig("bullet"); });
  EXPECT_NE(message.find("plant 'bullet': not a preset (mujoco, mujoco-stiff)"), std::string::npos)
      << message;
  EXPECT_NE(ErrorOf([] { LoadPlantConfig("/nonexistent/robot.xml"); }).find("no such MJCF file"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { LoadPlantConfig("/nonexistent/plant.json"); }).find("cannot open"),
            std::string::npos);
}

// A user's MJCF: the generated robot written to a file, then edited.
std::string WriteMjcf(const std::string& stem, const std::string& text) {
  const std::string path = test_support::TestTempPath(stem).string() + ".xml";
  std::ofstream(path) << text;
  return path;
}

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    text.replace(at, from.size(), to);
    at += to.size();
  }
  return text;
}

TEST(PlantConfig, AUsersMjcfNeedsItsNamedActuatorsAndChassis) {
  const models::DiffDriveParams robot;
  const std::string mjcf = RobotMjcf(robot, PresetPlant("mujoco"));
  PlantConfig user;
  user.mjcf_file = WriteMjcf("robot", mjcf);
  EXPECT_NO_THROW(MujocoPlant(robot, user));

  user.right_actuator = "right_motor";
  std::string message = ErrorOf([&] { MujocoPlant(robot, user); });
  EXPECT_NE(message.find("right_actuator = \"right_motor\"; must name an actuator of the MJCF"),
            std::string::npos)
      << message;
  ExpectOneLine(message);

  user.right_actuator = "right_wheel";
  user.chassis_body = "base_link";
  message = ErrorOf([&] { MujocoPlant(robot, user); });
  EXPECT_NE(message.find("chassis_body = \"base_link\"; must name a body"), std::string::npos)
      << message;

  // No free joint on the chassis: the robot's pose cannot be read from it.
  user.chassis_body = "chassis";
  user.mjcf_file = WriteMjcf("fixed", Replaced(mjcf, "<freejoint name=\"chassis\"/>", ""));
  message = ErrorOf([&] { MujocoPlant(robot, user); });
  EXPECT_NE(message.find("must be a body with a free joint"), std::string::npos) << message;

  // Not MJCF at all: MuJoCo's own message, in one line.
  user.mjcf_file = WriteMjcf("broken", "<mujoco><worldbody><body></mujoco>");
  message = ErrorOf([&] { MujocoPlant(robot, user); });
  EXPECT_NE(message.find("MuJoCo: "), std::string::npos) << message;
  ExpectOneLine(message);
}

TEST(PlantConfig, AControlPeriodOffThePhysicsGridIsAnError) {
  const MujocoPlant plant(models::DiffDriveParams{}, PresetPlant("mujoco"));
  EXPECT_EQ(plant.StepsPerPeriod(0.5), 500);
  const std::string message = ErrorOf([&] { plant.StepsPerPeriod(0.0005); });
  EXPECT_NE(message.find("must be a whole number of physics steps"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace kinetune::toolbox

// `kinetune evaluate|simulate --plant ...` as a user runs them: the plant's JSON and CSV, the
// same bits twice, and bad input as one line on stderr with exit status 2 and no output file.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/cli_runner.h"
#include "common/temp_path.h"
#include "kinetune/toolbox/plant/robot_mjcf.h"

namespace kinetune {
namespace {

using test_support::RunKinetune;

const std::string kSource = KINETUNE_SOURCE_DIR;
const std::string kKanayama = "--case " + kSource + "/examples/cases/paper-circle-kanayama.json "
                              "--weights " + kSource + "/examples/weights/kanayama-gains.txt";

// A file of the test's own whose name ends in `extension` (how --plant tells its kinds apart).
std::string Write(const std::string& stem, const std::string& extension, const std::string& text) {
  const std::string path = test_support::TestTempPath(stem).string() + extension;
  std::ofstream(path) << text;
  return path;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void ExpectBadInput(const test_support::CliResult& r, const std::string& expected) {
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "not one line: " << r.out;
}

TEST(PlantCli, EvaluateReportsJAndThePlantsMetricsTheSameTwice) {
  const test_support::CliResult r = RunKinetune("evaluate " + kKanayama + " --plant mujoco");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json out = nlohmann::json::parse(r.out);
  EXPECT_EQ(out["integrator"], "plant");
  EXPECT_EQ(out["plant"], "mujoco");
  EXPECT_TRUE(out["finite"].get<bool>());
  EXPECT_GT(out["J"].get<double>(), 0.0);
  for (const char* key : {"torque_saturated_fraction", "max_slip_mps", "max_mean_torque_nm",
                          "max_pos_err", "mse_ex", "max_wheel_speed"}) {
    EXPECT_TRUE(out.contains(key)) << key;
  }
  EXPECT_EQ(out["plant_config"]["chassis_mass_kg"], 4.6);
  EXPECT_EQ(RunKinetune("evaluate " + kKanayama + " --plant mujoco").out, r.out);
  // The plant's J is not the model's.
  const nlohmann::json model =
      nlohmann::json::parse(RunKinetune("evaluate " + kKanayama).out);
  EXPECT_NE(model["J"].get<double>(), out["J"].get<double>());
}

TEST(PlantCli, APlantFileAndAnMjcfFileAreRead) {
  const std::string plant =
      Write("plant", ".json", R"({"extends": "mujoco", "tyre_friction": 0.8})");
  const test_support::CliResult r = RunKinetune("evaluate " + kKanayama + " --plant " + plant);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["plant_config"]["tyre_friction"], 0.8);
  // The generated robot as the user's own MJCF file: the same J, bit for bit.
  const std::string xml = Write("robot", ".xml",
                                toolbox::RobotMjcf(models::DiffDriveParams{},
                                                   toolbox::PresetPlant("mujoco")));
  const test_support::CliResult user = RunKinetune("evaluate " + kKanayama + " --plant " + xml);
  ASSERT_EQ(user.status, 0) << user.out;
  const test_support::CliResult preset = RunKinetune("evaluate " + kKanayama + " --plant mujoco");
  EXPECT_EQ(nlohmann::json::parse(user.out)["J"], nlohmann::json::parse(preset.out)["J"]);
}

TEST(PlantCli, SimulateWritesTheSeriesWithActualWheelsAndTorques) {
  const std::string csv = test_support::TestTempPath("series").string() + ".csv";
  const test_support::CliResult r =
      RunKinetune("simulate " + kKanayama + " --plant mujoco --output " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string text = ReadFile(csv);
  EXPECT_EQ(text.rfind("k,t_s,x_m", 0), 0u);
  EXPECT_NE(text.find(",torque_r_nm,torque_l_nm,torque_saturated_fraction,max_slip_mps\n"),
            std::string::npos);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 126 + 2);
}

TEST(PlantCli, BadPlantsAreOneLineAndExitTwo) {
  ExpectBadInput(RunKinetune("evaluate " + kKanayama + " --plant bullet"),
                 "plant 'bullet': not a preset (mujoco, mujoco-stiff)");
  const std::string heavy = Write("negative", ".json", R"({"chassis_mass_kg": -1})");
  ExpectBadInput(RunKinetune("evaluate " + kKanayama + " --plant " + heavy),
                 "chassis_mass_kg = -1; must be a finite number > 0");
  const std::string unknown = Write("unknown", ".json", R"({"mass_kg": 4})");
  ExpectBadInput(RunKinetune("evaluate " + kKanayama + " --plant " + unknown), "mass_kg");
  const std::string xml = Write("robot", ".xml", R"(<mujoco><worldbody><body name="chassis">
      <freejoint/><geom type="sphere" size="0.1"/></body></worldbody></mujoco>)");
  ExpectBadInput(RunKinetune("evaluate " + kKanayama + " --plant " + xml),
                 "right_actuator = \"right_wheel\"; must name an actuator of the MJCF");
  ExpectBadInput(RunKinetune("evaluate " + kKanayama + " --plant mujoco --gradient"),
                 "--gradient and --plant");
  ExpectBadInput(RunKinetune("evaluate " + kKanayama + " --plant mujoco --integrator exact_zoh"),
                 "--integrator and --plant");
  const std::string csv = test_support::TestTempPath("none").string() + ".csv";
  ExpectBadInput(RunKinetune("simulate " + kKanayama + " --plant " + heavy + " --output " + csv),
                 "chassis_mass_kg = -1");
  EXPECT_FALSE(std::filesystem::exists(csv)) << "half-written output";
}

}  // namespace
}  // namespace kinetune

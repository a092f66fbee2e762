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

// ---- robustness --plant ---------------------------------------------------------------------

// A controller file of Kanayama's untuned law on a short paper circle (a plant run of 126 steps
// costs about 0.4 s; 8 steps cost 30 ms).
std::string ShortController(const std::string& stem, int horizon, int horizon_steps = 0) {
  nlohmann::json c = {{"extends", "paper-circle"},
                      {"name", "short-circle"},
                      {"horizon", horizon},
                      {"controller", {{"type", "kanayama"}, {"gain_bound", 10}}}};
  if (horizon_steps > 0) c["controller"]["receding_horizon"] = {{"steps", horizon_steps}};
  return Write(stem, ".json",
               nlohmann::json{{"case", c}, {"weights", {1.0, 4.0, 2.0}}}.dump());
}

nlohmann::json ReadJson(const std::string& path) { return nlohmann::json::parse(ReadFile(path)); }

TEST(PlantRobustness, SameBitsWhateverTheThreadsAndTheNominalRunIsEvaluates) {
  const std::string controller = ShortController("rob-short", 8);
  const std::string out = test_support::TestTempPath("rob-plant").string();
  const std::string common = "robustness " + controller + " --plant mujoco --samples 3 -q "
                             "--no-figures --force -o ";
  const test_support::CliResult one = RunKinetune(common + out + "-1 --jobs 1");
  ASSERT_EQ(one.status, 0) << one.out;
  const test_support::CliResult two = RunKinetune(common + out + "-2 --jobs 2");
  ASSERT_EQ(two.status, 0) << two.out;
  const std::string runs = ReadFile(out + "-1/runs.csv");
  EXPECT_EQ(runs, ReadFile(out + "-2/runs.csv"));
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 1 + 3);
  const nlohmann::json json = ReadJson(out + "-1/robustness.json");
  EXPECT_EQ(json["plant"]["name"], "mujoco");
  EXPECT_EQ(json["options"]["plant_spreads"]["tyre_friction"]["text"], "30%");
  // The unperturbed run is `evaluate --plant`'s rollout, bit for bit; the model's J beside it.
  const nlohmann::json plant = nlohmann::json::parse(
      RunKinetune("evaluate --weights " + controller + " --plant mujoco").out);
  const nlohmann::json model =
      nlohmann::json::parse(RunKinetune("evaluate --weights " + controller).out);
  EXPECT_EQ(json["paths"][0]["nominal_J"], plant["J"]);
  EXPECT_EQ(json["paths"][0]["model_J"], model["J"]);
  EXPECT_NE(plant["J"], model["J"]);
  EXPECT_NE(json["overall"]["median_J"], plant["J"]);
}

TEST(PlantRobustness, ThePlantsOwnSpreadsMoveJAndNothingElseDoes) {
  // Every perturbation off: each sample's plant is generated again from its draws, and is the
  // nominal plant, bit for bit. Then the friction alone, then the mass alone, move J.
  const std::string controller = ShortController("rob-spreads", 8);
  const std::string out = test_support::TestTempPath("rob-spread").string();
  const std::string off = "robustness " + controller + " --plant mujoco --samples 2 -q "
                          "--no-figures --force --position-offset 0 --heading-offset 0 "
                          "--axle-error 0 --wheel-radius-error 0 --pose-noise-position 0 "
                          "--pose-noise-heading 0 --wheel-noise 0 --chassis-mass-spread 0 "
                          "--servo-time-constant-spread 0 --torque-limit-spread 0 ";
  const test_support::CliResult none = RunKinetune(off + "--friction-spread 0 -o " + out + "-0");
  ASSERT_EQ(none.status, 0) << none.out;
  const nlohmann::json nominal = ReadJson(out + "-0/robustness.json");
  EXPECT_EQ(nominal["paths"][0]["worst_J"], nominal["paths"][0]["nominal_J"]);
  EXPECT_EQ(nominal["paths"][0]["median_J"], nominal["paths"][0]["nominal_J"]);
  // Tyre friction down to 0.1 of 1 at most (absolute spread 0.9): the wheels slip.
  const test_support::CliResult slippery =
      RunKinetune(off + "--friction-spread 0.9 -o " + out + "-f");
  ASSERT_EQ(slippery.status, 0) << slippery.out;
  const nlohmann::json f = ReadJson(out + "-f/robustness.json");
  EXPECT_NE(f["paths"][0]["worst_J"], f["paths"][0]["nominal_J"]);
  EXPECT_EQ(f["paths"][0]["nominal_J"], nominal["paths"][0]["nominal_J"]);
  EXPECT_EQ(f["options"]["plant_spreads"]["tyre_friction"]["relative"], false);
}

TEST(PlantRobustness, BadSpreadsAndUnperturbableRobotsAreOneLineAndExitTwo) {
  const std::string controller = ShortController("rob-bad", 8);
  const std::string out = test_support::TestTempPath("rob-bad-out").string();
  const std::string rob = "robustness " + controller + " -q --samples 1 -o " + out + " ";
  ExpectBadInput(RunKinetune(rob + "--plant mujoco --friction-spread 200%"),
                 "--friction-spread = 200%; must be a relative spread in [0%, 90%]");
  ExpectBadInput(RunKinetune(rob + "--plant mujoco --chassis-mass-spread 5"),
                 "--chassis-mass-spread = 5; must keep the plant possible at both ends: "
                 "PlantConfig::chassis_mass_kg = -0.40000000000000036");
  ExpectBadInput(RunKinetune(rob + "--friction-spread 10%"), "need --plant");
  const std::string xml = Write("rob-robot", ".xml",
                                toolbox::RobotMjcf(models::DiffDriveParams{},
                                                   toolbox::PresetPlant("mujoco")));
  ExpectBadInput(RunKinetune(rob + "--plant " + xml + " --axle-error 0.05"),
                 "a user's MJCF file cannot be perturbed");
  ExpectBadInput(RunKinetune(rob + "--plant " + xml + " --torque-limit-spread 10%"),
                 "a user's MJCF file cannot be perturbed");
  EXPECT_FALSE(std::filesystem::exists(out)) << "half-written output";
  // Unperturbed, the user's file runs: the robot it is, with the start and noise perturbed.
  const test_support::CliResult user = RunKinetune(rob + "--plant " + xml + " --no-figures");
  EXPECT_EQ(user.status, 0) << user.out;
}

// ---- design --plant ----------------------------------------------------------------------

// A suite design's validation cases are judged on the plant too: each one's J on the plant in
// controller.json and the report, as `evaluate --plant` of that case measures it.
TEST(PlantDesign, ValidationCasesAreJudgedOnThePlantToo) {
  const nlohmann::json suite = {{"name", "train"}, {"seed", 3},
                                {"counts", {{"circle", 1}, {"straight", 1}}},
                                {"horizon_s", {10, 12}},
                                {"case", {{"extends", "paper-circle"},
                                          {"controller", {{"type", "kanayama"}}}}}};
  nlohmann::json validation = suite;
  validation["name"] = "held-out";
  validation["seed"] = 4;
  const std::string design = Write(
      "plant-validation", ".json",
      nlohmann::json{{"name", "plant-validation"}, {"suite", suite},
                     {"validation_suite", validation}, {"budget", 60}, {"seed", 1},
                     {"solver", {{"name", "cfa_abc"}, {"options", {{"preset", "paper"}}}}}}
          .dump());
  const std::string out = test_support::TestTempPath("plant-validation-out").string();
  const test_support::CliResult r = RunKinetune("design " + design + " --plant mujoco -q "
                                                "--no-figures --no-bound --force -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json controller = ReadJson(out + "/controller.json");
  ASSERT_EQ(controller["validation"].size(), 2u);
  for (const nlohmann::json& v : controller["validation"]) {
    ASSERT_TRUE(v.contains("plant")) << v.dump();
    const std::string case_file = Write("plant-validation-case", ".json", v["config"].dump());
    const nlohmann::json evaluated = nlohmann::json::parse(
        RunKinetune("evaluate --case " + case_file + " --weights " + out +
                    "/controller.json --plant mujoco").out);
    EXPECT_EQ(v["plant"]["J"], evaluated["J"]) << v["name"];
  }
  const std::string report = ReadFile(out + "/report.md");
  EXPECT_NE(report.find("wheel-speed rate RMS (m/s) | J on the plant `mujoco` |"),
            std::string::npos);
}

TEST(PlantDesign, TheReportAndControllerJsonShowEachCasesJOnThePlant) {
  // Kanayama's law on two short circles (different starts), 150 evaluations: each case's J on
  // the plant beside the model's, as `evaluate --plant` measures it, bit for bit.
  nlohmann::json cases = nlohmann::json::array();
  for (const double x : {0.0, 0.3}) {
    cases.push_back({{"case",
                      {{"extends", "paper-circle"},
                       {"name", "short-" + std::to_string(cases.size())},
                       {"horizon", 8},
                       {"initial_pose", {{"x_m", 1.1 + x}}},
                       {"controller", {{"type", "kanayama"}, {"gain_bound", 10}}}}},
                     {"weight", 1.0 + cases.size()}});
  }
  const std::string design = Write(
      "plant-design", ".json",
      nlohmann::json{{"name", "plant-design"}, {"cases", cases}, {"budget", 150}, {"seed", 1},
                     {"solver", {{"name", "cfa_abc"}, {"options", {{"preset", "paper"}}}}}}
          .dump());
  const std::string out = test_support::TestTempPath("plant-design-out").string();
  const test_support::CliResult r = RunKinetune("design " + design + " --plant mujoco -q "
                                                "--no-figures --no-bound --force -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("on the plant mujoco: J = "), std::string::npos) << r.out;
  const nlohmann::json controller = ReadJson(out + "/controller.json");
  ASSERT_TRUE(controller.contains("plant")) << controller.dump();
  const nlohmann::json& plant = controller["plant"];
  EXPECT_EQ(plant["name"], "mujoco");
  EXPECT_EQ(plant["config"]["chassis_mass_kg"], 4.6);
  ASSERT_EQ(plant["cases"].size(), 2u);
  const nlohmann::json evaluated = nlohmann::json::parse(
      RunKinetune("evaluate --weights " + out + "/controller.json --plant mujoco").out);
  double weighted = 0;
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(plant["cases"][i]["J"], evaluated["cases"][i]["metrics"]["J"]) << i;
    EXPECT_NE(plant["cases"][i]["J"], controller["cases"][i]["metrics"]["J"]) << i;
    weighted += (1.0 + i) * plant["cases"][i]["J"].get<double>();
  }
  EXPECT_DOUBLE_EQ(plant["J"].get<double>(), weighted / 3);
  const std::string report = ReadFile(out + "/report.md");
  EXPECT_NE(report.find("| J on the plant `mujoco` (weighted mean of the cases') | "),
            std::string::npos);
  EXPECT_NE(report.find("| plant: largest wheel slip (m/s) | "), std::string::npos);
  // A bad plant is refused before the design runs: exit 2, one line, no folder.
  const std::string none = test_support::TestTempPath("plant-design-none").string();
  ExpectBadInput(RunKinetune("design " + design + " --plant bullet -q -o " + none),
                 "plant 'bullet': not a preset");
  EXPECT_FALSE(std::filesystem::exists(none));
}

// ---- a receding horizon on a plant it cannot model --------------------------------------

TEST(PlantCli, AHorizonOnARobotOfAnotherGeometryIsRefused) {
  // The horizon predicts with the case's robot (the paper's: axle 0.36 m, wheels of radius
  // 0.05 m); a user's MJCF robot with 4 % larger wheels is another robot.
  const models::DiffDriveParams robot;
  models::DiffDriveParams bigger = robot;
  bigger.wheel_radius_m *= 1.04;
  const toolbox::PlantConfig preset = toolbox::PresetPlant("mujoco");
  const std::string other = Write("bigger", ".xml", toolbox::RobotMjcf(bigger, preset));
  const std::string same = Write("same", ".xml", toolbox::RobotMjcf(robot, preset));
  models::DiffDriveParams wider = robot;
  wider.axle_length_m *= 1.01;
  const std::string apart = Write("wider", ".xml", toolbox::RobotMjcf(wider, preset));
  const std::string horizon = ShortController("horizon", 6, 3);
  const std::string plain = ShortController("plain", 6);
  const std::string eval = "evaluate --weights ";
  ExpectBadInput(RunKinetune(eval + horizon + " --plant " + other),
                 "receding_horizon predicts with the case's wheel_radius_m = ");
  ExpectBadInput(RunKinetune(eval + horizon + " --plant " + apart),
                 "receding_horizon predicts with the case's axle_length_m = 0.36; the plant's "
                 "wheels are 0.3636 m apart");
  const std::string csv = test_support::TestTempPath("horizon-series").string() + ".csv";
  ExpectBadInput(RunKinetune("simulate --weights " + horizon + " --plant " + other +
                             " --output " + csv),
                 "receding_horizon");
  EXPECT_FALSE(std::filesystem::exists(csv)) << "half-written output";
  // Without a horizon the same robot runs (a controller meets the robot it meets); with the
  // case's own geometry the horizon runs, and so does the generated plant.
  EXPECT_EQ(RunKinetune(eval + plain + " --plant " + other).status, 0);
  EXPECT_EQ(RunKinetune(eval + horizon + " --plant " + same).status, 0);
  EXPECT_EQ(RunKinetune(eval + horizon + " --plant mujoco").status, 0);
}

}  // namespace
}  // namespace kinetune

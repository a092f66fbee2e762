// Design configs: presets, the shipped example files, strict reading with field-path errors.

#include "kinetune/toolbox/config/design_config.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/temp_path.h"

namespace kinetune::toolbox {
namespace {

DesignConfig Parse(const std::string& text, const std::string& base_dir = ".") {
  return ParseDesignConfig(nlohmann::json::parse(text), "d.json", base_dir);
}

// The message of the ConfigError that `text` raises ("" when it raises none).
std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(DesignConfig, PresetsAreThePapersCases) {
  for (const std::string& name : DesignPresetNames()) {
    if (name == "general" || name == "general-2hz") continue;  // below
    const DesignConfig d = PresetDesign(name);
    EXPECT_EQ(d.name, name);
    EXPECT_EQ(d.solver, "cfa_abc");
    ASSERT_EQ(d.cases.size(), 1u);
    const std::string case_name =
        name.rfind("paper-circle", 0) == 0 ? "paper-circle" : "paper-lemniscate";
    EXPECT_EQ(d.cases[0].config.ToJson(), PresetCase(case_name).ToJson()) << name;
    const bool kinetune = name.find("kinetune") != std::string::npos;
    EXPECT_EQ(std::get<std::string>(d.solver_options.at("preset")),
              kinetune ? "kinetune" : "paper");
  }
  EXPECT_THROW(PresetDesign("paper-square"), ConfigError);
}

TEST(DesignConfig, TheGeneralDesignTrainsOnASuiteAndValidatesOnAnother) {
  const DesignConfig d = PresetDesign("general");
  EXPECT_EQ(d.name, "general");
  ASSERT_TRUE(d.suite.has_value());
  ASSERT_TRUE(d.validation_suite.has_value());
  EXPECT_NE(d.suite->seed, d.validation_suite->seed);
  EXPECT_EQ(d.cases.size(), 48u);
  EXPECT_EQ(d.validation_cases.size(), 20u);
  // One structure, limits and objective for every training and validation case.
  const CaseConfig& first = d.cases.front().config;
  EXPECT_EQ(first.controller.Get<MlpKind>().output, models::ControllerOutput::kFeedforwardTwist);
  EXPECT_EQ(first.actuators.max_wheel_speed_mps, 0.5);
  // Designed at a robot's rate on its continuous kinematics, behind servos that lag, each path
  // weighted against Kanayama's law tuned on it.
  EXPECT_EQ(first.timing.dt_s, 0.1);
  EXPECT_EQ(first.integrator, "exact_zoh");
  EXPECT_GT(first.actuators.servo_time_constant_s, 0.0);
  EXPECT_EQ(d.suite->case_weights, "kanayama");
  // The network runs under a receding horizon 3 s long over the servo-lagged model; the design
  // trains the network alone (docs/receding-horizon.md).
  EXPECT_EQ(first.controller.receding_horizon.steps, 30);
  EXPECT_GT(first.actuators.servo_time_constant_s, 0.0);
  // Its open-loop bounds would cost more than the design (40 s of CPU a case at 10 Hz).
  EXPECT_FALSE(d.open_loop_bound);
  EXPECT_TRUE(PresetDesign("general-2hz").open_loop_bound);
  EXPECT_TRUE(ParseDesignConfig({{"extends", "general"}, {"open_loop_bound", true}}, "d.json")
                  .open_loop_bound);
  EXPECT_NE(ErrorOf(R"({"case": "paper-circle", "open_loop_bound": "no"})").find("open_loop_bound"),
            std::string::npos);
  for (const auto& c : d.validation_cases) {
    EXPECT_EQ(c.controller.Get<MlpKind>().NumParameters(),
              first.controller.Get<MlpKind>().NumParameters());
    EXPECT_EQ(c.actuators.max_wheel_speed_mps, first.actuators.max_wheel_speed_mps);
  }
  // Its JSON (what show-design prints and controller.json records) reads back to it.
  const DesignConfig again = ParseDesignConfig(d.ToJson(), "general.json");
  ASSERT_EQ(again.cases.size(), d.cases.size());
  EXPECT_EQ(again.cases.back().config.ToJson(), d.cases.back().config.ToJson());
}

TEST(DesignConfig, ShippedExamplesLoad) {
  const std::filesystem::path dir = std::filesystem::path(KINETUNE_SOURCE_DIR) / "examples/designs";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    DesignConfig d;
    try {
      d = LoadDesignConfig(entry.path().string());
    } catch (const ConfigError& e) {
      // Only a solver of an optional component that was not built may be missing.
      const std::string message = e.what();
      EXPECT_TRUE(message.find("unknown solver 'ceres'") != std::string::npos ||
                  message.find("unknown solver 'ipopt'") != std::string::npos ||
                  message.find("unknown solver 'cfa_abc_then_") != std::string::npos ||
                  message.find("unknown solver 'pagmo_") != std::string::npos ||
                  message.find("\"cvode\"") != std::string::npos)
          << entry.path() << ": " << message;
      continue;
    }
    EXPECT_EQ(d.name, entry.path().stem().string());
    EXPECT_EQ(d.output, "out/" + d.name);
    EXPECT_EQ(d.seed, std::optional<std::uint64_t>(1));
  }
  EXPECT_GE(files, 4);  // both paper cases, paper and kinetune presets
  const DesignConfig both = LoadDesignConfig((dir / "both-paths-kinetune.json").string());
  ASSERT_EQ(both.cases.size(), 2u);
  EXPECT_EQ(both.cases[1].config.name, "paper-lemniscate");
}

TEST(DesignConfig, SeedAndBudgetReachTheSolverOptions) {
  const DesignConfig d = Parse(R"({"case": "paper-circle", "seed": 42, "budget": 300,
                                   "solver": {"name": "abc", "options": {"parallel": false}}})");
  const solvers::OptionMap m = d.SolverOptionMap();
  EXPECT_EQ(std::get<double>(m.at("seed")), 42.0);
  EXPECT_EQ(std::get<double>(m.at("max_evaluations")), 300.0);
  EXPECT_EQ(std::get<bool>(m.at("parallel")), false);
  EXPECT_EQ(d.solver, "abc");
}

TEST(DesignConfig, RoundTripsThroughJson) {
  const DesignConfig d = Parse(R"({"name": "mix", "seed": 7, "budget": 1000,
      "cases": [{"case": "paper-circle", "weight": 2}, {"case": "paper-lemniscate"}],
      "solver": {"name": "cfa_abc", "options": {"preset": "kinetune", "cfa.gamma": 5}},
      "integrator": "exact_zoh", "output": "out/mix"})");
  EXPECT_EQ(d.cases[0].config.integrator, "exact_zoh");
  EXPECT_EQ(d.cases[1].config.integrator, "exact_zoh");
  EXPECT_EQ(d.cases[0].weight, 2.0);
  const DesignConfig again = ParseDesignConfig(d.ToJson(), "again");
  EXPECT_EQ(again.ToJson(), d.ToJson());
}

TEST(DesignConfig, ExtendsAPreset) {
  const DesignConfig d = Parse(R"({"extends": "paper-lemniscate-cfa-abc", "seed": 3})");
  EXPECT_EQ(d.name, "paper-lemniscate-cfa-abc");
  EXPECT_EQ(d.cases[0].config.name, "paper-lemniscate");
  EXPECT_EQ(d.seed, std::optional<std::uint64_t>(3));
}

TEST(DesignConfig, CaseFilesAreRelativeToTheDesignFile) {
  const auto dir = kinetune::test_support::TestTempPath("kinetune-design-config-test");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "slow.json")
      << R"({"extends": "paper-circle", "name": "slow", "dt_s": 0.25})";
  std::ofstream(dir / "design.json") << R"({"case": "slow.json"})";
  const DesignConfig d = LoadDesignConfig((dir / "design.json").string());
  EXPECT_EQ(d.cases[0].config.name, "slow");
  EXPECT_EQ(d.cases[0].config.timing.dt_s, 0.25);
  std::filesystem::remove_all(dir);
}

struct BadField {
  const char* json;
  const char* message;  // must appear in the error
};

class DesignConfigErrors : public ::testing::TestWithParam<BadField> {};

TEST_P(DesignConfigErrors, NameTheFieldAndTheRule) {
  const std::string error = ErrorOf(GetParam().json);
  EXPECT_NE(error.find(GetParam().message), std::string::npos)
      << "config: " << GetParam().json << "\nerror: " << error;
  EXPECT_EQ(error.rfind("d.json", 0), 0u) << error;  // the source comes first
}

INSTANTIATE_TEST_SUITE_P(
    Fields, DesignConfigErrors,
    ::testing::Values(
        BadField{R"({"case": "paper-circle", "bogus": 1})",
                 "d.json: bogus is not a known field; allowed here: extends, name, case"},
        BadField{R"({})", "case = (missing); must be a case preset name"},
        BadField{R"({"case": 3})", "case = 3; must be a case preset name (paper-circle, "
                                   "paper-lemniscate), the path of a case file, or a case "
                                   "object"},
        BadField{R"({"case": "no-such-case.json"})",
                 "case = \"no-such-case.json\"; must be a case preset name (paper-circle, "
                 "paper-lemniscate) or the path of a readable case file"},
        BadField{R"({"case": {"extends": "paper-circle", "dt_s": -1}})",
                 "d.json (case): dt_s = -1; must be a finite number > 0"},
        BadField{R"({"case": "paper-circle", "cases": []})",
                 "one of \"case\", \"cases\" or \"suite\", not several"},
        BadField{R"({"cases": []})", "cases = []; must be a non-empty list"},
        BadField{R"({"cases": [{"case": "paper-circle", "weight": 0}]})",
                 "cases[0].weight = 0; must be a finite number > 0"},
        BadField{R"({"cases": [{"case": "paper-circle", "w": 1}]})",
                 "cases[0].w is not a known field; allowed here: case, weight"},
        BadField{R"({"cases": [{"weight": 1}]})", "cases[0].case = (missing)"},
        BadField{R"({"cases": ["paper-circle"]})", "cases[0] is string; must be an object"},
        BadField{R"({"cases": [{"case": "paper-circle"},
                               {"case": {"extends": "paper-circle", "name": "small",
                                         "controller": {"hidden_size": 5}}}]})",
                 "cases[1] ('small') has 57 controller parameters; cases[0] ('paper-circle') "
                 "has 189"},
        BadField{R"({"case": "paper-circle", "solver": "cfa_abc"})",
                 "solver = \"cfa_abc\"; must be an object"},
        BadField{R"({"case": "paper-circle", "solver": {"options": {}}})",
                 "solver.name = (missing); must be a string (required)"},
        BadField{R"({"case": "paper-circle", "solver": {"name": "pso"}})",
                 // The list goes on with whatever optional adapters were linked.
                 "solver.name = \"pso\"; must be one of: abc, "},
        BadField{R"({"case": "paper-circle", "solver": {"name": "abc", "opts": {}}})",
                 "solver.opts is not a known field; allowed here: name, options"},
        BadField{R"({"case": "paper-circle", "solver": {"name": "abc", "options": []}})",
                 "solver.options = []; must be an object"},
        BadField{R"({"case": "paper-circle",
                     "solver": {"name": "cfa_abc", "options": {"cfa.gamma": [1]}}})",
                 "solver.options.cfa.gamma = [1]; must be true, false, a number or a string"},
        BadField{R"({"case": "paper-circle",
                     "solver": {"name": "firefly", "options": {"gamma": -1}}})",
                 "d.json: solver.options: FireflyOptions::gamma = -1; must be > 0"},
        BadField{R"({"case": "paper-circle",
                     "solver": {"name": "cfa_abc", "options": {"bogus": 1}}})",
                 "solver.options: CfaAbcOptions: unknown option 'bogus'; valid options:"},
        BadField{R"({"case": "paper-circle",
                     "solver": {"name": "cfa_abc", "options": {"preset": "fast"}}})",
                 "solver.options: solver 'cfa_abc': preset \"fast\"; valid presets: kinetune, "
                 "paper"},
        BadField{R"({"case": "paper-circle", "solver": {"name": "abc",
                     "options": {"seed": 3}}})",
                 "solver.options.seed is not allowed here; set the seed with the design's "
                 "\"seed\" field"},
        BadField{R"({"case": "paper-circle", "solver": {"name": "abc",
                     "options": {"max_evaluations": 3}}})",
                 "solver.options.max_evaluations is not allowed here; set the budget with the "
                 "design's \"budget\" field"},
        BadField{R"({"case": "paper-circle", "seed": -1})",
                 "seed = -1; must be a whole number in [0, 2^53]"},
        BadField{R"({"case": "paper-circle", "seed": 1.5})",
                 "seed = 1.5; must be a whole number in [0, 2^53]"},
        BadField{R"({"case": "paper-circle", "budget": "many"})",
                 "budget = \"many\"; must be a whole number of objective evaluations"},
        BadField{R"({"case": "paper-circle", "integrator": "rk4"})",
                 "integrator = \"rk4\"; must be one of: euler"},
        BadField{R"({"case": "paper-circle", "output": ""})",
                 "output = \"\"; must be a non-empty folder path"},
        BadField{R"({"case": "paper-circle", "name": ""})",
                 "name = \"\"; must be a non-empty string"},
        BadField{R"({"extends": "paper-square"})",
                 "design \"paper-square\" is not a preset; valid presets: paper-circle-cfa-abc"}));

TEST(DesignConfig, NonObjectDocumentIsAnError) {
  EXPECT_THROW(ParseDesignConfig(nlohmann::json::array(), "d.json"), ConfigError);
  EXPECT_THROW(LoadDesignConfig("/no/such/design.json"), ConfigError);
}

}  // namespace
}  // namespace kinetune::toolbox

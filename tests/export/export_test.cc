// `kinetune export`: its errors (one line naming the input, exit 2, nothing written), its
// folder (replaced only with --force and only when it is an export folder), and what the
// exported files promise: no allocation, no header beyond <math.h> / <cmath> (and <cstring>
// for the C++ exp kernel), the state the controller needs and no more, the provenance.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <variant>
#include <string>
#include <vector>

#include "faults/cli_harness.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/controllers/controller_kinds.h"
#include "kinetune/toolbox/export/code_dialect.h"
#include "kinetune/toolbox/export/controller_files.h"
#include "kinetune/toolbox/export/export_source.h"

namespace kinetune::toolbox {
namespace {

using faults::Kinetune;
using faults::ReadText;

const std::string kTestVector = KINETUNE_SOURCE_DIR "/examples/weights/reference-test-vector.txt";

class ExportCli : public faults::FaultTest {
 protected:
  // A controller.json as `kinetune design` writes it, for the paper's circle case.
  std::string ControllerJson(const std::vector<double>& weights) const {
    nlohmann::json j;
    j["kinetune_version"] = "0.1.0";
    j["design"] = "a-design";
    j["weights"] = weights;
    j["J"] = 0.0123;
    j["case"] = PresetCase("paper-circle").ToJson();
    j["solver"] = {{"name", "cfa_abc"}, {"options", nlohmann::json::object()}};
    j["seed"] = 7;
    j["evaluations"] = 300;
    j["termination"] = "budget";
    Write("controller.json", j.dump(2));
    return Path("controller.json");
  }
};

// Every error is one line, exit 2, and leaves no folder behind.
void ExpectBadInput(const faults::CliResult& r, const std::string& message,
                    const std::string& folder) {
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(std::filesystem::exists(folder)) << folder;
}

// Every registered controller kind has an end-to-end export check (tests/export/CMakeLists.txt's
// export_kinds: "<kind>" or "<kind>-<variant>", with '-' for the name's '_').
TEST(ExportKinds, EveryRegisteredKindHasAnEndToEndCheck) {
  std::vector<std::string> checks;
  std::stringstream list(KINETUNE_EXPORT_KINDS);
  for (std::string item; std::getline(list, item, ',');) checks.push_back(item);
  for (std::string kind : ControllerKindNames()) {
    std::replace(kind.begin(), kind.end(), '_', '-');
    const bool checked = std::any_of(checks.begin(), checks.end(), [&](const std::string& c) {
      return c == kind || c.rfind(kind + "-", 0) == 0;
    });
    EXPECT_TRUE(checked) << kind << " has no export.closed_loop check";
  }
}

// A kind with configurable inputs (its own, or its network's; found by the fields' names) has
// an end-to-end check of the error ahead (ex_ahead, ey_ahead, eth_ahead), whose exported step
// takes the error to the sample ahead from its caller.
TEST(ExportKinds, EveryKindWithInputsHasAnErrorAheadCheck) {
  std::vector<std::string> checks;
  std::stringstream list(KINETUNE_EXPORT_KINDS);
  for (std::string item; std::getline(list, item, ',');) checks.push_back(item);
  int kinds_with_inputs = 0;
  for (const std::string& name : ControllerKindNames()) {
    const bool has_inputs = std::visit(
        [](const auto& k) {
          return requires { k.inputs; } || requires { k.network.inputs; };
        },
        ControllerKindNamed(name));
    if (!has_inputs) continue;
    ++kinds_with_inputs;
    std::string kind = name;
    std::replace(kind.begin(), kind.end(), '_', '-');
    const bool checked = std::any_of(checks.begin(), checks.end(), [&](const std::string& c) {
      return c.rfind(kind + "-error-ahead", 0) == 0;
    });
    EXPECT_TRUE(checked) << kind << " has no export.closed_loop check of the error ahead";
  }
  EXPECT_GE(kinds_with_inputs, 3);
}

TEST_F(ExportCli, WritesTheFilesOfEachLanguage) {
  const auto c =
      Kinetune("export " + kTestVector + " --case paper-circle --language c -o " + Path("c"));
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_EQ(Entries("c"), (std::vector<std::string>{"kt_controller.c", "kt_controller.h"}));
  const auto cpp =
      Kinetune("export " + kTestVector +
               " --case paper-circle --language cpp --precision float -o " + Path("cpp"));
  ASSERT_EQ(cpp.status, 0) << cpp.out;
  EXPECT_EQ(Entries("cpp"), (std::vector<std::string>{"kt_controller.hpp"}));
  EXPECT_NE(ReadText(Path("cpp/kt_controller.hpp")).find("typedef float kt_real;"),
            std::string::npos);
}

TEST_F(ExportCli, BadOptionsNameTheOption) {
  ExpectBadInput(
      Kinetune("export " + kTestVector + " --case paper-circle --language rust -o " + Path("out")),
      "--language = \"rust\"; must be one of: c, cpp", Path("out"));
  ExpectBadInput(Kinetune("export " + kTestVector +
                          " --case paper-circle --language c --precision half -o " + Path("out")),
                 "--precision = \"half\"; must be one of: double, float", Path("out"));
  const auto missing = Kinetune("export " + kTestVector + " --case paper-circle -o " + Path("out"));
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("--language"), std::string::npos) << missing.out;
}

TEST_F(ExportCli, BadWeightsNameTheFileAndTheEntry) {
  ExpectBadInput(Kinetune("export " + kTestVector + " --language c -o " + Path("out")),
                 "--case is required: '" + kTestVector + "' is not a controller JSON", Path("out"));
  Write("short.txt", "0.1 0.2 0.3\n");
  ExpectBadInput(Kinetune("export " + Path("short.txt") + " --case paper-circle --language c -o " +
                          Path("out")),
                 "holds 3 numbers; the mlp controller of case 'paper-circle' needs 189",
                 Path("out"));
  std::string text;
  for (int i = 0; i < 189; ++i) text += i == 5 ? "nan\n" : "0.1\n";
  Write("nan.txt", text);
  ExpectBadInput(
      Kinetune("export " + Path("nan.txt") + " --case paper-circle --language c -o " + Path("out")),
      "weights[5] = nan; an exported controller needs finite numbers", Path("out"));
  std::vector<double> weights(189, 0.1);
  weights[5] = 1e300;
  const std::string big = ControllerJson(weights);
  ExpectBadInput(Kinetune("export " + big + " --language c --precision float -o " + Path("out")),
                 "weights[5] = 1e+300 does not fit a float; export with --precision double",
                 Path("out"));
  EXPECT_EQ(Kinetune("export " + big + " --language c -o " + Path("out")).status, 0);
}

TEST_F(ExportCli, AWeightedDesignExportsOnlyWhenItsCasesShareTheController) {
  nlohmann::json j;
  j["weights"] = std::vector<double>(189, 0.1);
  nlohmann::json kanayama = PresetCase("paper-lemniscate").ToJson();
  kanayama["name"] = "lemniscate-kanayama";
  kanayama["controller"] = {{"type", "kanayama"}, {"gain_bound", 10}};
  j["cases"] = {{{"config", PresetCase("paper-circle").ToJson()}, {"weight", 1}},
                {{"config", kanayama}, {"weight", 1}}};
  Write("two.json", j.dump());
  ExpectBadInput(Kinetune("export " + Path("two.json") + " --language c -o " + Path("out")),
                 "cases[1] ('lemniscate-kanayama') differs from cases[0] ('paper-circle')",
                 Path("out"));
  j["cases"][1]["config"] = PresetCase("paper-lemniscate").ToJson();
  Write("two.json", j.dump());
  ASSERT_EQ(Kinetune("export " + Path("two.json") + " --language c -o " + Path("out")).status, 0);
  EXPECT_NE(ReadText(Path("out/kt_controller.h")).find("case:     paper-circle, paper-lemniscate"),
            std::string::npos);
}

TEST_F(ExportCli, AnExistingFolderIsReplacedOnlyWithForceAndOnlyIfAnExport) {
  const std::string args = "export " + kTestVector + " --case paper-circle --language c -o ";
  ASSERT_EQ(Kinetune(args + Path("out")).status, 0);
  const auto again = Kinetune(args + Path("out"));
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.out.find("exists; choose another one or pass --force to replace it"),
            std::string::npos)
      << again.out;
  // --force replaces an export folder whole: the C++ export has no kt_controller.c.
  ASSERT_EQ(Kinetune("export " + kTestVector + " --case paper-circle --language cpp --force -o " +
                     Path("out"))
                .status,
            0);
  EXPECT_EQ(Entries("out"), (std::vector<std::string>{"kt_controller.hpp"}));
  // Never anything else, and no temporary folder is left.
  Write("notes.txt", "mine");
  std::filesystem::create_directories(Path("mine"));
  Write("mine/notes.txt", "mine");
  const auto refused = Kinetune(args + Path("mine") + " --force");
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.out.find("is not a kinetune export folder (no kt_controller.h or "
                             "kt_controller.hpp); --force replaces only export folders"),
            std::string::npos)
      << refused.out;
  EXPECT_EQ(Entries(), (std::vector<std::string>{"mine", "notes.txt", "out"}));
}

// The files of every controller kind, read as text.
std::string Files(const CaseConfig& config, const std::vector<double>& parameters,
                  ExportOptions options) {
  ExportSource source;
  source.config = config;
  source.cases = {config.name};
  source.parameters = parameters;
  source.file = "weights.txt";
  std::string text;
  for (const ExportedFile& f : ControllerFiles(source, options)) text += f.text;
  return text;
}

TEST(ExportedFiles, AllocateNothingAndIncludeOnlyTheStandardMathHeader) {
  CaseConfig mlp = PresetCase("paper-circle");
  CaseConfig kanayama = mlp;
  kanayama.controller.kind = KanayamaKind{};
  for (ExportLanguage language : {ExportLanguage::kC, ExportLanguage::kCpp}) {
    for (ExportPrecision precision : {ExportPrecision::kDouble, ExportPrecision::kFloat}) {
      for (const auto& [config, n] : {std::pair{mlp, 189}, std::pair{kanayama, 3}}) {
        const std::string text = Files(config, std::vector<double>(n, 0.25), {language, precision});
        // No heap, and no state of its own: the caller owns kt_controller_state.
        for (const char* banned :
             {"malloc", "calloc", "realloc", "free(", "new ", "static kt_controller_state"}) {
          EXPECT_EQ(text.find(banned), std::string::npos) << banned;
        }
        std::vector<std::string> includes;
        for (std::size_t at = 0; (at = text.find("#include ", at)) != std::string::npos; ++at) {
          includes.push_back(text.substr(at + 9, text.find('\n', at) - at - 9));
        }
        const bool kernel =
            language == ExportLanguage::kCpp && precision == ExportPrecision::kDouble && n == 189;
        const std::vector<std::string> expected =
            language == ExportLanguage::kC
                ? std::vector<std::string>{"\"kt_controller.h\"", "<math.h>"}
            : kernel ? std::vector<std::string>{"<cmath>", "<cstring>"}
                     : std::vector<std::string>{"<cmath>"};
        EXPECT_EQ(includes, expected);
      }
    }
  }
}

TEST(ExportedFiles, KeepOnlyTheStateTheControllerReads) {
  CaseConfig config = PresetCase("paper-circle");
  const ExportOptions c{ExportLanguage::kC, ExportPrecision::kDouble};
  const std::string paper = Files(config, std::vector<double>(189, 0.25), c);
  EXPECT_NE(paper.find("kt_real ex_prev, ey_prev, eth_prev;"), std::string::npos);
  EXPECT_NE(paper.find("kt_real vr_prev, vl_prev;"), std::string::npos);
  EXPECT_NE(paper.find("(void)v_ref; /* not an input of this controller */"), std::string::npos);
  config.controller.kind = KanayamaKind{};
  const std::string kanayama = Files(config, {1, 4, 2}, c);
  EXPECT_EQ(kanayama.find("ex_prev"), std::string::npos);
  EXPECT_EQ(kanayama.find("vr_prev"), std::string::npos);
  EXPECT_EQ(kanayama.find("(void)"), std::string::npos);
  EXPECT_NE(kanayama.find("static const kt_real kt_kx = 1.0;"), std::string::npos);
}

// A case with a receding horizon exports it beside the controller: its own files,
// nothing allocated, no state of its own (every static is a constant or a function), the
// capacity and iteration cap of the case.
TEST(ExportedFiles, TheHorizonComesWithTheControllerAndKeepsNoStateOfItsOwn) {
  CaseConfig config = PresetCase("paper-circle");
  config.actuators.max_wheel_speed_mps = 0.5;
  config.controller.receding_horizon = {.steps = 12, .rate_weight = 2.0, .max_iterations = 7};
  for (ExportLanguage language : {ExportLanguage::kC, ExportLanguage::kCpp}) {
    for (ExportPrecision precision : {ExportPrecision::kDouble, ExportPrecision::kFloat}) {
      ExportSource source;
      source.config = config;
      source.cases = {config.name};
      source.parameters = std::vector<double>(189, 0.25);
      source.file = "weights.txt";
      std::vector<std::string> names;
      std::string horizon;
      for (const ExportedFile& f : ControllerFiles(source, {language, precision})) {
        names.push_back(f.name);
        if (f.name.starts_with("kt_horizon")) horizon += f.text;
      }
      EXPECT_EQ(names, language == ExportLanguage::kC
                           ? (std::vector<std::string>{"kt_controller.h", "kt_controller.c",
                                                       "kt_horizon.h", "kt_horizon.c"})
                           : (std::vector<std::string>{"kt_controller.hpp", "kt_horizon.hpp"}));
      for (const char* banned : {"malloc", "calloc", "realloc", "free(", "new ", "alloca("}) {
        EXPECT_EQ(horizon.find(banned), std::string::npos) << banned;
      }
      for (std::size_t at = 0; (at = horizon.find("static ", at)) != std::string::npos; ++at) {
        const std::string line = horizon.substr(at, horizon.find('\n', at) - at);
        EXPECT_TRUE(line.starts_with("static const ") || line.find('(') != std::string::npos)
            << line;
      }
      std::vector<std::string> includes;
      for (std::size_t at = 0; (at = horizon.find("#include ", at)) != std::string::npos; ++at) {
        includes.push_back(horizon.substr(at + 9, horizon.find('\n', at) - at - 9));
      }
      EXPECT_EQ(includes, language == ExportLanguage::kC
                              ? (std::vector<std::string>{"\"kt_controller.h\"",
                                                          "\"kt_horizon.h\"", "<math.h>"})
                              : (std::vector<std::string>{"<cmath>", "\"kt_controller.hpp\""}));
      EXPECT_NE(horizon.find("KT_HORIZON_STEPS = 12,"), std::string::npos);
      EXPECT_NE(horizon.find("KT_HORIZON_MAX_ITERATIONS = 7 "), std::string::npos);
      const std::string limit = precision == ExportPrecision::kFloat ? "0.5f;" : "0.5;";
      EXPECT_NE(horizon.find("kt_real kt_horizon_limit = " + limit), std::string::npos);
    }
  }
}

TEST_F(ExportCli, TheCommentSaysWhereTheControllerCameFrom) {
  ASSERT_EQ(Kinetune("export " + ControllerJson(std::vector<double>(189, 0.1)) +
                     " --language cpp -o " + Path("out"))
                .status,
            0);
  const std::string text = ReadText(Path("out/kt_controller.hpp"));
  for (const std::string& line :
       {"file:     " + Path("controller.json"), std::string("case:     paper-circle"),
        std::string(
            "          circle path, integrator euler, dt 0.5 s, 126 steps, reference lead 1"),
        std::string("design:   a-design, with kinetune 0.1.0"),
        std::string("solver:   cfa_abc, seed 7, 300 evaluations (budget)"),
        std::string("J:        0.0123 (eq. 38; open-loop bound not recorded)")}) {
    EXPECT_NE(text.find(" *   " + line + "\n"), std::string::npos) << line << "\n" << text;
  }
}

TEST(ExportedFiles, CommentsCannotBeClosedByTheirText) {
  EXPECT_EQ(CommentSafe("a*/b?\?/c\td"), "a* /b? ?/c d");  // "??/" would be a trigraph
}

}  // namespace
}  // namespace kinetune::toolbox

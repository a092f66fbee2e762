// The pagmo solvers through the `kinetune` CLI as a user runs it: a design, a bad option, and the
// shipped study variant (examples/studies/paper-optimisers-pagmo.json) shrunk to a smoke size.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/temp_path.h"

#include "kinetune/toolbox/study/study_results.h"

namespace {

using nlohmann::json;

int RunCli(const std::string& args, const std::string& log) {
  const std::string command = std::string(KINETUNE_CLI) + " " + args + " >" + log + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class PagmoCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = kinetune::test_support::TestTempPath("kinetune-pagmo-cli");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const json& j) const {
    std::ofstream(Path(name)) << j.dump(2);
  }
  std::filesystem::path dir_;
};

TEST_F(PagmoCli, DesignWithAPagmoSolverWritesTheController) {
  Write("design.json", {{"name", "pagmo-design"},
                        {"case", "paper-circle"},
                        {"solver", {{"name", "pagmo_de"}, {"options", {{"max_iterations", 0}}}}},
                        {"budget", 300},
                        {"seed", 3}});
  ASSERT_EQ(
      RunCli("design " + Path("design.json") + " --quiet --no-figures --output " + Path("out"),
             Path("log")),
      0)
      << ReadAll(Path("log"));
  const json controller = json::parse(ReadAll(Path("out/controller.json")));
  EXPECT_FALSE(controller.empty());
  EXPECT_NE(ReadAll(Path("out/report.md")).find("pagmo_de"), std::string::npos);
}

TEST_F(PagmoCli, BadPagmoOptionIsRefusedByNameAndWritesNothing) {
  Write("design.json", {{"name", "pagmo-bad"},
                        {"case", "paper-circle"},
                        {"solver", {{"name", "pagmo_pso"}, {"options", {{"neighb_type", 7}}}}},
                        {"budget", 300}});
  EXPECT_NE(
      RunCli("design " + Path("design.json") + " --quiet --no-figures --output " + Path("out"),
             Path("log")),
      0);
  const std::string log = ReadAll(Path("log"));
  EXPECT_NE(log.find("PagmoPsoOptions::neighb_type = 7; must be in [1, 4]"), std::string::npos)
      << log;
  EXPECT_FALSE(std::filesystem::exists(Path("out/controller.json")));
}

TEST_F(PagmoCli, ShippedPagmoStudyRunsAtSmokeSize) {
  std::ifstream in(std::string(KINETUNE_SOURCE_DIR) +
                   "/examples/studies/paper-optimisers-pagmo.json");
  json study = json::parse(in);
  study["seeds"] = 1;
  study["budget"] = 120;
  study["cases"] = json::array({"paper-circle"});
  Write("study.json", study);
  ASSERT_EQ(RunCli("study " + Path("study.json") + " --jobs 2 --quiet --no-report --output " +
                       Path("out"),
                   Path("log")),
            0)
      << ReadAll(Path("log"));
  std::set<std::string> solvers;
  for (const json& r :
       kinetune::toolbox::StudyResultsFile::ReadRecords(Path("out/results.jsonl"))) {
    EXPECT_EQ(r["evaluations"], 120) << r["label"];
    EXPECT_EQ(r["termination"], "budget_exhausted") << r["label"] << ": " << r["message"];
    solvers.insert(r["solver"].get<std::string>());
  }
  EXPECT_EQ(solvers.size(), 8u);  // seven pagmo solvers and cfa_abc
}

}  // namespace

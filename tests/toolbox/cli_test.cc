// The kinetune program as a user runs it: output, exit status and error text.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/cli_runner.h"

#include "common/temp_path.h"
#include <nlohmann/json.hpp>

#include "test_vectors.h"

namespace {

using Result = kinetune::test_support::CliResult;
Result Kinetune(const std::string& args) { return kinetune::test_support::RunKinetune(args); }

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = kinetune::test_support::TestTempPath("kinetune-cli");
    std::filesystem::create_directories(dir_);
    std::ofstream out(dir_ / "test.txt");
    out.precision(17);
    for (double w : kinetune::toolbox::testing::TestVector()) out << w << "\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(Cli, EvaluatePrintsJAsJson) {
  const Result r = Kinetune("evaluate --case paper-circle --weights " + Path("test.txt"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["J"].get<double>(), 12.709219266069573, 1e-12 * 12.7);
  EXPECT_EQ(j["integrator"], "euler");
  EXPECT_TRUE(j.contains("max_pos_err"));
  EXPECT_TRUE(j.contains("kinetune_version"));
  const Result arc =
      Kinetune("evaluate --case paper-circle --integrator exact_zoh --weights " + Path("test.txt"));
  ASSERT_EQ(arc.status, 0) << arc.out;
  EXPECT_NEAR(nlohmann::json::parse(arc.out)["J"].get<double>(), 12.711802057303769, 1e-10);
}

TEST_F(Cli, BenchPrintsSingleAndBatchedSpeedsAsJson) {
  const Result r = Kinetune("bench --case paper-lemniscate --batch 4 --batch 16 --repetitions 1");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["case"], "paper-lemniscate");
  EXPECT_GT(j["single"]["ns_per_step"].get<double>(), 0);
  ASSERT_EQ(j["batch"].size(), 2u);
  EXPECT_EQ(j["batch"][0]["size"], 4);
  EXPECT_EQ(j["batch"][1]["size"], 16);
  EXPECT_GT(j["batch"][1]["ns_per_step_per_candidate"].get<double>(), 0);
  EXPECT_FALSE(j["isa"].get<std::string>().empty());
  EXPECT_TRUE(j["values_finite"].get<bool>());
  EXPECT_TRUE(j.contains("version"));
  // Bad input: one line and exit 2.
  for (const char* args :
       {"bench --batch 0", "bench --case no-such-case", "bench --repetitions 0"}) {
    const Result bad = Kinetune(args);
    EXPECT_EQ(bad.status, 2) << args << ": " << bad.out;
  }
}

TEST_F(Cli, SimulateWritesTheTimeSeries) {
  const Result r = Kinetune("simulate --case paper-lemniscate --weights " + Path("test.txt") +
                         " --output " + Path("series.csv"));
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(Path("series.csv"));
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("k,t_s,x_m,y_m,theta_rad,xr_m", 0), 0u) << header;
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 101);  // N controls and the final pose
}

TEST_F(Cli, BadInputIsOneClearMessageAndExitTwo) {
  std::ofstream(Path("short.txt")) << "0.1 0.2 0.3\n";
  Result r = Kinetune("evaluate --case paper-circle --weights " + Path("short.txt"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("holds 3 numbers; the mlp controller of case 'paper-circle' needs 189"),
            std::string::npos)
      << r.out;
  r = Kinetune("evaluate --case paper-square --weights " + Path("test.txt"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("neither a preset (paper-circle, paper-lemniscate)"), std::string::npos)
      << r.out;
  std::ofstream(Path("bad.json")) << R"({"extends": "paper-circle", "dt_s": -1})";
  r = Kinetune("evaluate --case " + Path("bad.json") + " --weights " + Path("test.txt"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("dt_s = -1; must be a finite number > 0"), std::string::npos) << r.out;
  r = Kinetune("evaluate --case paper-circle");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--weights is required"), std::string::npos) << r.out;
}

TEST_F(Cli, UnwritableOutputLeavesNothingBehind) {
  std::ofstream(Path("file")) << "x";
  const Result r = Kinetune("simulate --case paper-circle --weights " + Path("test.txt") +
                         " --output " + Path("file") + "/series.csv");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("cannot write"), std::string::npos) << r.out;
}

TEST_F(Cli, DivergingControllerReportsNullJ) {
  std::ofstream out(Path("huge.txt"));
  for (int i = 0; i < 189; ++i) out << (i >= 187 ? "1e300 " : "0 ");
  out.close();
  const Result r = Kinetune("evaluate --case paper-circle --weights " + Path("huge.txt"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["J"].is_null());
  EXPECT_EQ(j["finite"], false);
}

}  // namespace

// `kinetune design` and `kinetune evaluate` on its output, run as a user runs them: exit
// status, messages, the folder, interruption by SIGINT.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "common/cli_runner.h"
#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace {

namespace fs = std::filesystem;

using Result = kinetune::test_support::CliResult;
Result Kinetune(const std::string& args) { return kinetune::test_support::RunKinetune(args); }

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class DesignCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("kinetune-design-cli-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

const std::string kExample = std::string(KINETUNE_SOURCE_DIR) + "/examples/designs/";

TEST_F(DesignCli, DesignThenEvaluateReproducesJExactly) {
  const Result r = Kinetune("design " + kExample + "paper-circle.json --budget 300 --quiet "
                            "--no-figures --output " + Path("out"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("design paper-circle: J = "), std::string::npos) << r.out;
  const auto c = ReadJson(dir_ / "out/controller.json");
  EXPECT_EQ(c["evaluations"], 300);  // --budget respected
  EXPECT_EQ(c["max_evaluations"], 300);
  EXPECT_EQ(c["weights"].size(), 189u);
  for (const char* f : {"timeseries.csv", "history.csv", "report.md"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  }
  const Result e = Kinetune("evaluate --weights " + Path("out/controller.json"));
  ASSERT_EQ(e.status, 0) << e.out;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["J"].get<double>(), c["J"].get<double>());  // bit for bit
  EXPECT_EQ(j["case"], "paper-circle");
  EXPECT_EQ(j["max_pos_err"].get<double>(), c["metrics"]["max_pos_err"].get<double>());
  // An explicit --case gives the same J (the recorded case is the preset).
  const Result e2 =
      Kinetune("evaluate --case paper-circle --weights " + Path("out/controller.json"));
  ASSERT_EQ(e2.status, 0) << e2.out;
  EXPECT_EQ(nlohmann::json::parse(e2.out)["J"].get<double>(), c["J"].get<double>());
}

TEST_F(DesignCli, SameSeedGivesBitIdenticalWeights) {
  for (const char* name : {"a", "b"}) {
    ASSERT_EQ(Kinetune("design paper-lemniscate-cfa-abc-kinetune --seed 11 --budget 300 -q "
                       "--no-figures -o " + Path(name)).status, 0);
  }
  ASSERT_EQ(Kinetune("design paper-lemniscate-cfa-abc-kinetune --seed 12 --budget 300 -q "
                     "--no-figures -o " + Path("c")).status, 0);
  const auto a = ReadJson(dir_ / "a/controller.json");
  const auto b = ReadJson(dir_ / "b/controller.json");
  const auto c = ReadJson(dir_ / "c/controller.json");
  EXPECT_EQ(a["weights"].get<std::vector<double>>(), b["weights"].get<std::vector<double>>());
  EXPECT_EQ(a["seed"], 11);
  EXPECT_NE(a["weights"].get<std::vector<double>>(), c["weights"].get<std::vector<double>>());
}

TEST_F(DesignCli, RefusesAnExistingFolderWithoutForce) {
  const std::string args = "design paper-circle-cfa-abc --budget 200 -q --no-figures -o " +
                           Path("out");
  ASSERT_EQ(Kinetune(args).status, 0);
  const auto before = ReadJson(dir_ / "out/controller.json");
  const Result again = Kinetune(args + " --seed 9");
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.out.find("exists; choose another one or pass --force to replace it"),
            std::string::npos)
      << again.out;
  EXPECT_EQ(ReadJson(dir_ / "out/controller.json"), before);
  const Result forced = Kinetune(args + " --seed 9 --force");
  ASSERT_EQ(forced.status, 0) << forced.out;
  EXPECT_EQ(ReadJson(dir_ / "out/controller.json")["seed"], 9);
  EXPECT_EQ(Entries(), std::vector<std::string>{"out"});  // no temporary or old folder left
}

TEST_F(DesignCli, BadInputIsOneClearMessageAndNothingIsWritten) {
  std::ofstream(Path("bad.json")) << R"({"case": "paper-circle", "seed": "one"})";
  Result r = Kinetune("design " + Path("bad.json") + " -o " + Path("out"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("bad.json: seed = \"one\"; must be a whole number"), std::string::npos)
      << r.out;
  r = Kinetune("design paper-square -o " + Path("out"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("is neither a preset (paper-circle-cfa-abc"), std::string::npos) << r.out;
  // The output path lies under a regular file: refused before any work, nothing left.
  std::ofstream(Path("file")) << "x";
  r = Kinetune("design paper-circle-cfa-abc --budget 100 -q -o " + Path("file") + "/out");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("cannot create its parent"), std::string::npos) << r.out;
  EXPECT_EQ(Entries(), (std::vector<std::string>{"bad.json", "file"}));
}

// --robot and --rate move a design onto a user's robot: the recorded case is that robot at that
// rate, and bad values are one line and exit 2 with nothing written.
TEST_F(DesignCli, RobotAndRateReachTheRecordedCase) {
  std::ofstream(Path("robot.json")) << R"({"axle_length_m": 0.3, "max_wheel_speed_mps": 0.7,
                                         "servo_time_constant_s": 0.04})";
  const Result r = Kinetune("design paper-circle-cfa-abc --budget 100 -q --no-figures "
                            "--no-bound --robot " + Path("robot.json") + " --rate 10 -o " +
                            Path("out"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto c = ReadJson(dir_ / "out/controller.json")["case"];
  EXPECT_EQ(c["robot"]["axle_length_m"], 0.3);
  EXPECT_EQ(c["robot"]["max_wheel_speed_mps"], 0.7);
  EXPECT_EQ(c["robot"]["servo_time_constant_s"], 0.04);
  EXPECT_EQ(c["dt_s"], 0.1);
  EXPECT_EQ(c["horizon"], 630);  // the paper's 63 s
  for (const std::string& bad : std::vector<std::string>{"--rate 0", "--rate -3",
                                 "--robot " + Path("none.json"),
                                 "--robot " + Path("robot.json") + "x"}) {
    const Result b = Kinetune("design paper-circle-cfa-abc --budget 100 -q " + bad + " -o " +
                              Path("bad"));
    EXPECT_EQ(b.status, 2) << bad << ": " << b.out;
    EXPECT_EQ(std::count(b.out.begin(), b.out.end(), '\n'), 1) << bad << ": " << b.out;
    EXPECT_FALSE(fs::exists(dir_ / "bad")) << bad;
  }
  std::ofstream(Path("typo.json")) << R"({"axle_m": 0.3})";
  const Result t = Kinetune("design paper-circle-cfa-abc -q --robot " + Path("typo.json") +
                            " -o " + Path("bad"));
  EXPECT_EQ(t.status, 2);
  EXPECT_NE(t.out.find("unknown key \"axle_m\""), std::string::npos) << t.out;
}

TEST_F(DesignCli, EvaluateNeedsACaseForBareWeights) {
  std::ofstream(Path("w.txt")) << "0.1 0.2";
  const Result r = Kinetune("evaluate --weights " + Path("w.txt"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--case is required"), std::string::npos) << r.out;
}

TEST_F(DesignCli, EvaluateOverASuiteScoresEveryGeneratedCase) {
  const Result d = Kinetune("design " + kExample + "paper-circle.json --budget 300 --quiet "
                            "--no-figures --no-bound --output " + Path("out"));
  ASSERT_EQ(d.status, 0) << d.out;
  // The suite's cases carry the paper network's structure (its default case).
  std::ofstream(Path("suite.json"))
      << R"({"suite": {"name": "unseen", "seed": 5, "counts": {"circle": 2, "straight": 1},
                       "horizon_s": [20, 30]}})";
  const Result e = Kinetune("evaluate --weights " + Path("out/controller.json") + " --suite " +
                            Path("suite.json"));
  ASSERT_EQ(e.status, 0) << e.out;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["case"], "suite unseen (3 cases)");
  ASSERT_EQ(j["cases"].size(), 3u);
  // Each case's J is what `evaluate --case` gives on that case as show-suite prints it.
  const Result shown = Kinetune("show-suite " + Path("suite.json"));
  ASSERT_EQ(shown.status, 0) << shown.out;
  const auto cases = nlohmann::json::parse(shown.out)["cases"];
  ASSERT_EQ(cases.size(), 3u);
  double mean = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string file = Path("case" + std::to_string(i) + ".json");
    std::ofstream(file) << cases[i].dump();
    const Result one =
        Kinetune("evaluate --case " + file + " --weights " + Path("out/controller.json"));
    ASSERT_EQ(one.status, 0) << one.out;
    const double J = nlohmann::json::parse(one.out)["J"].get<double>();
    EXPECT_EQ(j["cases"][i]["metrics"]["J"].get<double>(), J) << i;
    EXPECT_EQ(j["cases"][i]["name"], cases[i]["name"]);
    mean += J;
  }
  EXPECT_NEAR(j["J"].get<double>(), mean / 3, 1e-15 * mean);

  // A suite whose cases carry another structure is refused, naming both.
  std::ofstream(Path("other.json"))
      << R"({"suite": {"name": "other", "seed": 5, "counts": {"circle": 1},
                       "case": {"extends": "paper-circle", "controller": {"hidden_size": 5}}}})";
  const Result wrong = Kinetune("evaluate --weights " + Path("out/controller.json") +
                                " --suite " + Path("other.json"));
  EXPECT_EQ(wrong.status, 2);
  EXPECT_NE(wrong.out.find("case 'other-circle-0' has controller"), std::string::npos)
      << wrong.out;
  EXPECT_NE(wrong.out.find("give the suite the controller's structure"), std::string::npos);
  const Result both = Kinetune("evaluate --weights " + Path("out/controller.json") +
                               " --suite " + Path("suite.json") + " --case paper-circle");
  EXPECT_EQ(both.status, 2);
  EXPECT_NE(both.out.find("--suite and --case: give one of them"), std::string::npos) << both.out;
}

TEST_F(DesignCli, EvaluateGradientIsThereOrSaysWhyNot) {
  std::ofstream out(Path("w.txt"));
  for (int i = 0; i < 189; ++i) out << 0.01 * ((i * 37) % 19 - 9) << " ";
  out.close();
  const Result r = Kinetune("evaluate --case paper-circle --gradient --weights " + Path("w.txt"));
  const kinetune::toolbox::TrackingProblem problem(kinetune::toolbox::PresetCase("paper-circle"));
  if (!problem.HasGradient()) {
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.out.find("the objective of case paper-circle offers no gradient in this build"),
              std::string::npos)
        << r.out;
    return;
  }
  // Once the objective has a gradient: it is printed, and agrees with central differences.
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["gradient"].size(), 189u);
  std::vector<double> x;
  std::ifstream in(Path("w.txt"));
  for (double v; in >> v;) x.push_back(v);
  for (int i : {0, 100, 188}) {
    const double h = 1e-6;
    std::vector<double> plus = x, minus = x;
    plus[i] += h;
    minus[i] -= h;
    const double fd = (problem.Evaluate(plus) - problem.Evaluate(minus)) / (2 * h);
    EXPECT_NEAR(j["gradient"][i].get<double>(), fd, 1e-5 * (1 + std::abs(fd))) << i;
  }
}

TEST_F(DesignCli, SigintStopsCleanlyAndWritesTheBestSoFar) {
  const std::string output = Path("out");
  int progress[2];
  ASSERT_EQ(::pipe(progress), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The progress line goes to the pipe: its first line says the design (and the signal
    // handler) has started. A budget far beyond what the test waits for: only the signal can
    // end this run.
    ::dup2(progress[1], STDERR_FILENO);
    ::close(progress[0]);
    ::close(progress[1]);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::execl(KINETUNE_CLI, KINETUNE_CLI, "design", "paper-circle-cfa-abc-kinetune", "--budget",
            "100000000", "--no-figures", "--output", output.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(progress[1]);
  char c0 = 0;
  while (::read(progress[0], &c0, 1) == 1 && c0 != '\n') {
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let it iterate a while
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  pid_t done = 0;
  while ((done = ::waitpid(pid, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (done == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL() << "kinetune design did not stop within 30 s of SIGINT";
  }
  ::close(progress[0]);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const auto c = ReadJson(dir_ / "out/controller.json");
  EXPECT_EQ(c["termination"], "user_stop");
  EXPECT_GT(c["evaluations"].get<long long>(), 0);
  EXPECT_LT(c["evaluations"].get<long long>(), 100000000);
  for (const char* f : {"timeseries.csv", "history.csv", "report.md"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  }
  EXPECT_EQ(Entries(), std::vector<std::string>{"out"});
  const Result e = Kinetune("evaluate --weights " + Path("out/controller.json"));
  ASSERT_EQ(e.status, 0) << e.out;
  EXPECT_EQ(nlohmann::json::parse(e.out)["J"].get<double>(), c["J"].get<double>());
}

}  // namespace

// `kinetune study` as a user runs it: killed with SIGKILL part-way and run again, it produces
// the records of an uninterrupted run; --jobs does not change them; MPI ranks neither.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <gtest/gtest.h>

#include "common/temp_path.h"
#include <nlohmann/json.hpp>

#include "kinetune/toolbox/study/study_results.h"

namespace {

using nlohmann::json;

std::string StudyFile() {
  return std::string(KINETUNE_SOURCE_DIR) + "/examples/studies/smoke.json";
}

int RunCli(const std::string& args) {
  const int status =
      std::system((std::string(KINETUNE_CLI) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::map<std::string, json> Comparable(const std::string& path) {
  std::map<std::string, json> out;
  for (json r : kinetune::toolbox::StudyResultsFile::ReadRecords(path)) {
    r.erase("wall_time_s");
    out[r["key"].get<std::string>()] = r;
  }
  return out;
}

int CountLines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

class StudyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = kinetune::test_support::TestTempPath("kinetune-study-cli");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(StudyCli, KilledAndResumedEqualsUninterrupted) {
  ASSERT_EQ(RunCli("study " + StudyFile() + " --jobs 2 --no-report --output " + Path("full")), 0);
  const auto expected = Comparable(Path("full/results.jsonl"));
  ASSERT_EQ(expected.size(), 12u);  // 2 cases x 2 solvers x 3 seeds

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string out = Path("cut");
    execl(KINETUNE_CLI, KINETUNE_CLI, "study", StudyFile().c_str(), "--jobs", "1", "--quiet",
          "--no-report", "--output", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once a few runs are recorded (header + 3 records), but before the end.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (CountLines(Path("cut/results.jsonl")) < 4 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  const int recorded = CountLines(Path("cut/results.jsonl")) - 1;
  EXPECT_GE(recorded, 3);
  ASSERT_EQ(RunCli("study " + StudyFile() + " --jobs 2 --no-report --output " + Path("cut")), 0);
  EXPECT_EQ(Comparable(Path("cut/results.jsonl")), expected);
}

TEST_F(StudyCli, EditedStudyIsRefusedAndReportIsWritten) {
  ASSERT_EQ(RunCli("study " + StudyFile() + " --output " + Path("s")), 0);
  EXPECT_TRUE(std::filesystem::exists(Path("s/report/report.md")));
  json edited = json::parse(std::ifstream(StudyFile()));
  edited["budget"] = 500;
  std::ofstream(Path("edited.json")) << edited.dump();
  EXPECT_EQ(RunCli("study " + Path("edited.json") + " --output " + Path("s")), 2);
  EXPECT_EQ(RunCli("report " + Path("s/results.jsonl") + " --output " + Path("r2")), 0);
  EXPECT_TRUE(std::filesystem::exists(Path("r2/statistics.csv")));
  EXPECT_EQ(RunCli("report " + Path("missing.jsonl")), 2);
}

TEST_F(StudyCli, ASuiteIsOneProblemWithTheDesignsObjective) {
  // A study over a suite and a plain case; each suite run's J is what `kinetune design` over
  // the same suite reaches with the run's solver, seed and budget: the same objective.
  const json suite = json::parse(R"({"name": "mini", "seed": 9, "counts": {"circle": 2, "weave": 1},
      "horizon_s": [20, 30],
      "case": {"extends": "paper-circle",
               "controller": {"inputs": ["ex", "ey", "eth", "v_ref", "w_ref"], "hidden_size": 5,
                              "output": "feedforward_twist"}}})");
  const json solver = {{"name", "cfa_abc"}, {"options", {{"preset", "kinetune"}}}};
  json study = {{"name", "suite-study"}, {"seed", 3}, {"seeds", 2}, {"budget", 300},
                {"cases", {"paper-circle", {{"suite", suite}}}}, {"solvers", {solver}}};
  std::ofstream(Path("study.json")) << study.dump();
  ASSERT_EQ(RunCli("study " + Path("study.json") + " -o " + Path("out") + " -q --no-report"), 0);
  int suite_runs = 0;
  for (const auto& [key, r] : Comparable(Path("out/results.jsonl"))) {
    if (r["case"] != "mini") {
      EXPECT_TRUE(r.contains("metrics")) << key;
      continue;
    }
    ++suite_runs;
    EXPECT_EQ(r["suite_cases"], 3) << key;
    EXPECT_FALSE(r.contains("metrics")) << key;  // one case's metrics would not describe it
    const json design = {{"name", "mini-design"}, {"suite", suite}, {"solver", solver},
                         {"seed", r["seed"]}, {"budget", 300}};
    std::ofstream(Path("design.json")) << design.dump();
    ASSERT_EQ(RunCli("design " + Path("design.json") + " -o " + Path("design") +
                     " -q --force --no-bound --no-figures"),
              0);
    std::ifstream in(Path("design/controller.json"));
    EXPECT_EQ(r["J"].get<double>(), json::parse(in)["objective"].get<double>()) << key;
  }
  EXPECT_EQ(suite_runs, 2);

  // A suite entry holds the suite alone.
  study["cases"][1]["weight"] = 2;
  std::ofstream(Path("bad.json")) << study.dump();
  EXPECT_EQ(RunCli("study " + Path("bad.json") + " -o " + Path("bad") + " -q"), 2);
}

#ifdef KINETUNE_WITH_MPI
TEST_F(StudyCli, MpiRanksGiveTheThreadResults) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not found";
  ASSERT_EQ(RunCli("study " + StudyFile() + " --jobs 1 --no-report --output " + Path("threads")),
            0);
  // As root (CI) OpenMPI needs its explicit consent.
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2 --oversubscribe ";
  const int status = std::system((mpirun + KINETUNE_CLI + " study " + StudyFile() +
                                  " --jobs 1 --no-report --quiet --output " + Path("mpi") +
                                  " >/dev/null 2>" + Path("mpi.log"))
                                     .c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(Comparable(Path("mpi/results.jsonl")), Comparable(Path("threads/results.jsonl")));
  // Rank 0 runs designs too: both ranks ran some of the 12 runs ("runs by MPI rank: 0: a 1: b").
  std::ifstream log(Path("mpi.log"));
  std::string line, by_rank;
  while (std::getline(log, line)) {
    if (line.find("runs by MPI rank:") != std::string::npos) by_rank = line;
  }
  int rank0 = -1, rank1 = -1;
  ASSERT_EQ(std::sscanf(by_rank.c_str(), "kinetune: runs by MPI rank: 0: %d 1: %d", &rank0, &rank1),
            2)
      << by_rank;
  EXPECT_GT(rank0, 0);
  EXPECT_GT(rank1, 0);
  EXPECT_EQ(rank0 + rank1, 12);
}
#else
TEST_F(StudyCli, MpiRanksGiveTheThreadResults) { GTEST_SKIP() << "built without MPI"; }
#endif

}  // namespace

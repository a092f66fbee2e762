// Fault injection, interruption: SIGINT (Ctrl-C) and SIGTERM during `kinetune study` and
// `kinetune design`, the built program run as a subprocess. Documented behaviour
// (docs/errors.md): exit 130; a study keeps every run finished before the signal as a whole
// record (runs in flight are dropped, never half-written) and the same command resumes it to
// the records of an uninterrupted study; a design writes its best-so-far folder complete, and
// with --force it replaces an existing folder only with a complete one.

#include <map>
#include <set>

#include "cli_harness.h"
#include "kinetune/toolbox/study/study_results.h"

namespace kinetune::faults {
namespace {

using nlohmann::json;

std::map<std::string, json> Comparable(const std::string& path) {
  std::map<std::string, json> out;
  for (json r : toolbox::StudyResultsFile::ReadRecords(path)) {
    r.erase("wall_time_s");
    out[r["key"].get<std::string>()] = r;
  }
  return out;
}

// Waits until `path` holds at least `lines` lines (or `seconds` pass).
bool WaitForLines(const std::string& path, int lines, int seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (CountLines(path) < lines) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

class Interrupt : public FaultTest {
 protected:
  // One case, one solver, `seeds` seeds: run k of this study is run k of any larger one (a
  // run's seed derives from its key), so a short study is the uninterrupted reference.
  std::string WriteStudy(const std::string& name, int seeds) {
    Write(name, R"({"name": "interrupted", "seed": 7, "seeds": )" + std::to_string(seeds) +
                    R"(, "budget": 1500, "cases": ["paper-circle"],
                        "solvers": [{"name": "abc", "options": {"preset": "kinetune"}}]})");
    return Path(name);
  }
};

TEST_F(Interrupt, SigintDuringAStudyKeepsWholeRunsAndResumes) {
  const std::string study = WriteStudy("study.json", 40);
  const pid_t pid = StartKinetune({"study", study, "--jobs", "2", "--output", Path("s")},
                                  Path("log"));
  ASSERT_GT(pid, 0);
  // Header and three records on disk, then Ctrl-C.
  ASSERT_TRUE(WaitForLines(Path("s/results.jsonl"), 4, 300)) << ReadText(Path("log"));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(WaitFor(pid, 120), 130) << ReadText(Path("log"));
  EXPECT_NE(ReadText(Path("log")).find("study interrupted;"), std::string::npos)
      << ReadText(Path("log"));
  EXPECT_NE(ReadText(Path("log")).find("run the same command again to resume"),
            std::string::npos);

  const std::string text = ReadText(Path("s/results.jsonl"));
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "a half-written record";
  const auto cut = Comparable(Path("s/results.jsonl"));  // throws on a broken line
  ASSERT_GE(cut.size(), 3u);
  ASSERT_LT(cut.size(), 40u) << "the signal came after the end; nothing was interrupted";
  for (const auto& [key, record] : cut) EXPECT_EQ(record["termination"], "budget_exhausted") << key;
  EXPECT_FALSE(fs::exists(Path("s/report"))) << "an interrupted study wrote a report";

  // Resume: the same command finishes it; the records kept are not run again.
  const CliResult resumed = Kinetune("study " + study + " --jobs 2 --no-report --quiet --output " +
                                     Path("s"));
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_NE(resumed.out.find(std::to_string(cut.size()) + " already done"), std::string::npos)
      << resumed.out;
  const auto all = Comparable(Path("s/results.jsonl"));
  EXPECT_EQ(all.size(), 40u);
  EXPECT_EQ(CountLines(Path("s/results.jsonl")), 41) << "a run recorded twice";
  for (const auto& [key, record] : cut) EXPECT_EQ(all.at(key), record) << key;

  // The interrupted runs equal the same runs of an uninterrupted study.
  const std::string reference = WriteStudy("reference.json", 4);
  ASSERT_EQ(Kinetune("study " + reference + " --jobs 2 --no-report --quiet --output " +
                     Path("r")).status, 0);
  for (const auto& [key, record] : Comparable(Path("r/results.jsonl"))) {
    EXPECT_EQ(all.at(key), record) << key;
  }
}

TEST_F(Interrupt, SigtermDuringAForcedDesignReplacesTheFolderOnlyWhenComplete) {
  // A finished design folder, then a second design over it with --force, stopped by SIGTERM.
  ASSERT_EQ(Kinetune("design paper-circle-cfa-abc --budget 300 --quiet --no-figures --output " +
                     Path("out")).status, 0);
  const json first = json::parse(ReadText(Path("out/controller.json")));
  const pid_t pid = StartKinetune({"design", "paper-circle-cfa-abc-kinetune", "--force",
                                   "--budget", "100000000", "--no-figures", "--output",
                                   Path("out")},
                                  Path("log"));
  ASSERT_GT(pid, 0);
  // The progress line on stderr says the solver (and its signal handler) runs.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (ReadText(Path("log")).find("evals") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // The old folder stays whole while the new design runs.
  EXPECT_EQ(json::parse(ReadText(Path("out/controller.json"))), first);
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  EXPECT_EQ(WaitFor(pid, 120), 130) << ReadText(Path("log"));
  const json second = json::parse(ReadText(Path("out/controller.json")));
  EXPECT_EQ(second["termination"], "user_stop");
  EXPECT_NE(second, first);
  for (const char* f : {"timeseries.csv", "history.csv", "report.md"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  }
  EXPECT_EQ(Entries(), (std::vector<std::string>{"log", "out"}));  // no temporary folder left
  const CliResult e = Kinetune("evaluate --weights " + Path("out/controller.json"));
  ASSERT_EQ(e.status, 0) << e.out;
  EXPECT_EQ(json::parse(e.out)["J"], second["J"]);
}

}  // namespace
}  // namespace kinetune::faults

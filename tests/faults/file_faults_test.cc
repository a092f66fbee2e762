// Fault injection, files: CSV references with times that go back, repeat or are NaN, output
// folders that cannot be created (a path under a regular file: root ignores permission bits,
// not that) and a full disk (RLIMIT_FSIZE on the child: every write past the limit fails with
// EFBIG). Documented behaviour (docs/errors.md): bad CSV is exit 2 naming the file and sample
// or line, before any output exists; an output that cannot be written is exit 1 (design: 2,
// found before the work starts) and leaves nothing behind (no result file, no temporary
// file); a study that cannot append keeps only complete records and resumes once space is back.

#include <map>

#include "cli_harness.h"
#include "kinetune/toolbox/study/study_results.h"

namespace kinetune::faults {
namespace {

std::string ZeroWeights() {
  return std::string(KINETUNE_SOURCE_DIR) + "/examples/weights/zero.txt";
}
std::string SmokeStudy() {
  return std::string(KINETUNE_SOURCE_DIR) + "/examples/studies/smoke.json";
}

class FileFaults : public FaultTest {
 protected:
  // A case tracking `csv` (written beside it) and a small design of that case.
  void WriteCsvCase(const std::string& name, const std::string& csv) {
    Write(name + ".csv", csv);
    Write(name + ".json", R"({"extends": "paper-circle", "name": ")" + name +
                              R"(", "horizon": 3, "trajectory": {"type": "csv", "file": ")" +
                              name + R"(.csv"}})");
    Write(name + "-design.json", R"({"name": ")" + name + R"(", "case": ")" + name +
                                     R"(.json", "solver": {"name": "abc"}, "budget": 100})");
  }
  void ExpectRefused(const std::string& name, const std::string& message) {
    const CliResult e =
        Kinetune("evaluate --case " + Path(name + ".json") + " --weights " + ZeroWeights());
    EXPECT_EQ(e.status, 2) << e.out;
    EXPECT_NE(e.out.find(message), std::string::npos) << e.out;
    const CliResult d = Kinetune("design " + Path(name + "-design.json") + " --quiet --output " +
                                 Path(name + "-out"));
    EXPECT_EQ(d.status, 2) << d.out;
    EXPECT_NE(d.out.find(message), std::string::npos) << d.out;
    EXPECT_FALSE(fs::exists(Path(name + "-out"))) << "a refused design left its folder";
  }
};

TEST_F(FileFaults, CsvTimesGoingBackAreRefused) {
  WriteCsvCase("back", "t,x,y,theta\n0,0,0,0\n1,1,0,0\n0.5,2,0,0\n2,3,0,0\n");
  ExpectRefused("back", "sample 2: t = 0.5 after t = 1; times must be strictly increasing");
}

TEST_F(FileFaults, CsvRepeatedTimeIsRefused) {
  WriteCsvCase("repeat", "0,0,0,0\n1,1,0,0\n1,2,0,0\n");
  ExpectRefused("repeat", "sample 2: t = 1 after t = 1; times must be strictly increasing");
}

TEST_F(FileFaults, CsvNaNAndInfinityAreRefusedWithTheLine) {
  WriteCsvCase("nan", "t,x,y,theta\n0,0,0,0\n1,nan,0,0\n2,3,0,0\n");
  ExpectRefused("nan", "nan.csv:3: x = \"nan\"; must be a finite number");
  WriteCsvCase("inf", "t,x,y,theta\n0,0,0,0\n1,1,0,-inf\n2,3,0,0\n");
  ExpectRefused("inf", "inf.csv:3: theta = \"-inf\"; must be a finite number");
  WriteCsvCase("nant", "t,x,y,theta\n0,0,0,0\nNaN,1,0,0\n2,3,0,0\n");
  ExpectRefused("nant", "nant.csv:3: t = \"NaN\"; must be a finite number");
}

// Finite samples whose difference overflows (1e308 then -1e308) once gave a NaN reference at
// the samples themselves; found by the csv_trajectory fuzz target (regressions/).
TEST_F(FileFaults, CsvStepThatOverflowsIsRefused) {
  WriteCsvCase("huge", "t,x,y,theta\n0,1e308,0,0\n1,-1e308,0,0\n2,0,0,0\n");
  ExpectRefused("huge", "sample 1: its difference to sample 0 overflows a double");
}

// A number beyond the range of a double ("1e400") is bad input like any other JSON error:
// exit 2 naming the file (it once escaped as an uncaught library error, exit 1; found by the
// case_config fuzz target, tests/faults/regressions/).
TEST_F(FileFaults, NumberTooLargeForADoubleIsBadInput) {
  Write("case.json", R"({"extends": "paper-circle", "dt_s": 1e400})");
  Write("design.json", R"({"name": "d", "case": "paper-circle", "budget": 1e400})");
  Write("study.json", R"({"name": "s", "budget": 1e999, "cases": ["paper-circle"],
                          "solvers": [{"name": "abc"}]})");
  Write("weights.json", "[0.5, -1e400]");
  const std::string zero = ZeroWeights();
  const struct {
    std::string args;
    std::string file;
  } cases[] = {
      {"evaluate --case " + Path("case.json") + " --weights " + zero, "case.json"},
      {"design " + Path("design.json") + " --quiet --output " + Path("out"), "design.json"},
      {"study " + Path("study.json") + " --quiet --output " + Path("s"), "study.json"},
      {"evaluate --case paper-circle --weights " + Path("weights.json"), "weights.json"},
  };
  for (const auto& c : cases) {
    const CliResult r = Kinetune(c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.file + ": not valid JSON"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("number overflow"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(Path("out")));
  EXPECT_FALSE(fs::exists(Path("s")));
  // A results file whose line holds such a number is not a results file: exit 2 as well.
  Write("results.jsonl",
        "{\"format\": \"kinetune-study-results-1\"}\n{\"key\": \"a\", \"J\": 1e400}\n");
  const CliResult r = Kinetune("report " + Path("results.jsonl") + " --output " + Path("r"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("results.jsonl:2: not a JSON line"), std::string::npos) << r.out;
  // Nor is one whose record key is not a string (it escaped as a JSON type error, exit 1).
  Write("results.jsonl", "{\"format\": \"kinetune-study-results-1\"}\n{\"key\": 5}\n");
  const CliResult k = Kinetune("report " + Path("results.jsonl") + " --output " + Path("r"));
  EXPECT_EQ(k.status, 2) << k.out;
  EXPECT_NE(k.out.find("results.jsonl:2: a run record needs a \"key\""), std::string::npos)
      << k.out;
}

// A path the system refuses (a name longer than NAME_MAX) is bad input, not an escaping
// filesystem_error (exit 1 with the library's raw text).
TEST_F(FileFaults, ResultsPathTooLongIsBadInput) {
  const std::string long_name = Path(std::string(300, 'r') + ".jsonl");
  const CliResult r = Kinetune("report " + long_name + " --output " + Path("r"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("does not exist: File name too long"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("r")));
}

TEST_F(FileFaults, OutputUnderARegularFileLeavesNothing) {
  Write("plain", "x");
  const std::vector<std::string> before = Entries();
  CliResult r = Kinetune("design paper-circle-cfa-abc --budget 100 --quiet --output " +
                         Path("plain/out"));
  EXPECT_EQ(r.status, 2) << r.out;  // checked before the work
  EXPECT_NE(r.out.find("cannot create its parent"), std::string::npos) << r.out;
  r = Kinetune("study " + SmokeStudy() + " --quiet --output " + Path("plain/s"));
  EXPECT_EQ(r.status, 2) << r.out;  // checked before the first run, as for a design
  EXPECT_NE(r.out.find("study output folder '" + Path("plain/s") +
                       "': cannot create it: Not a directory"),
            std::string::npos)
      << r.out;
  r = Kinetune("simulate --case paper-circle --weights " + ZeroWeights() + " --output " +
               Path("plain/x.csv"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("cannot write"), std::string::npos) << r.out;
  EXPECT_EQ(Entries(), before);
  EXPECT_EQ(ReadText(Path("plain")), "x");
}

TEST_F(FileFaults, ReportIntoAnUnwritableFolderFailsCleanly) {
  ASSERT_EQ(Kinetune("study " + SmokeStudy() + " --quiet --no-report --jobs 2 --output " +
                     Path("s")).status, 0);
  Write("plain", "x");
  const CliResult r = Kinetune("report " + Path("s/results.jsonl") + " --output " +
                               Path("plain/report"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("report folder '" + Path("plain/report") + "': cannot create it"),
            std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("report in"), std::string::npos) << "claims a report it did not write: "
                                                        << r.out;
  EXPECT_EQ(Entries("s"), std::vector<std::string>{"results.jsonl"});
}

TEST_F(FileFaults, FullDiskDuringADesignLeavesNoFolder) {
  // controller.json alone is larger than 4 kB: the first file of the folder cannot be written.
  const pid_t pid = StartKinetune({"design", "paper-circle-cfa-abc", "--budget", "100",
                                   "--quiet", "--no-figures", "--output", Path("out")},
                                  Path("log"), 4096);
  ASSERT_GT(pid, 0);
  EXPECT_EQ(WaitFor(pid, 120), 1) << ReadText(Path("log"));
  EXPECT_NE(ReadText(Path("log")).find("File too large"), std::string::npos)
      << ReadText(Path("log"));
  EXPECT_EQ(Entries(), std::vector<std::string>{"log"});  // no folder, no hidden temporary one
}

TEST_F(FileFaults, FullDiskDuringAStudyKeepsCompleteRecordsAndResumes) {
  // The header (~110 bytes) and a few records (~1.7 kB each) fit in 6 kB; a later record is cut
  // short by the limit. What is on disk must stay a valid results file: whole records only.
  ASSERT_EQ(Kinetune("study " + SmokeStudy() + " --quiet --no-report --jobs 1 --output " +
                     Path("full")).status, 0);
  const pid_t pid = StartKinetune({"study", SmokeStudy(), "--quiet", "--no-report", "--jobs",
                                   "1", "--output", Path("cut")},
                                  Path("log"), 6000);
  ASSERT_GT(pid, 0);
  EXPECT_EQ(WaitFor(pid, 300), 1) << ReadText(Path("log"));
  EXPECT_NE(ReadText(Path("log")).find("File too large"), std::string::npos)
      << ReadText(Path("log"));
  const std::string text = ReadText(Path("cut/results.jsonl"));
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "a torn record is left in the results file";
  const auto partial = toolbox::StudyResultsFile::ReadRecords(Path("cut/results.jsonl"));
  EXPECT_GE(partial.size(), 1u);
  EXPECT_LT(partial.size(), 12u);
  // Space is back: the same command completes the study, and it equals the uninterrupted one.
  const CliResult resumed = Kinetune("study " + SmokeStudy() + " --quiet --no-report --jobs 2 " +
                                     "--output " + Path("cut"));
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  auto comparable = [](const std::string& path) {
    std::map<std::string, nlohmann::json> out;
    for (nlohmann::json r : toolbox::StudyResultsFile::ReadRecords(path)) {
      r.erase("wall_time_s");
      out[r["key"].get<std::string>()] = r;
    }
    return out;
  };
  EXPECT_EQ(comparable(Path("cut/results.jsonl")), comparable(Path("full/results.jsonl")));
}

}  // namespace
}  // namespace kinetune::faults

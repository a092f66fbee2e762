// Studies: config errors, determinism across job counts, resume after an interruption
// (including a torn last line), refusal of another study's results, and the report.

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/temp_path.h"

#include "kinetune/toolbox/study_config.h"
#include "kinetune/toolbox/study_report.h"
#include "kinetune/toolbox/study_results.h"
#include "kinetune/toolbox/study_runner.h"

namespace kinetune::toolbox {
namespace {

using nlohmann::json;

json TinyStudy() {
  return json::parse(R"({
    "name": "tiny", "seed": 7, "seeds": 2, "budget": 120,
    "cases": ["paper-circle", {"extends": "paper-lemniscate", "name": "short-lemniscate", "horizon": 40}],
    "solvers": [
      {"label": "abc", "name": "abc", "options": {"preset": "kinetune"}},
      {"label": "cfa", "name": "cfa", "options": {"preset": "kinetune"}, "budget": 100}
    ]
  })");
}

std::string ErrorOf(const json& j) {
  try {
    ParseStudyConfig(j, "study.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// Records without the fields that legitimately differ between runs (wall time), by key.
std::map<std::string, json> Comparable(const std::string& path) {
  std::map<std::string, json> out;
  for (json r : StudyResultsFile::ReadRecords(path)) {
    r.erase("wall_time_s");
    out[r["key"].get<std::string>()] = r;
  }
  return out;
}

class StudyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = kinetune::test_support::TestTempPath("kinetune-study");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(StudyTest, BadStudiesNameTheField) {
  json j = TinyStudy();
  j["budget"] = 0;
  EXPECT_EQ(ErrorOf(j), "study.json: budget = 0; must be an integer >= 1 (objective evaluations per run)");
  j = TinyStudy();
  j["solvers"][1]["label"] = "abc";
  EXPECT_EQ(ErrorOf(j), "study.json: solvers[1].label = \"abc\" is used twice; every solver entry needs its own label");
  j = TinyStudy();
  j["solvers"][0]["name"] = "simplex";
  EXPECT_NE(ErrorOf(j).find("unknown solver 'simplex'; valid solvers:"), std::string::npos) << ErrorOf(j);
  j = TinyStudy();
  j["solvers"][0]["options"]["populaton"] = 3;
  EXPECT_NE(ErrorOf(j).find("populaton"), std::string::npos) << ErrorOf(j);
  j = TinyStudy();
  j["seeds"] = 0;
  EXPECT_EQ(ErrorOf(j), "study.json: seeds = 0; must be an integer between 1 and 100000");
  j = TinyStudy();
  j["solvers"][0]["options"]["seed"] = 3;
  EXPECT_NE(ErrorOf(j).find("options.seed is set by the study"), std::string::npos);
  j = TinyStudy();
  j["colour"] = 1;
  EXPECT_NE(ErrorOf(j).find("colour is not a known field"), std::string::npos);
  j = TinyStudy();
  j.erase("solvers");
  EXPECT_EQ(ErrorOf(j), "study.json: solvers = (missing); must be a list of solvers (required)");
}

TEST_F(StudyTest, SeedsDeriveFromStudySeedAndKey) {
  const StudyConfig study = ParseStudyConfig(TinyStudy(), "s");
  const auto runs = EnumerateRuns(study);
  ASSERT_EQ(runs.size(), 8u);  // 2 cases x 1 integrator x 2 solvers x 2 seeds
  EXPECT_EQ(runs[0].key, "paper-circle/euler/abc/0");
  std::set<std::uint64_t> seeds;
  for (const auto& r : runs) seeds.insert(r.seed);
  EXPECT_EQ(seeds.size(), runs.size());
  EXPECT_EQ(EnumerateRuns(study)[5].seed, runs[5].seed);
  json other = TinyStudy();
  other["seed"] = 8;
  EXPECT_NE(EnumerateRuns(ParseStudyConfig(other, "s"))[0].seed, runs[0].seed);
  EXPECT_DOUBLE_EQ(study.targets.at("paper-circle"), 0.0063);
}

TEST_F(StudyTest, JobsDoNotChangeResultsAndResumeSkipsFinishedRuns) {
  const StudyConfig study = ParseStudyConfig(TinyStudy(), "s");
  {
    StudyResultsFile one(Path("one.jsonl"), study.name, study.Fingerprint(), false);
    const StudyRunCount c = RunStudy(study, one, {.jobs = 1});
    EXPECT_EQ(c.done, 8);
  }
  {
    StudyResultsFile two(Path("two.jsonl"), study.name, study.Fingerprint(), false);
    RunStudy(study, two, {.jobs = 2});
  }
  const auto serial = Comparable(Path("one.jsonl"));
  EXPECT_EQ(serial, Comparable(Path("two.jsonl")));
  for (const auto& [key, r] : serial) {
    EXPECT_TRUE(r["J"].is_number()) << key;
    EXPECT_LE(r["evaluations"].get<int>(), r["budget"].get<int>()) << key;
  }

  // An interrupted run: the header, three finished runs and a torn line (killed mid-write).
  std::ifstream in(Path("one.jsonl"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  {
    std::ofstream cut(Path("cut.jsonl"));
    for (int i = 0; i < 4; ++i) cut << lines[i] << "\n";
    cut << lines[4].substr(0, lines[4].size() / 2);
  }
  StudyResultsFile resumed(Path("cut.jsonl"), study.name, study.Fingerprint(), false);
  EXPECT_EQ(resumed.finished().size(), 3u);
  const StudyRunCount c = RunStudy(study, resumed, {.jobs = 2});
  EXPECT_EQ(c.skipped, 3);
  EXPECT_EQ(c.done, 5);
  EXPECT_EQ(Comparable(Path("cut.jsonl")), serial);
}

TEST_F(StudyTest, ResultsOfAnotherStudyAreRefusedUnlessForced) {
  const StudyConfig study = ParseStudyConfig(TinyStudy(), "s");
  { StudyResultsFile f(Path("r.jsonl"), study.name, study.Fingerprint(), false); }
  json edited = TinyStudy();
  edited["budget"] = 130;
  const StudyConfig changed = ParseStudyConfig(edited, "s");
  EXPECT_NE(changed.Fingerprint(), study.Fingerprint());
  try {
    StudyResultsFile f(Path("r.jsonl"), changed.name, changed.Fingerprint(), false);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("Use --force"), std::string::npos);
  }
  StudyResultsFile forced(Path("r.jsonl"), changed.name, changed.Fingerprint(), true);
  EXPECT_TRUE(std::filesystem::exists(Path("r.jsonl.old")));
  std::ofstream(Path("junk.jsonl")) << "hello\n";
  EXPECT_THROW(StudyResultsFile::ReadRecords(Path("junk.jsonl")), ConfigError);
}

TEST_F(StudyTest, ReportHasTablesAndFigures) {
  const StudyConfig study = ParseStudyConfig(TinyStudy(), "s");
  StudyResultsFile results(Path("r.jsonl"), study.name, study.Fingerprint(), false);
  RunStudy(study, results, {.jobs = 2});
  const auto records = StudyResultsFile::ReadRecords(Path("r.jsonl"));
  const StudyStatistics stats = ComputeStudyStatistics(records);
  ASSERT_EQ(stats.cells.size(), 4u);
  ASSERT_EQ(stats.pairs.size(), 2u);  // one pair per case
  for (const auto& c : stats.cells) {
    EXPECT_EQ(c.runs, 2);
    EXPECT_LE(c.best, c.median);
    EXPECT_LE(c.median, c.worst);
  }
  const std::string report = WriteStudyReport(Path("r.jsonl"), Path("report"));
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("| paper-circle | euler | abc | 2 |"), std::string::npos) << text.str();
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(std::filesystem::exists(Path("report/paper-circle-euler-convergence.png")));
    EXPECT_TRUE(std::filesystem::exists(Path("report/short-lemniscate-euler-box.svg")));
  }
}

}  // namespace
}  // namespace kinetune::toolbox

namespace kinetune::toolbox {
namespace {

// Every shipped study reads; those that name optional solvers (ceres, ipopt, pagmo_*) or
// integrators (cvode) may fail only because this test binary has them not linked in.
TEST(ShippedStudies, AllParse) {
  const std::filesystem::path dir = std::filesystem::path(KINETUNE_SOURCE_DIR) / "examples/studies";
  int parsed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    try {
      const StudyConfig study = LoadStudyConfig(entry.path().string());
      EXPECT_FALSE(EnumerateRuns(study).empty());
      ++parsed;
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      EXPECT_TRUE(message.find("unknown solver 'ceres'") != std::string::npos ||
                  message.find("unknown solver 'ipopt'") != std::string::npos ||
                  message.find("unknown solver 'pagmo_") != std::string::npos ||
                  message.find("\"cvode\"") != std::string::npos)
          << entry.path() << ": " << message;
    }
  }
  EXPECT_GE(parsed, 2);
}

}  // namespace
}  // namespace kinetune::toolbox

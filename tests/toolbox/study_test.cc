// The grid engine (records in run order, independent of the thread count, seeded per run,
// statistics by hand, its results files) and the studies on it: config errors, determinism
// across job counts, resume after an interruption (including a torn last line), refusal of
// another study's results, and the report.

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <gtest/gtest.h>

#include "common/temp_path.h"

#include "kinetune/solvers/benchmarks.h"
#include "kinetune/toolbox/config/study_config.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/study/grid.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/study_report.h"
#include "kinetune/toolbox/study/study_results.h"
#include "kinetune/toolbox/study/study_runner.h"

namespace kinetune::toolbox {
namespace {

using nlohmann::json;

json TinyStudy() {
  return json::parse(R"({
    "name": "tiny", "seed": 7, "seeds": 2, "budget": 120,
    "cases": ["paper-circle",
              {"extends": "paper-lemniscate", "name": "short-lemniscate", "horizon": 40}],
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

// Two solvers on two benchmarks: small and fast, but stochastic, so seeds matter.
Grid SmallGrid() {
  Grid g;
  g.variants = {
      {"abc", "abc", {{"preset", std::string("kinetune")}, {"max_evaluations", 300.0}}, ""},
      {"cfa", "cfa", {{"preset", std::string("kinetune")}, {"max_evaluations", 200.0}}, ""}};
  for (const auto& [name, n] : {std::pair<std::string, int>{"sphere", 4}, {"rastrigin", 3}}) {
    std::string error;
    std::shared_ptr<const solvers::Problem> p = solvers::MakeBenchmark(name, n, &error);
    EXPECT_TRUE(p) << error;
    g.problems.push_back({name + "-" + std::to_string(n), p});
  }
  return g;
}

// Everything of a record but its wall time.
auto Outcome(const GridRecord& r) {
  return std::tie(r.variant, r.problem, r.seed, r.finished, r.ok, r.message, r.best_f, r.best_x,
                  r.evaluations, r.iterations, r.termination, r.counters, r.history,
                  r.stage_evaluations, r.stage_best_f, r.stage_spread, r.options);
}

TEST(Grid, RunsAreVariantThenProblemThenSeed) {
  const Grid g = SmallGrid();
  const std::vector<GridRun> runs = GridRuns(g, SeedRange(3, 5));
  ASSERT_EQ(runs.size(), 12u);
  auto is = [](const GridRun& r, int v, int p, std::uint64_t s) {
    return r.variant == v && r.problem == p && r.seed == s;
  };
  EXPECT_TRUE(is(runs[0], 0, 0, 5));
  EXPECT_TRUE(is(runs[2], 0, 0, 7));
  EXPECT_TRUE(is(runs[3], 0, 1, 5));
  EXPECT_TRUE(is(runs[6], 1, 0, 5));
  EXPECT_TRUE(is(runs[11], 1, 1, 7));
}

TEST(Grid, RecordsFollowTheRunsWhateverTheThreadCount) {
  const Grid g = SmallGrid();
  const std::vector<GridRun> runs = GridRuns(g, SeedRange(3));
  const std::vector<GridRecord> one = RunGrid(g, runs, {.threads = 1});
  const std::vector<GridRecord> three = RunGrid(g, runs, {.threads = 3});
  // The same runs listed backwards: record i is always of run i.
  const std::vector<GridRun> backwards(runs.rbegin(), runs.rend());
  const std::vector<GridRecord> reversed = RunGrid(g, backwards, {.threads = 2});
  ASSERT_EQ(one.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(one[i].variant, runs[i].variant);
    EXPECT_EQ(one[i].problem, runs[i].problem);
    EXPECT_EQ(one[i].seed, runs[i].seed);
    EXPECT_TRUE(one[i].finished);
    EXPECT_TRUE(one[i].ok);
    // Seeded per run, serial inside.
    EXPECT_EQ(std::get<double>(one[i].options.at("seed")), static_cast<double>(runs[i].seed));
    EXPECT_EQ(std::get<bool>(one[i].options.at("parallel")), false);
    EXPECT_TRUE(Outcome(one[i]) == Outcome(three[i]));
    EXPECT_TRUE(Outcome(one[i]) == Outcome(reversed[runs.size() - 1 - i]));
  }
  EXPECT_NE(one[0].best_x, one[1].best_x);  // another seed, another run
  const std::vector<const GridRecord*> cell = Cell(one, 1, 1);
  ASSERT_EQ(cell.size(), 3u);
  EXPECT_EQ(cell[0], &one[9]);
  EXPECT_EQ(cell[2], &one[11]);
}

TEST(Grid, OnRecordSeesEachFinishedRunOnceAndItsErrorStopsTheGrid) {
  const Grid g = SmallGrid();
  const std::vector<GridRun> runs = GridRuns(g, SeedRange(2));
  std::mutex mutex;
  std::multiset<std::size_t> seen;
  GridOptions options{.threads = 2};
  options.on_record = [&](std::size_t i, const GridRecord& r) {
    EXPECT_EQ(r.seed, runs[i].seed);
    std::lock_guard<std::mutex> lock(mutex);
    seen.insert(i);
  };
  RunGrid(g, runs, options);
  EXPECT_EQ(seen, (std::multiset<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7}));

  options.on_record = [](std::size_t, const GridRecord&) { throw std::runtime_error("disk full"); };
  try {
    RunGrid(g, runs, options);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "disk full");
  }
}

TEST(Grid, BadVariantFailsBeforeAnyRunAndStopRunsNothing) {
  Grid g = SmallGrid();
  int calls = 0;
  GridOptions options{.threads = 1};
  options.on_record = [&](std::size_t, const GridRecord&) { ++calls; };
  g.variants.push_back({"typo", "abc", {{"populaton", 3.0}}, ""});
  try {
    RunGrid(g, GridRuns(g, SeedRange(1)), options);
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("variant 'typo': "), std::string::npos) << e.what();
  }
  g.variants.pop_back();
  const std::atomic<bool> stop{true};
  options.stop = &stop;
  const std::vector<GridRecord> records = RunGrid(g, GridRuns(g, SeedRange(1)), options);
  EXPECT_EQ(calls, 0);
  for (const GridRecord& r : records) EXPECT_FALSE(r.finished);
  EXPECT_TRUE(Cell(records, 0, 0).empty());
}

// A cell of four runs (and one run of another cell, one unfinished) with numbers to check by
// hand. Best J 0.4, 0.1, 0.3, 0.2 (seeds 4, 1, 3, 2): median (0.2 + 0.3) / 2 = 0.25; the
// quartiles by linear interpolation at positions 0.75 and 2.25 of the sorted values:
// 0.1 + 0.75 (0.2 - 0.1) = 0.175 and 0.3 + 0.25 (0.4 - 0.3) = 0.325.
std::vector<GridRecord> HandRecords() {
  std::vector<GridRecord> records;
  const double f[4] = {0.4, 0.1, 0.3, 0.2};
  const std::uint64_t seed[4] = {4, 1, 3, 2};
  for (int i = 0; i < 4; ++i) {
    GridRecord r;
    r.seed = seed[i];
    r.finished = true;
    r.ok = i != 2;
    r.best_f = f[i];
    r.evaluations = 100 * (i + 1);
    r.wall_time_s = i + 1;
    r.history = {{10, 1.0}, {50, f[i] + 0.5}, {r.evaluations, f[i]}};
    records.push_back(r);
  }
  GridRecord other = records[0];
  other.variant = 1;
  records.push_back(other);
  GridRecord unfinished = records[0];
  unfinished.finished = false;
  unfinished.best_f = -1;
  records.push_back(unfinished);
  return records;
}

TEST(Grid, CellStatisticsByHand) {
  const std::vector<GridRecord> records = HandRecords();
  const std::vector<const GridRecord*> cell = Cell(records, 0, 0);
  ASSERT_EQ(cell.size(), 4u);
  EXPECT_EQ(cell[0]->seed, 1u);
  EXPECT_EQ(cell[3]->seed, 4u);
  const CellStats s = Summarize(cell);
  EXPECT_EQ(s.count, 4);
  EXPECT_EQ(s.failures, 1);
  EXPECT_DOUBLE_EQ(s.median, 0.25);
  EXPECT_DOUBLE_EQ(s.q1, 0.175);
  EXPECT_DOUBLE_EQ(s.q3, 0.325);
  EXPECT_EQ(s.min, 0.1);
  EXPECT_EQ(s.max, 0.4);
  EXPECT_DOUBLE_EQ(s.median_evaluations, 250);  // of 100, 200, 300, 400
  EXPECT_EQ(s.max_evaluations, 400);
  EXPECT_DOUBLE_EQ(s.median_wall_s, 2.5);
  EXPECT_DOUBLE_EQ(s.total_wall_s, 10);
  // Best-so-far after 50 evaluations: f + 0.5 for every run, median 0.75; before any: inf.
  EXPECT_DOUBLE_EQ(MedianBestAt(cell, 50), 0.75);
  // After 250: seeds 1 and 4 have ended (0.1, 0.4), seeds 2 and 3 are at f + 0.5 (0.7, 0.8).
  EXPECT_DOUBLE_EQ(MedianBestAt(cell, 250), 0.55);
  EXPECT_TRUE(std::isinf(MedianBestAt(cell, 5)));
  EXPECT_EQ(Summarize({}).count, 0);
}

TEST(Grid, RunsCsvHasEveryRecordInOrder) {
  Grid g;
  g.variants = {{"a, quoted", "abc", {}, ""}};
  g.problems = {{"p", nullptr}};
  GridRecord r;
  r.seed = 3;
  r.best_f = 0.1;
  r.evaluations = 40;
  r.iterations = 2;
  r.wall_time_s = 0.5;
  r.termination = "budget_exhausted";
  r.stage_evaluations = {10, 30};
  r.stage_best_f = {0.5, 0.1};
  r.counters = {{"x", 1}, {"y", 2}};
  const std::string row =
      "\"a, quoted\",abc,p,3,0.10000000000000001,40,2,0.5,budget_exhausted,10;30,"
      "0.5;0.10000000000000001,x=1;y=2\n";
  EXPECT_EQ(RunsCsv(g, {r}, /*header=*/false), row);
  const std::string csv = RunsCsv(g, {r, r});
  EXPECT_EQ(csv.rfind("# kinetune ", 0), 0u);
  EXPECT_EQ(csv.substr(csv.size() - 2 * row.size()), row + row);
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
  EXPECT_EQ(ErrorOf(j),
            "study.json: budget = 0; must be an integer >= 1 (objective evaluations per run)");
  j = TinyStudy();
  j["solvers"][1]["label"] = "abc";
  EXPECT_EQ(ErrorOf(j),
            "study.json: solvers[1].label = \"abc\" is used twice; every solver entry needs its "
            "own label");
  j = TinyStudy();
  j["solvers"][0]["name"] = "simplex";
  EXPECT_NE(ErrorOf(j).find("unknown solver 'simplex'; valid solvers:"), std::string::npos)
      << ErrorOf(j);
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

TEST_F(StudyTest, RunsAreTheGridEnginesRuns) {
  const StudyConfig study = ParseStudyConfig(TinyStudy(), "s");
  const std::vector<StudyRun> runs = EnumerateRuns(study);
  const StudyGrid g = MakeStudyGrid(study, runs);
  ASSERT_EQ(g.grid.problems.size(), 2u);  // one per (case, integrator)
  EXPECT_EQ(g.grid.problems[1].name, "short-lemniscate/euler");
  ASSERT_EQ(g.grid.variants.size(), 2u);  // one per solver entry, its budget included
  EXPECT_EQ(std::get<double>(g.grid.variants[1].options.at("max_evaluations")), 100.0);
  ASSERT_EQ(g.runs.size(), runs.size());
  StudyResultsFile results(Path("r.jsonl"), study.name, study.Fingerprint(), false);
  RunStudy(study, results, {.jobs = 2});
  const auto recorded = Comparable(Path("r.jsonl"));
  for (std::size_t i : {std::size_t{0}, std::size_t{7}}) {
    const GridRecord r = RunOne(g.grid, g.runs[i]);
    const json& line = recorded.at(runs[i].key);
    EXPECT_EQ(r.seed, runs[i].seed);
    EXPECT_EQ(line["J"].get<double>(), r.best_f);
    EXPECT_EQ(line["evaluations"].get<std::int64_t>(), r.evaluations);
    EXPECT_EQ(line["options"].dump(), OptionMapJson(r.options).dump());  // NaN is written null
    EXPECT_EQ(line["history"].size(), r.history.size());
  }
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
    EXPECT_LE(c.min, c.median);
    EXPECT_LE(c.median, c.max);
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

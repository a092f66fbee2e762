// A study's budget binds: named with only a budget, every solver family spends it
// or ends for a reason its record states; "restarts": "fill_budget" makes a local solver spend
// it too; a wall-time budget works alone and records the machine; the study file's new keys
// are read strictly.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "common/temp_path.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/study_config.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/study/study_results.h"
#include "kinetune/toolbox/study/study_runner.h"

namespace kinetune::toolbox {
namespace {

using nlohmann::json;

bool Registered(const std::string& name) {
  const auto names = solvers::SolverNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string ErrorOf(const json& j) {
  try {
    ParseStudyConfig(j, "study.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

class StudyBudget : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = kinetune::test_support::TestTempPath("kinetune-study-budget");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::vector<json> Run(const json& study_json) {
    const StudyConfig study = ParseStudyConfig(study_json, "s");
    StudyResultsFile results((dir_ / "r.jsonl").string(), study.name, study.Fingerprint(), true);
    RunStudy(study, results, {.jobs = 2});
    return StudyResultsFile::ReadRecords((dir_ / "r.jsonl").string());
  }
  std::filesystem::path dir_;
};

TEST_F(StudyBudget, OnlyABudgetAndSolverNamesSpendTheBudgetInEveryFamily) {
  json study = json::parse(R"({"name": "budget", "seed": 3, "budget": 600,
      "cases": [{"extends": "paper-circle", "name": "short-circle", "horizon": 30}],
      "solvers": [{"name": "firefly"}, {"name": "abc"}, {"name": "cfa_abc"}]})");
  // Each family that was built: pagmo, the local solvers (restarted to fill the budget), a
  // hybrid.
  for (const char* name : {"pagmo_de", "pagmo_pso", "pagmo_sga", "pagmo_abc"}) {
    if (Registered(name)) study["solvers"].push_back({{"name", name}});
  }
  for (const char* name : {"ceres", "ipopt"}) {
    if (Registered(name)) study["solvers"].push_back({{"name", name}, {"restarts", "fill_budget"}});
  }
  if (Registered("cfa_abc_then_ceres"))
    study["solvers"].push_back({{"name", "cfa_abc_then_ceres"}});
  const std::vector<json> records = Run(study);
  ASSERT_EQ(records.size(), study["solvers"].size());
  for (const json& r : records) {
    SCOPED_TRACE(r["label"].get<std::string>() + ": " + r["message"].get<std::string>());
    const std::string termination = r["termination"];
    if (termination == "converged") {
      // A reason of its own, stated; only the polish of a hybrid may end so here.
      EXPECT_EQ(r["solver"], "cfa_abc_then_ceres");
      EXPECT_NE(r["message"].get<std::string>().find("converged"), std::string::npos);
      continue;
    }
    EXPECT_EQ(termination, "budget_exhausted");
    // Exact for the native and pagmo solvers; a local solver may finish its last iteration.
    EXPECT_GE(r["evaluations"].get<std::int64_t>(), 600);
    if (r["solver"] != "ceres" && r["solver"] != "ipopt" && r["solver"] != "cfa_abc_then_ceres") {
      EXPECT_EQ(r["evaluations"].get<std::int64_t>(), 600);
    }
  }
}

TEST_F(StudyBudget, AWallTimeBudgetAloneEndsTheRunsAndRecordsTheMachine) {
  const json study = json::parse(R"({"name": "equal-time", "time_limit_s": 0.3,
      "cases": [{"extends": "paper-circle", "name": "short-circle", "horizon": 30}],
      "solvers": [{"name": "abc"}]})");
  const StudyConfig parsed = ParseStudyConfig(study, "s");
  EXPECT_EQ(parsed.solvers[0].budget, 0);
  EXPECT_EQ(parsed.solvers[0].time_limit_s, 0.3);
  const std::vector<json> records = Run(study);
  ASSERT_EQ(records.size(), 1u);
  // The time limit ended it, not ABC's default cap of 100 iterations. (How many iterations fit
  // in 0.3 s depends on the machine: 62 under ThreadSanitizer; the evaluation-budget tests
  // above show the cap lifted by count.)
  EXPECT_EQ(records[0]["termination"], "time_limit") << records[0]["message"];
  EXPECT_FALSE(records[0]["machine"].get<std::string>().empty());
  json header;
  StudyResultsFile::ReadRecords((dir_ / "r.jsonl").string(), &header);
  EXPECT_NE(header["machine"].get<std::string>().find("logical cores"), std::string::npos);
}

TEST_F(StudyBudget, NewKeysAreReadStrictly) {
  const json base = json::parse(R"({"name": "s", "budget": 100, "cases": ["paper-circle"],
                                    "solvers": [{"name": "abc"}]})");
  json j = base;
  j["solvers"][0]["restarts"] = "often";
  EXPECT_EQ(ErrorOf(j),
            "study.json: solvers[0].restarts = \"often\"; must be \"none\" or "
            "\"fill_budget\" (restarts of a local solver)");
  j = base;
  j["solvers"][0]["restarts"] = "fill_budget";
  EXPECT_EQ(ErrorOf(j),
            "study.json: solvers[0].restarts: solver 'abc' has no restarts (allowed "
            "for the local solvers ceres and ipopt)");
  j = base;
  j["solvers"][0]["options"] = {{"time_limit_s", 3}};
  EXPECT_NE(ErrorOf(j).find("options.time_limit_s is set by the study"), std::string::npos)
      << ErrorOf(j);
  j = base;
  j["time_limit_s"] = -1;
  EXPECT_NE(ErrorOf(j).find("time_limit_s = -1; must be a number of seconds >= 0"),
            std::string::npos)
      << ErrorOf(j);
  j = base;
  j.erase("budget");
  EXPECT_NE(ErrorOf(j).find("budget"), std::string::npos) << ErrorOf(j);
}

}  // namespace
}  // namespace kinetune::toolbox

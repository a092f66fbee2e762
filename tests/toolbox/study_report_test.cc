// The study report from a results file written by hand: evaluation counts as integers, runs
// under budget flagged with their reason, the anytime table, the profiles, and figure labels
// that are names (noenhanced: "cfa_abc" is not "cfa" with a subscript "a").

#include "kinetune/toolbox/study/study_report.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/temp_path.h"
#include "kinetune/toolbox/study/study_results.h"

namespace kinetune::toolbox {
namespace {

using nlohmann::json;

std::string Read(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

json RunRecord(const std::string& label, int seed_index, std::int64_t evaluations,
               const std::string& termination, json history, double J) {
  return json{{"key", "c/euler/" + label + "/" + std::to_string(seed_index)},
              {"case", "c"},
              {"integrator", "euler"},
              {"label", label},
              {"solver", label},
              {"seed_index", seed_index},
              {"budget", 20000},
              {"J", J},
              {"evaluations", evaluations},
              {"wall_time_s", 0.5},
              {"termination", termination},
              {"message", termination == "converged" ? "converged (ceres CONVERGENCE): tiny step"
                                                     : "20000 evaluations, budget 20000"},
              {"history", std::move(history)},
              {"options", {{"max_iterations", 0.0}, {"abc.max_iterations", 0.0}}}};
}

class StudyReport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = kinetune::test_support::TestTempPath("kinetune-study-report");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::ofstream out(dir_ / "results.jsonl");
    out << json{{"format", "kinetune-study-results-1"},
                {"study", "s"},
                {"fingerprint", "f"},
                {"machine", "a test machine"}}
               .dump()
        << "\n";
    // cfa_abc spends the budget; ceres converges at 19,230 and 700 evaluations.
    const json spent = json::parse("[[20, 5.0], [1000, 1.0], [2000, 0.5], [20000, 0.25]]");
    out << RunRecord("cfa_abc", 0, 20000, "budget_exhausted", spent, 0.25).dump() << "\n"
        << RunRecord("cfa_abc", 1, 20000, "budget_exhausted", spent, 0.25).dump() << "\n"
        << RunRecord("ceres", 0, 19230, "converged", json::parse("[[1, 3.0], [19230, 0.5]]"), 0.5)
               .dump()
        << "\n"
        << RunRecord("ceres", 1, 700, "converged", json::parse("[[1, 3.0], [700, 2.0]]"), 2.0)
               .dump()
        << "\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(StudyReport, CountsAreIntegersAndUnderBudgetRunsAreFlaggedWithTheirReason) {
  const std::string report =
      Read(WriteStudyReport((dir_ / "results.jsonl").string(), (dir_ / "report").string()));
  // median of 19230 and 700: 9965; no "1.923e+04" anywhere.
  EXPECT_NE(report.find("| 20000 | 9965 | **2** |"), std::string::npos) << report;
  EXPECT_NE(report.find("| 20000 | 20000 | 0 |"), std::string::npos) << report;
  EXPECT_EQ(report.find("e+0"), std::string::npos) << report;
  EXPECT_NE(report.find("| c | euler | ceres | 2 of 2 | converged 2 | converged (ceres "
                        "CONVERGENCE): tiny step |"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("Machine: a test machine."), std::string::npos);
  EXPECT_NE(report.find("| cfa_abc | cfa_abc | none: the budget |"), std::string::npos) << report;
}

TEST_F(StudyReport, AnytimeTableGivesTheMedianBestSoFarAtFractionsOfTheBudget) {
  const StudyStatistics stats =
      ComputeStudyStatistics(StudyResultsFile::ReadRecords((dir_ / "results.jsonl").string()));
  ASSERT_EQ(stats.cells.size(), 2u);
  const CellStatistics& ceres = stats.cells[0];
  const CellStatistics& cfa_abc = stats.cells[1];
  ASSERT_EQ(ceres.label, "ceres");
  // At 2,000 / 5,000 / 10,000 evaluations the ceres runs are at 3.0 and 2.0; at 20,000 at 0.5
  // and 2.0. The cfa_abc runs are at 0.5 from 2,000 on and end at 0.25.
  EXPECT_EQ(ceres.anytime, (std::vector<double>{2.5, 2.5, 2.5, 1.25}));
  EXPECT_EQ(cfa_abc.anytime, (std::vector<double>{0.5, 0.5, 0.5, 0.25}));
  EXPECT_EQ(ceres.under_budget, 2);
  EXPECT_EQ(cfa_abc.under_budget, 0);
  const std::string report =
      Read(WriteStudyReport((dir_ / "results.jsonl").string(), (dir_ / "report").string()));
  EXPECT_NE(report.find("| c | euler | ceres | 2.5 | 2.5 | 2.5 | 1.25 |"), std::string::npos)
      << report;
}

TEST_F(StudyReport, ProfilesAreInTheReportAndEveryLabelIsAName) {
  const std::string report =
      Read(WriteStudyReport((dir_ / "results.jsonl").string(), (dir_ / "report").string()));
  EXPECT_NE(report.find("## Performance and data profiles"), std::string::npos);
  EXPECT_NE(report.find("(profile-tol0.001-performance.png)"), std::string::npos) << report;
  EXPECT_NE(report.find("(profile-tol0.01-data.png)"), std::string::npos) << report;
  const std::string gp = Read(dir_ / "report/study.gp");
  int terminals = 0;
  std::istringstream lines(gp);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("set terminal", 0) != 0) continue;
    ++terminals;
    EXPECT_NE(line.find("noenhanced"), std::string::npos) << line;
  }
  EXPECT_GE(terminals, 4);  // PNG and SVG, of the case's figures and of the profiles
  EXPECT_NE(gp.find("title 'cfa_abc'"), std::string::npos);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "report/profile-tol0.001-performance.png"));
    EXPECT_TRUE(std::filesystem::exists(dir_ / "report/profile-tol0.01-data.svg"));
  }
}

}  // namespace
}  // namespace kinetune::toolbox

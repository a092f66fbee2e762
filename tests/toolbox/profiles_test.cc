// Performance (Dolan-Moré) and data (Moré-Wild) profiles against small examples computed by
// hand, and the profile tables of study records.

#include "kinetune/toolbox/study/profiles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "kinetune/toolbox/study/study_report.h"

namespace kinetune::toolbox {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Three problems, two solvers; by hand: ratios A = {1, 3, inf}, B = {2, 1, 1}.
ProfileTable HandTable() {
  ProfileTable t;
  t.solvers = {"A", "B"};
  t.problems = {"p1", "p2", "p3"};
  t.cost = {{100, 200}, {300, 100}, {kInf, 400}};
  return t;
}

TEST(Profiles, PerformanceProfileByHand) {
  const ProfileTable t = HandTable();
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 0, 1.0), 1.0 / 3);
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 0, 2.9), 1.0 / 3);
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 0, 3.0), 2.0 / 3);
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 0, kInf), 2.0 / 3);  // p3 never solved by A
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 1, 1.0), 2.0 / 3);
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 1, 1.99), 2.0 / 3);
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 1, 2.0), 1.0);
  EXPECT_EQ(PerformanceRatios(t, 0), (std::vector<double>{1, 3}));
  EXPECT_EQ(PerformanceRatios(t, 1), (std::vector<double>{1, 1, 2}));
}

TEST(Profiles, DataProfileByHand) {
  const ProfileTable t = HandTable();
  EXPECT_DOUBLE_EQ(DataProfile(t, 0, 99), 0.0);
  EXPECT_DOUBLE_EQ(DataProfile(t, 0, 100), 1.0 / 3);
  EXPECT_DOUBLE_EQ(DataProfile(t, 0, 300), 2.0 / 3);
  EXPECT_DOUBLE_EQ(DataProfile(t, 0, 1e9), 2.0 / 3);
  EXPECT_DOUBLE_EQ(DataProfile(t, 1, 100), 1.0 / 3);
  EXPECT_DOUBLE_EQ(DataProfile(t, 1, 200), 2.0 / 3);
  EXPECT_DOUBLE_EQ(DataProfile(t, 1, 400), 1.0);
}

TEST(Profiles, AProblemNoSolverSolvesCountsForNoneAndBadInputThrows) {
  ProfileTable t = HandTable();
  t.problems.push_back("p4");
  t.cost.push_back({kInf, kInf});
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 1, kInf), 0.75);
  EXPECT_DOUBLE_EQ(DataProfile(t, 1, kInf), 0.75);
  EXPECT_THROW(PerformanceProfile(t, 2, 1.0), std::invalid_argument);
  EXPECT_THROW(DataProfile(ProfileTable{{"A"}, {}, {}}, 0, 1.0), std::invalid_argument);
}

TEST(Profiles, ConvergenceTestOfMoreAndWild) {
  // f_L + tolerance (f_0 - f_L)
  EXPECT_DOUBLE_EQ(ConvergenceThreshold(5.0, 0.0, 0.1), 0.5);
  EXPECT_DOUBLE_EQ(ConvergenceThreshold(5.0, 1.0, 0.25), 2.0);
  const ProfileHistory h = {{10, 5.0}, {50, 1.0}, {90, 0.2}};
  EXPECT_EQ(EvaluationsToSolve(h, 0.5), 90);
  EXPECT_EQ(EvaluationsToSolve(h, 1.5), 50);
  EXPECT_EQ(EvaluationsToSolve(h, 1.0), 50);  // <=: the record at the threshold solves it
  EXPECT_EQ(EvaluationsToSolve(h, 0.1), kInf);
}

TEST(Profiles, StudyTablesByHand) {
  using nlohmann::json;
  auto record = [](const std::string& label, int seed_index, json history, double J) {
    return json{{"case", "c"},
                {"integrator", "euler"},
                {"label", label},
                {"seed_index", seed_index},
                {"history", std::move(history)},
                {"J", J}};
  };
  const std::vector<json> records = {
      record("a", 0, json::parse("[[20, 4.0], [100, 1.0], [200, 0.5]]"), 0.5),
      record("a", 1, json::parse("[[20, 6.0], [150, 0.6]]"), 0.6),
      record("b", 0, json::parse("[[20, 2.0], [50, 0.9], [400, 0.55]]"), 0.55),
      record("b", 1, json::parse("[[20, 8.0], [300, 2.0]]"), 2.0)};
  // f_0 = median(4, 6, 2, 8) = 5, f_L = 0.5; tolerance 0.1: solved at J <= 0.95.
  const std::vector<ProfileTable> tables = StudyProfileTables(records, {0.1});
  ASSERT_EQ(tables.size(), 1u);
  const ProfileTable& t = tables[0];
  EXPECT_EQ(t.solvers, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(t.problems, (std::vector<std::string>{"c/euler/0", "c/euler/1"}));
  EXPECT_EQ(t.cost, (std::vector<std::vector<double>>{{200, 50}, {150, kInf}}));
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 0, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 0, 4.0), 1.0);
  EXPECT_DOUBLE_EQ(PerformanceProfile(t, 1, kInf), 0.5);
}

}  // namespace
}  // namespace kinetune::toolbox

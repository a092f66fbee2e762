// Training suites: seeded and reproducible, within their bounds, and usable wherever cases are.

#include <cmath>
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/config/suite_config.h"

namespace kinetune::toolbox {
namespace {

using nlohmann::json;

json AllFamilies(int each) {
  json counts = json::object();
  for (const auto& f : SuiteFamilies()) counts[f] = each;
  return {{"seed", 7}, {"counts", counts}};
}

std::string ErrorOf(const json& j) {
  try {
    ParseSuiteConfig(j, "suite.json", "suite", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Suite, TheSameConfigGivesTheSameCasesAndAnotherSeedOthers) {
  const SuiteConfig s = ParseSuiteConfig(AllFamilies(3), "s", "suite", ".");
  const auto a = GenerateSuite(s);
  const auto b = GenerateSuite(ParseSuiteConfig(s.ToJson(), "s", "suite", "."));
  ASSERT_EQ(a.size(), 3 * SuiteFamilies().size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].ToJson(), b[i].ToJson()) << i;
  SuiteConfig other = s;
  other.seed = 8;
  const auto c = GenerateSuite(other);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NE(a[i].ToJson(), c[i].ToJson()) << i;
}

TEST(Suite, CasesAreNamedByFamilyAndDoNotDependOnOtherFamiliesCounts) {
  SuiteConfig s = ParseSuiteConfig(AllFamilies(2), "s", "suite", ".");
  const auto all = GenerateSuite(s);
  std::set<std::string> names;
  for (const auto& c : all) names.insert(c.name);
  EXPECT_EQ(names.size(), all.size());
  EXPECT_TRUE(names.count("suite-curve-1"));
  s.counts = {{"curve", 2}};
  const auto curves = GenerateSuite(s);
  ASSERT_EQ(curves.size(), 2u);
  for (const auto& c : all) {
    if (c.name == "suite-curve-1") {
      EXPECT_EQ(c.ToJson(), curves[1].ToJson());
    }
  }
}

TEST(Suite, EveryPathDrivesForwardsWithinTheBoundsFromAnOffsetStart) {
  json j = AllFamilies(6);
  j["speed_mps"] = {0.03, 0.2};
  j["max_turn_rate_radps"] = 0.9;
  j["max_curvature_1pm"] = 12.0;
  j["horizon_s"] = {60, 90};
  j["offset"] = {{"position_m", 0.5}, {"heading_rad", 1.0}};
  const SuiteConfig s = ParseSuiteConfig(j, "s", "suite", ".");
  for (const CaseConfig& c : GenerateSuite(s)) {
    const double horizon_s = c.timing.horizon * c.timing.dt_s;
    EXPECT_GE(horizon_s, 60.0 - c.timing.dt_s) << c.name;
    EXPECT_LE(horizon_s, 90.0 + c.timing.dt_s) << c.name;
    const auto path = MakeTrajectory(c.trajectory);
    const auto reference = SampleCaseReference(c);  // covers the horizon (throws otherwise)
    const models::ReferenceSample start = path->At(0.0);
    EXPECT_LE(std::hypot(c.initial_pose.x - start.pose.x, c.initial_pose.y - start.pose.y), 0.5)
        << c.name;
    EXPECT_LE(std::abs(c.initial_pose.theta - start.pose.theta), 1.0) << c.name;
    double max_speed = 0.0;
    for (const auto& r : *reference) {
      // A lemniscate slows down at its tips: only the upper bound holds everywhere.
      EXPECT_GE(r.twist.v, c.trajectory.type == "lemniscate" ? 0.0 : 0.03 - 1e-12) << c.name;
      EXPECT_LE(r.twist.v, 0.2 + 1e-12) << c.name;
      EXPECT_LE(std::abs(r.twist.omega), 0.9 + 1e-9) << c.name;
      EXPECT_LE(std::abs(r.twist.omega), 12.0 * r.twist.v + 1e-9) << c.name;
      max_speed = std::max(max_speed, r.twist.v);
    }
    EXPECT_GE(max_speed, 0.03) << c.name;
  }
}

TEST(Suite, CirclesTurnBothWays) {
  json j = {{"seed", 3}, {"counts", {{"circle", 24}}}};
  int clockwise = 0;
  for (const CaseConfig& c : GenerateSuite(ParseSuiteConfig(j, "s", "suite", "."))) {
    clockwise += c.trajectory.circle.angular_rate_radps < 0;
  }
  EXPECT_GT(clockwise, 4);
  EXPECT_LT(clockwise, 20);
}

TEST(Suite, InvalidFieldsNameTheFieldAndTheRule) {
  EXPECT_EQ(ErrorOf({{"counts", {{"circle", 0}}}}),
            "suite.json: suite.counts = {\"circle\":0}; must be at least one case, families: "
            "circle, figure_eight, weave, lane_change, curve, straight");
  EXPECT_NE(ErrorOf({{"counts", {{"spiral", 2}}}}).find("suite.counts.spiral"), std::string::npos);
  EXPECT_NE(ErrorOf({{"speed_mps", {0.2, 0.1}}}).find("suite.speed_mps"), std::string::npos);
  EXPECT_NE(ErrorOf({{"speed_mps", 0.1}}).find("a pair [lo, hi]"), std::string::npos);
  EXPECT_NE(ErrorOf({{"max_turn_rate_radps", -1}}).find("suite.max_turn_rate_radps"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"offset", {{"heading_rad", 4}}}}).find("suite.offset.heading_rad"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"seed", 1.5}}).find("suite.seed"), std::string::npos);
  EXPECT_NE(ErrorOf({{"colour", "red"}}).find("colour"), std::string::npos);
  EXPECT_NE(ErrorOf({{"case_weights", "inverse"}}).find("suite.case_weights"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"case", "no-such-case.json"}}).find("suite.case"), std::string::npos);
}

TEST(Suite, CaseWeightsAreUniformByDefaultAndRoundTrip) {
  const SuiteConfig plain = ParseSuiteConfig(AllFamilies(1), "s", "suite", ".");
  EXPECT_EQ(plain.case_weights, "uniform");
  EXPECT_FALSE(plain.ToJson().contains("case_weights"));  // the default is not written
  json j = AllFamilies(1);
  j["case_weights"] = "kanayama";
  const SuiteConfig weighted = ParseSuiteConfig(j, "s", "suite", ".");
  EXPECT_EQ(weighted.case_weights, "kanayama");
  EXPECT_EQ(ParseSuiteConfig(weighted.ToJson(), "s", "suite", ".").case_weights, "kanayama");
  // The option weights the cases; it does not change them.
  const auto a = GenerateSuite(plain);
  const auto b = GenerateSuite(weighted);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].ToJson(), b[i].ToJson()) << i;
}

TEST(Suite, ADesignOverASuiteHasItsCasesAndValidationCases) {
  const json d = {{"name", "general"},
                  {"suite", {{"seed", 1}, {"counts", {{"circle", 2}, {"curve", 3}}}}},
                  {"validation_suite", {{"name", "held-out"}, {"seed", 2},
                                        {"counts", {{"weave", 2}}}}},
                  {"solver", {{"name", "cfa_abc"}}}};
  const DesignConfig c = ParseDesignConfig(d, "d.json");
  ASSERT_EQ(c.cases.size(), 5u);
  EXPECT_EQ(c.cases[0].config.name, "suite-circle-0");
  ASSERT_EQ(c.validation_cases.size(), 2u);
  EXPECT_EQ(c.validation_cases[1].name, "held-out-weave-1");
  // The config's JSON keeps the suites, and reads back to the same cases.
  const DesignConfig again = ParseDesignConfig(c.ToJson(), "again.json");
  ASSERT_EQ(again.cases.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(again.cases[i].config.ToJson(), c.cases[i].config.ToJson());
  }
  EXPECT_EQ(again.validation_cases.size(), 2u);
  json both = d;
  both["case"] = "paper-circle";
  try {
    ParseDesignConfig(both, "d.json");
    ADD_FAILURE() << "case and suite together were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not several"), std::string::npos) << e.what();
  }
}

TEST(Suite, ATwistProfileCaseRoundTripsThroughJson) {
  const SuiteConfig s = ParseSuiteConfig(json{{"counts", {{"lane_change", 2}, {"curve", 2}}}},
                                         "s", "suite", ".");
  for (const CaseConfig& c : GenerateSuite(s)) {
    const json j = c.ToJson();
    EXPECT_EQ(ParseCaseConfig(j, "x").ToJson(), j) << c.name;
    const auto a = SampleCaseReference(c);
    const auto b = SampleCaseReference(ParseCaseConfig(j, "x"));
    for (std::size_t k = 0; k < a->size(); ++k) EXPECT_EQ((*a)[k].pose.x, (*b)[k].pose.x);
  }
}

}  // namespace
}  // namespace kinetune::toolbox

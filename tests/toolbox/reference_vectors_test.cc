// J and every side metric against the independent implementation's values
// (tests/data/reference-vectors.json), for both cases, both integrators, both vectors and the
// option variants. Tolerance 1e-12 relative, as the data's README advises.

#include <cmath>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "test_vectors.h"

namespace kinetune::toolbox {
namespace {

nlohmann::json ReferenceData() {
  std::ifstream in(std::string(KINETUNE_TEST_DATA_DIR) + "/reference-vectors.json");
  EXPECT_TRUE(in.good());
  return nlohmann::json::parse(in);
}

double Value(const nlohmann::json& v) { return std::stod(v.get<std::string>()); }

CaseConfig CaseFor(const nlohmann::json& entry) {
  CaseConfig c = PresetCase("paper-" + entry["case"].get<std::string>());
  c.integrator = entry["integrator"] == "arc" ? "exact_zoh" : "euler";
  return c;
}

std::vector<double> WeightsFor(const nlohmann::json& entry) {
  return entry["weights"] == "zero" ? testing::ZeroVector() : testing::TestVector();
}

void ExpectRelative(double got, double expected, double rel, const std::string& what) {
  EXPECT_NEAR(got, expected, rel * std::max(1.0, std::abs(expected))) << what;
}

TEST(ReferenceVectors, JAndSideMetricsMatchTheIndependentImplementation) {
  const auto data = ReferenceData();
  ASSERT_EQ(data["results"].size(), 8u);
  for (const auto& entry : data["results"]) {
    const std::string label = entry["case"].get<std::string>() + "/" +
                              entry["integrator"].get<std::string>() + "/" +
                              entry["weights"].get<std::string>();
    const auto loop = BuildClosedLoop<double>(CaseFor(entry));
    const auto w = WeightsFor(entry);
    const TrackingMetrics m = ComputeMetrics(*loop, w);
    ExpectRelative(m.J, Value(entry["J"]), 1e-12, label + " J");
    ExpectRelative(TrackingCost<double>(*loop, w), Value(entry["J"]), 1e-12, label + " cost");
    ExpectRelative(m.mse_ex, Value(entry["mse_ex"]), 1e-12, label + " mse_ex");
    ExpectRelative(m.mse_ey, Value(entry["mse_ey"]), 1e-12, label + " mse_ey");
    ExpectRelative(m.mse_eth, Value(entry["mse_eth"]), 1e-12, label + " mse_eth");
    ExpectRelative(m.max_pos_err, Value(entry["max_pos_err"]), 1e-12, label + " max_pos_err");
    ExpectRelative(m.final_err_pos, Value(entry["final_err_pos"]), 1e-12, label + " final");
    ExpectRelative(m.effort_mean_sq_wheel, Value(entry["effort_mean_sq_wheel"]), 1e-12,
                   label + " effort");
    ExpectRelative(m.q_final.x, Value(entry["q_final"][0]), 1e-12, label + " q_final.x");
    ExpectRelative(m.q_final.y, Value(entry["q_final"][1]), 1e-12, label + " q_final.y");
    ExpectRelative(m.q_final.theta, Value(entry["q_final"][2]), 1e-12, label + " q_final.theta");
  }
}

TEST(ReferenceVectors, OptionVariants) {
  const auto data = ReferenceData();
  ASSERT_EQ(data["option_variants"].size(), 7u);
  for (const auto& entry : data["option_variants"]) {
    CaseConfig c = CaseFor(entry);
    std::string label = c.name;
    if (entry.contains("lead")) {
      c.timing.reference_lead = entry["lead"].get<int>();
      label += " lead " + std::to_string(c.timing.reference_lead);
    }
    if (entry.contains("heading")) {
      c.heading = models::HeadingModeFromString(entry["heading"].get<std::string>());
      label += " heading " + entry["heading"].get<std::string>();
    }
    if (entry.contains("vmax")) {
      c.controller.Get<MlpKind>().wheel_speed_limit_mps = entry["vmax"].get<double>();
      label += " vmax";
    }
    const auto w = WeightsFor(entry);
    const double j = TrackingCost<double>(*BuildClosedLoop<double>(c), w);
    // The data's README warns that some closed loops are chaotic: rounding differences grow
    // along the rollout. Measure this entry's conditioning by moving the start 4 ulps and
    // allow ten times the change that causes (never less strict than 1e-12 relative). Only
    // the saturated circle is affected: a 4-ulp start moves its J by about 1e-8 relative, and
    // glibc's exp, tanh and Eigen's vector exp give three J's that differ by as much.
    CaseConfig moved = c;
    moved.initial_pose.x = std::nextafter(std::nextafter(c.initial_pose.x, 2.0), 2.0);
    moved.initial_pose.x = std::nextafter(std::nextafter(moved.initial_pose.x, 2.0), 2.0);
    const double sensitivity =
        std::abs(TrackingCost<double>(*BuildClosedLoop<double>(moved), w) - j);
    const double expected = Value(entry["J"]);
    EXPECT_NEAR(j, expected, std::max(1e-12 * expected, 10 * sensitivity))
        << label << " (sensitivity to a 4-ulp start: " << sensitivity << ")";
    if (!entry.contains("vmax") || entry["case"] != "circle") {
      EXPECT_NEAR(j, expected, 1e-12 * expected) << label << ": well-conditioned entries";
    }
  }
}

// With zero weights the robot never moves, so J has a closed form from the path alone:
// J = 1/(2N) sum_k |r(t_{k+1}) - q0|^2 with the heading difference wrapped.
TEST(ZeroController, JEqualsTheClosedForm) {
  for (const std::string name : {"paper-circle", "paper-lemniscate"}) {
    const CaseConfig c = PresetCase(name);
    const auto loop = BuildClosedLoop<double>(c);
    const auto path = MakeTrajectory(c.trajectory);
    const int n = c.timing.horizon;
    double sum = 0;
    for (int k = 0; k < n; ++k) {
      const auto r = path->At((k + 1) * c.timing.dt_s).pose;
      const double dth = std::remainder(r.theta - c.initial_pose.theta, 2 * std::numbers::pi);
      sum += std::pow(r.x - c.initial_pose.x, 2) + std::pow(r.y - c.initial_pose.y, 2) +
             dth * dth;
    }
    const double closed_form = sum / (2 * n);
    EXPECT_NEAR(TrackingCost<double>(*loop, testing::ZeroVector()), closed_form,
                1e-13 * closed_form)
        << name;
  }
}

}  // namespace
}  // namespace kinetune::toolbox

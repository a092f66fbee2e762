// The kanayama_residual controller kind: Kanayama's law plus a network's correction.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "kinetune/models/residual_controller.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"

namespace kinetune::toolbox {
namespace {

const std::vector<double> kGains = {1.0, 4.0, 2.0};

CaseConfig ResidualCase() {
  CaseConfig c = PresetCase("paper-lemniscate");
  KanayamaResidualKind kind;
  kind.network.hidden_size = 5;
  c.controller.kind = kind;
  return c;
}

// With the network's weights all zero its correction is exactly zero, so the loop is
// Kanayama's law's, bit for bit: the law's tuning is a point of the residual's search space.
TEST(KanayamaResidual, AZeroNetworkIsKanayamasLaw) {
  const CaseConfig residual = ResidualCase();
  CaseConfig law = residual;
  law.controller.kind = KanayamaKind{};
  const auto loop = BuildClosedLoop<double>(residual);
  ASSERT_EQ(loop->NumParameters(), 3 + residual.controller.Get<KanayamaResidualKind>()
                                           .network.NumParameters());
  std::vector<double> x(static_cast<std::size_t>(loop->NumParameters()), 0.0);
  std::copy(kGains.begin(), kGains.end(), x.begin());
  EXPECT_EQ(TrackingCost<double>(*loop, x),
            TrackingCost<double>(*BuildClosedLoop<double>(law), kGains));
  // And a network that is not zero changes it.
  x.back() = 0.05;  // B2[1]: a constant correction of the left wheel
  EXPECT_NE(TrackingCost<double>(*loop, x),
            TrackingCost<double>(*BuildClosedLoop<double>(law), kGains));
}

// The correction is added to the law's wheel speeds, then the sum is saturated.
TEST(KanayamaResidual, TheSumIsSaturated) {
  CaseConfig c = ResidualCase();
  c.controller.Get<KanayamaResidualKind>().wheel_speed_limit_mps = 0.2;
  c.controller.Get<KanayamaResidualKind>().network.output = models::ControllerOutput::kWheelSpeeds;
  const auto loop = BuildClosedLoop<double>(c);
  std::vector<double> x(static_cast<std::size_t>(loop->NumParameters()), 0.0);
  std::copy(kGains.begin(), kGains.end(), x.begin());
  x[x.size() - 2] = -1.0;  // B2[0] subtracted: +1 m/s on the right wheel
  double max_right = 0, max_left = 0;
  loop->Run(std::span<const double>(x), [&](const models::StepRecord<double>& s) {
    max_right = std::max(max_right, std::abs(s.command.right));
    max_left = std::max(max_left, std::abs(s.command.left));
  });
  EXPECT_EQ(max_right, 0.2);
  EXPECT_LE(max_left, 0.2);
}

TEST(KanayamaResidual, ConfigRoundTripsAndBadFieldsAreNamed) {
  const CaseConfig c = ResidualCase();
  const nlohmann::json j = c.ToJson();
  EXPECT_EQ(j["controller"]["type"], "kanayama_residual");
  EXPECT_EQ(j["controller"]["network"]["hidden_size"], 5);
  EXPECT_EQ(ParseCaseConfig(j, "case.json").ToJson(), j);

  const auto error_of = [&](const std::string& key, const nlohmann::json& value,
                            bool in_network) {
    nlohmann::json bad = j;
    (in_network ? bad["controller"]["network"] : bad["controller"])[key] = value;
    try {
      ParseCaseConfig(bad, "case.json");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("wheel_speed_limit_mps", 0.3, true)
                .find("controller.network.wheel_speed_limit_mps"),
            std::string::npos);
  EXPECT_NE(error_of("output", "feedforward_twist", true).find("controller.network.output"),
            std::string::npos);
  EXPECT_NE(error_of("depth", 2, true).find("depth"), std::string::npos);
  EXPECT_NE(error_of("wheel_speed_limit_mps", -1, false)
                .find("controller.wheel_speed_limit_mps"),
            std::string::npos);
  EXPECT_NE(error_of("gain_bound", 0, false).find("controller.gain_bound"), std::string::npos);
  EXPECT_NE(error_of("hidden_size", 0, true).find("hidden_size"), std::string::npos);
}

}  // namespace
}  // namespace kinetune::toolbox

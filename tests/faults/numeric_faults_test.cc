// Fault injection, numbers: NaN, +-infinity and 1e300 controller weights, and a rollout that
// diverges whatever the controller. Documented behaviour (docs/errors.md): such a rollout's
// J is +infinity on every integrator (never NaN, never an exception, never a finite number);
// `kinetune evaluate` reports "J": null, "finite": false with exit 0; a design whose every
// candidate diverges fails with non_finite_start, exit 1, and writes no output folder.

#include <cmath>
#include <limits>

#include "cli_harness.h"
#include "kinetune/models/integrator_registry.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::faults {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kCircleWeights = 189;  // paper MLP: 8 inputs, 17 hidden, 2 outputs

struct Poison {
  const char* name;
  std::vector<double> weights;
};

std::vector<Poison> PoisonedWeights() {
  std::vector<double> zero(kCircleWeights, 0.0);
  auto one = [&](int index, double value) {
    std::vector<double> w = zero;
    w[index] = value;
    return w;
  };
  return {{"nan_hidden_weight", one(5, kNaN)},
          {"plus_inf_hidden_weight", one(5, kInf)},
          {"minus_inf_output_bias", one(187, -kInf)},
          {"all_1e300", std::vector<double>(kCircleWeights, 1e300)},
          {"all_minus_1e300", std::vector<double>(kCircleWeights, -1e300)},
          {"output_biases_1e300", [&] {
             std::vector<double> w = one(187, 1e300);
             w[188] = -1e300;
             return w;
           }()}};
}

TEST(NumericFaults, PoisonedWeightsScoreInfinityOnEveryIntegrator) {
  for (const std::string& integrator : models::IntegratorNames()) {
    for (const char* preset : {"paper-circle", "paper-lemniscate"}) {
      toolbox::CaseConfig c = toolbox::PresetCase(preset);
      c.integrator = integrator;
      const toolbox::TrackingProblem problem(c);
      ASSERT_EQ(problem.Dimension(), kCircleWeights);
      for (const Poison& p : PoisonedWeights()) {
        EXPECT_EQ(problem.Evaluate(p.weights), kInf)
            << integrator << " " << preset << " " << p.name;
      }
    }
  }
}

TEST(NumericFaults, PoisonedGradientIsInfinityNeverNaN) {
  for (const std::string& integrator : models::IntegratorNames()) {
    toolbox::CaseConfig c = toolbox::PresetCase("paper-circle");
    c.integrator = integrator;
    const toolbox::TrackingProblem problem(c);
    if (!problem.HasGradient()) continue;
    for (const Poison& p : PoisonedWeights()) {
      std::vector<double> g(kCircleWeights, 0.0);
      EXPECT_EQ(problem.EvaluateWithGradient(p.weights, g), kInf) << integrator << " " << p.name;
      for (double v : g) ASSERT_FALSE(std::isnan(v)) << integrator << " " << p.name;
    }
  }
}

class NumericCli : public FaultTest {};

TEST_F(NumericCli, EvaluateReportsNullJForPoisonedWeights) {
  for (const Poison& p : PoisonedWeights()) {
    std::ostringstream text;
    text.precision(17);
    for (double w : p.weights) text << w << "\n";  // "nan", "inf", "-inf" are legal entries
    Write("w.txt", text.str());
    for (const char* integrator : {"euler", "exact_zoh"}) {
      const CliResult r = Kinetune("evaluate --case paper-circle --integrator " +
                                   std::string(integrator) + " --weights " + Path("w.txt"));
      ASSERT_EQ(r.status, 0) << p.name << ": " << r.out;
      const auto j = nlohmann::json::parse(r.out);
      EXPECT_TRUE(j["J"].is_null()) << p.name;
      EXPECT_EQ(j["finite"], false) << p.name;
    }
  }
}

// A reference 1e200 m away: the squared error overflows whatever the controller does.
void WriteFarAwayCase(const std::string& dir_path) {
  std::ostringstream csv;
  csv << "t,x,y,theta\n";
  for (int k = 0; k <= 20; ++k) csv << 0.5 * k << ",1e200," << k << ",0\n";
  std::ofstream(dir_path + "/far.csv") << csv.str();
  std::ofstream(dir_path + "/far.json")
      << R"({"extends": "paper-circle", "name": "far", "horizon": 12,
             "trajectory": {"type": "csv", "file": "far.csv"}})";
  std::ofstream(dir_path + "/far-design.json")
      << R"({"name": "far", "case": "far.json", "solver": {"name": "abc"}, "budget": 200})";
}

TEST_F(NumericCli, DesignWhoseEveryRolloutDivergesFailsAndWritesNothing) {
  WriteFarAwayCase(dir_.string());
  const CliResult e = Kinetune("evaluate --case " + Path("far.json") + " --weights " +
                               std::string(KINETUNE_SOURCE_DIR) + "/examples/weights/zero.txt");
  ASSERT_EQ(e.status, 0) << e.out;
  EXPECT_TRUE(nlohmann::json::parse(e.out)["J"].is_null());
  const CliResult r = Kinetune("design " + Path("far-design.json") + " --quiet --no-figures " +
                               "--output " + Path("out"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("design 'far' failed: non_finite_start"), std::string::npos) << r.out;
  EXPECT_EQ(Entries(), (std::vector<std::string>{"far-design.json", "far.csv", "far.json"}));
}

}  // namespace
}  // namespace kinetune::faults

// The receding horizon over a controller's commands (models/receding_horizon.h):
// its cost against a hand-written rollout, its gradient against central differences, the
// optimiser against its start and against the open-loop bound (an independent problem and
// solver: with a horizon as long as the case, the receding horizon is the open-loop optimum),
// and the toolbox around it (config fields and errors, no derivatives or SIMD lanes, the same
// value however a problem evaluates it, a design that trains without it, the exporter that
// writes it beside the controller).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/models/cholesky_solve.h"
#include "kinetune/models/receding_horizon.h"
#include "kinetune/models/tracking_error.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/general_design.h"
#include "kinetune/toolbox/design/design.h"
#include "kinetune/toolbox/export/controller_files.h"
#include "kinetune/toolbox/export/export_source.h"
#include "kinetune/toolbox/problem/open_loop_bound.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune {
namespace {

using models::HorizonProblem;
using models::ReferenceSample;

struct Instance {
  std::vector<ReferenceSample> targets;
  HorizonProblem problem;
  std::vector<double> u;
};

// A random horizon: targets along a curve near the start, commands inside the box.
Instance RandomInstance(int steps, double rate_weight, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Instance in;
  for (int j = 0; j < steps; ++j) {
    const double t = 0.5 * (j + 1);
    in.targets.push_back(
        {{0.1 * t + 0.05 * unit(rng), 0.3 * std::sin(0.2 * t) + 0.05 * unit(rng),
          0.4 * unit(rng) + (j == steps / 2 ? 2.9 : 0.0)},  // one heading near the wrap
         {0.1, 0.0}});
  }
  in.problem.pose = {0.2 * unit(rng), 0.2 * unit(rng), unit(rng)};
  in.problem.previous = {0.1 * unit(rng), 0.1 * unit(rng)};
  in.problem.targets = in.targets;
  in.problem.wheel_limit_mps = 0.5;
  in.problem.rate_weight = rate_weight;
  for (int i = 0; i < 2 * steps; ++i) in.u.push_back(0.4 * unit(rng));
  return in;
}

// The same instance behind servos with time constant tau, their speeds at t_k `servo`.
Instance Lagged(Instance in, double tau, models::WheelSpeeds<double> servo) {
  in.problem.lag = models::ServoLagOver(tau, in.problem.dt_s);
  in.problem.servo = servo;
  return in;
}

// The cost written out from its definition, pose by pose; a lagging servo's speed from the
// step response w(t) = r + (w0 - r) exp(-t / tau), its mean over the period integrated here.
double CostByHand(const HorizonProblem& p, const std::vector<double>& u, double tau = 0) {
  double x = p.pose.x, y = p.pose.y, th = p.pose.theta, cost = 0;
  double last_r = p.previous.right, last_l = p.previous.left;
  double servo_r = p.servo.right, servo_l = p.servo.left;
  for (int j = 0; j < p.Steps(); ++j) {
    double r = u[2 * j], l = u[2 * j + 1];
    cost += p.rate_weight * ((r - last_r) * (r - last_r) + (l - last_l) * (l - last_l));
    last_r = r;
    last_l = l;
    if (tau > 0) {
      const double decay = std::exp(-p.dt_s / tau);
      const double mean = tau / p.dt_s * (1 - decay);
      const double target_r = r, target_l = l;
      r = target_r + (servo_r - target_r) * mean;
      l = target_l + (servo_l - target_l) * mean;
      servo_r = target_r + (servo_r - target_r) * decay;
      servo_l = target_l + (servo_l - target_l) * decay;
    }
    const double v = (r + l) / 2, w = (r - l) / p.robot.axle_length_m;
    x += v * std::cos(th) * p.dt_s;
    y += v * std::sin(th) * p.dt_s;
    th += w * p.dt_s;
    const auto& t = p.targets[j].pose;
    const double eth = models::WrapAngle(t.theta - th);
    const double weight = j == p.Steps() - 1 ? p.terminal_weight : 1.0;
    cost += weight * ((t.x - x) * (t.x - x) + (t.y - y) * (t.y - y) + eth * eth);
  }
  return cost;
}

TEST(RecedingHorizon, CostIsTheHorizonsErrorAndRateTerm) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Instance in = RandomInstance(12, seed == 1 ? 0.0 : 5.0, seed);
    EXPECT_NEAR(models::HorizonCost(in.problem, in.u), CostByHand(in.problem, in.u),
                1e-13 * CostByHand(in.problem, in.u));
    // Behind lagging servos, moving from speeds of their own.
    const double tau = 0.05 * seed;
    const Instance lagged = Lagged(in, tau, {0.2, -0.1});
    EXPECT_NEAR(models::HorizonCost(lagged.problem, lagged.u),
                CostByHand(lagged.problem, lagged.u, tau),
                1e-12 * CostByHand(lagged.problem, lagged.u, tau));
    EXPECT_NE(models::HorizonCost(lagged.problem, lagged.u), models::HorizonCost(in.problem, in.u));
    // The last pose weighed W_h times.
    Instance ended = lagged;
    ended.problem.terminal_weight = 7.5;
    EXPECT_NEAR(models::HorizonCost(ended.problem, ended.u),
                CostByHand(ended.problem, ended.u, tau),
                1e-12 * CostByHand(ended.problem, ended.u, tau));
    EXPECT_GT(models::HorizonCost(ended.problem, ended.u),
              models::HorizonCost(lagged.problem, lagged.u));
  }
}

TEST(RecedingHorizon, GradientMatchesCentralDifferences) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const Instance plain = RandomInstance(seed % 5 == 0 ? models::RecedingHorizonParams::kMaxSteps
                                                        : 9,
                                          seed % 2 == 0 ? 0.0 : 5.0, seed);
    // Seeds 6-10 behind lagging servos (the lag's state carries every earlier command); seeds
    // 3, 4, 8 and 9 with the last pose weighed more.
    Instance in = seed > 5 ? Lagged(plain, 0.03 * seed, {0.1, 0.3}) : plain;
    if (seed % 5 == 3 || seed % 5 == 4) in.problem.terminal_weight = 4.0 * seed;
    std::vector<double> gradient(in.u.size());
    models::HorizonGradient(in.problem, in.u, gradient);
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < in.u.size(); ++i) {
      const double h = 1e-6;
      std::vector<double> up = in.u, down = in.u;
      up[i] += h;
      down[i] -= h;
      const double fd =
          (models::HorizonCost(in.problem, up) - models::HorizonCost(in.problem, down)) / (2 * h);
      worst = std::max(worst, std::abs(fd - gradient[i]));
      scale = std::max(scale, std::abs(fd));
    }
    EXPECT_LT(worst, 1e-7 * std::max(1.0, scale)) << "seed " << seed;
  }
}

TEST(RecedingHorizon, OptimiserLowersTheCostWithinTheBoxToAStationaryPoint) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const Instance in = RandomInstance(10, 5.0, seed);
    std::vector<double> u = in.u;
    const double start = models::HorizonCost(in.problem, u);
    const double end = models::MinimiseHorizon(in.problem, 200, u);
    EXPECT_LE(end, start);
    EXPECT_DOUBLE_EQ(end, models::HorizonCost(in.problem, u));
    // A second run from the result gains nothing: it stopped at a point, not on a budget.
    std::vector<double> again = u;
    EXPECT_GE(models::MinimiseHorizon(in.problem, 200, again), end * (1 - 1e-10));
    std::vector<double> gradient(u.size());
    models::HorizonGradient(in.problem, u, gradient);
    for (std::size_t i = 0; i < u.size(); ++i) {
      ASSERT_LE(std::abs(u[i]), 0.5);
      // Projected gradient: zero inside the box, pointing out at an active bound. The
      // optimiser stops when a step gains less than 1e-12 of the cost, i.e. at |g| of about
      // 1e-6 sqrt(cost |H|): 1e-5 here.
      if (u[i] > -0.5 && u[i] < 0.5) {
        EXPECT_LT(std::abs(gradient[i]), 1e-5 * std::max(1.0, end))
            << "seed " << seed << ", entry " << i;
      } else {
        EXPECT_LE(gradient[i] * u[i], 1e-9) << "seed " << seed << ", entry " << i;
      }
    }
  }
}

// The horizon's linear solve (cholesky_solve.h), which the exported horizon repeats: it solves
// a positive definite system to rounding, and refuses one that is not (or holds a NaN).
TEST(RecedingHorizon, CholeskySolveSolvesPositiveDefiniteSystemsAndRefusesOthers) {
  constexpr int kN = 2 * models::RecedingHorizonParams::kMaxSteps;
  constexpr int kStride = kN + 3;  // a row stride beyond n is honoured
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> g(kN * kN), a(kN * kStride, 0.0), b(kN);
  for (double& v : g) v = unit(rng);
  for (int i = 0; i < kN; ++i) {  // A = G G^T + 0.1 I
    for (int j = 0; j < kN; ++j) {
      double sum = i == j ? 0.1 : 0.0;
      for (int k = 0; k < kN; ++k) sum += g[i * kN + k] * g[j * kN + k];
      a[i * kStride + j] = sum;
    }
    b[i] = unit(rng);
  }
  std::vector<double> factor = a, x = b;
  ASSERT_TRUE(models::CholeskySolve(factor.data(), kN, kStride, x.data()));
  double worst = 0, scale = 0;
  for (int i = 0; i < kN; ++i) {
    double ax = 0;
    for (int j = 0; j < kN; ++j) ax += a[i * kStride + j] * x[j];
    worst = std::max(worst, std::abs(ax - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  EXPECT_LT(worst, 1e-12 * scale) << worst;
  std::vector<double> indefinite = {1.0, 2.0, 2.0, 1.0}, rhs = {1.0, 1.0};
  EXPECT_FALSE(models::CholeskySolve(indefinite.data(), 2, 2, rhs.data()));
  std::vector<double> not_a_number = {std::nan(""), 0.0, 0.0, 1.0};
  EXPECT_FALSE(models::CholeskySolve(not_a_number.data(), 2, 2, rhs.data()));
}

toolbox::CaseConfig ShortCase(int horizon) {
  toolbox::CaseConfig c = toolbox::PresetCase("paper-circle");
  c.timing.horizon = horizon;
  c.initial_pose = {1.05, 0.1, 1.4};
  c.actuators.max_wheel_speed_mps = 0.5;
  return c;
}

TEST(RecedingHorizon, HorizonOfTheWholeCaseIsTheOpenLoopOptimum) {
  // From step 0 the horizon covers every pose J counts, so the loop applies the open-loop
  // optimum of the whole case (and later steps re-solve what remains of it from its tail).
  toolbox::CaseConfig c = ShortCase(16);
  c.controller.kind = toolbox::KanayamaKind{};
  c.controller.receding_horizon = {.steps = 15, .rate_weight = 0.0, .max_iterations = 200};
  const auto loop = toolbox::BuildClosedLoop<double>(c);
  const std::vector<double> gains = {1.0, 4.0, 2.0};
  const double refined = toolbox::ComputeMetrics(*loop, gains, {}).J;
  toolbox::OpenLoopBoundOptions options = toolbox::ReportBoundOptions();
  options.wheel_speed_bound_mps = 0.5;
  const toolbox::OpenLoopBound bound = toolbox::ComputeOpenLoopBound(c, options);
  EXPECT_NEAR(refined, bound.J, 1e-7 * bound.J);
  c.controller.receding_horizon = {};
  EXPECT_GT(toolbox::ComputeMetrics(*toolbox::BuildClosedLoop<double>(c), gains, {}).J,
            1.1 * refined);
}

TEST(RecedingHorizon, RefinedNetworkScoresBelowItsOwnCommands) {
  toolbox::CaseConfig c = toolbox::GeneralTwoHertzDesign().suite->base;
  ASSERT_TRUE(c.controller.receding_horizon.Enabled());
  c.timing.horizon = 40;
  c.initial_pose = {1.3, -0.4, 2.2};
  const auto refined = toolbox::BuildClosedLoop<double>(c);
  toolbox::CaseConfig plain_case = c;
  plain_case.controller.receding_horizon = {};
  const auto plain = toolbox::BuildClosedLoop<double>(plain_case);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-0.3, 0.3);
  std::vector<double> x(static_cast<std::size_t>(plain->NumParameters()));
  for (double& w : x) w = unit(rng);
  // The horizon's cost is the objective's over its steps: what it applies predicts less.
  const toolbox::TrackingMetrics with = toolbox::ComputeMetrics(*refined, x, c.objective_terms);
  const toolbox::TrackingMetrics without =
      toolbox::ComputeMetrics(*plain, x, c.objective_terms);
  EXPECT_LT(with.objective, without.objective);
  EXPECT_LE(with.max_wheel_speed, 0.5);
}

TEST(RecedingHorizon, ProblemEvaluatesWithoutDerivativesOrLanesTheSameWayEveryTime) {
  toolbox::CaseConfig c = toolbox::GeneralTwoHertzDesign().suite->base;
  c.timing.horizon = 30;
  std::vector<toolbox::TrackingCase> cases;
  for (int i = 0; i < 4; ++i) {
    c.name = "case-" + std::to_string(i);
    c.initial_pose = {1.0 + 0.1 * i, -0.3, 1.2 + 0.2 * i};
    cases.push_back(toolbox::MakeTrackingCase(c));
  }
  EXPECT_FALSE(models::BatchRolloutSupports(*cases[0].loop));
  const toolbox::TrackingProblem problem(cases);
  EXPECT_FALSE(problem.HasGradient());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  std::vector<std::vector<double>> xs(3, std::vector<double>(problem.Dimension()));
  for (auto& x : xs) {
    for (double& w : x) w = unit(rng);
  }
  std::vector<const double*> rows;
  for (const auto& x : xs) rows.push_back(x.data());
  std::vector<double> batch(xs.size());
  problem.EvaluateBatch(rows, batch);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    double by_hand = 0;
    for (const auto& tc : problem.cases()) {
      by_hand += toolbox::ComputeMetrics(*tc.loop, xs[i], tc.terms).objective;
    }
    EXPECT_EQ(problem.Evaluate(xs[i]), batch[i]);
    EXPECT_NEAR(problem.Evaluate(xs[i]), by_hand / 4, 1e-15 * by_hand);
  }
}

std::string error_of_case(const nlohmann::json& j) {
  try {
    toolbox::ParseCaseConfig(j, "test");
  } catch (const toolbox::ConfigError& e) {
    return std::string(e.what());
  }
  return std::string("accepted");
}

TEST(RecedingHorizon, ConfigFieldsRoundTripAndBadValuesNameTheField) {
  toolbox::CaseConfig c = toolbox::GeneralTwoHertzDesign().suite->base;
  const nlohmann::json j = c.ToJson();
  ASSERT_TRUE(j["controller"].contains("receding_horizon"));
  EXPECT_EQ(toolbox::ParseCaseConfig(j, "test").ToJson(), j);
  const auto error_of = [&j](const char* key, const nlohmann::json& value) {
    nlohmann::json bad = j;
    if (value.is_null()) {
      bad["controller"]["receding_horizon"].erase(key);
    } else {
      bad["controller"]["receding_horizon"][key] = value;
    }
    try {
      toolbox::ParseCaseConfig(bad, "test");
    } catch (const toolbox::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error_of("steps", 0).find("receding_horizon.steps"), std::string::npos);
  EXPECT_NE(error_of("steps", 41).find("1..40"), std::string::npos);
  EXPECT_NE(error_of("steps", nullptr).find("receding_horizon.steps"), std::string::npos);
  EXPECT_NE(error_of("rate_weight", -1).find("receding_horizon.rate_weight"), std::string::npos);
  EXPECT_NE(error_of("max_iterations", 0).find("receding_horizon.max_iterations"),
            std::string::npos);
  EXPECT_NE(error_of("terminal_weight", 0.5).find("receding_horizon.terminal_weight"),
            std::string::npos);
  nlohmann::json ended = j;
  ended["controller"]["receding_horizon"]["terminal_weight"] = 25.0;
  EXPECT_EQ(toolbox::ParseCaseConfig(ended, "test").controller.receding_horizon.terminal_weight,
            25.0);
  EXPECT_EQ(toolbox::ParseCaseConfig(ended, "test").ToJson(), ended);
  EXPECT_NE(error_of("horizon", 3).find("horizon"), std::string::npos);  // unknown key
  nlohmann::json delayed = j;
  delayed["robot"]["actuation_delay_steps"] = 1;
  EXPECT_NE(error_of_case(delayed).find("robot.actuation_delay_steps = 0"), std::string::npos);
  nlohmann::json ramped = j;
  ramped["robot"]["max_wheel_acceleration_mps2"] = 2.0;
  EXPECT_NE(error_of_case(ramped).find("robot.max_wheel_acceleration_mps2 = 0"),
            std::string::npos);
  // A servo lag is a disturbance the horizon corrects step by step, as on the physics plant.
  nlohmann::json lagged = j;
  lagged["robot"]["servo_time_constant_s"] = 0.05;
  EXPECT_EQ(toolbox::ParseCaseConfig(lagged, "test").ToJson(), lagged);
}

TEST(RecedingHorizon, DesignTrainsTheControllerAloneAndReportsItUnderTheHorizon) {
  toolbox::CaseConfig c = ShortCase(24);
  c.controller.kind = toolbox::KanayamaKind{};
  c.controller.receding_horizon = {.steps = 8, .rate_weight = 1.0, .max_iterations = 30};
  toolbox::DesignConfig d = toolbox::KanayamaTuningDesign({c}, 400);
  d.cases.front().config.controller.receding_horizon = c.controller.receding_horizon;
  EXPECT_TRUE(toolbox::HasRecedingHorizon(d));
  EXPECT_TRUE(toolbox::MakeDesignProblem(d).HasGradient());  // the horizon is not trained
  toolbox::DesignRunOptions options;
  options.open_loop_bound = false;
  const toolbox::DesignResult r = toolbox::RunDesign(d, options);
  ASSERT_TRUE(r.Ok());
  const auto loop = toolbox::BuildClosedLoop<double>(d.cases.front().config);
  EXPECT_EQ(r.J, toolbox::ComputeMetrics(*loop, r.summary.best_x, {}).J);
  toolbox::CaseConfig plain = d.cases.front().config;
  plain.controller.receding_horizon = {};
  EXPECT_EQ(r.objective, toolbox::TrackingProblem(std::vector<toolbox::TrackingCase>{
                                                     toolbox::MakeTrackingCase(plain)})
                             .Evaluate(r.summary.best_x));
}

TEST(RecedingHorizon, ExporterWritesTheHorizonWithTheController) {
  // The exported code carries the horizon (its closed loop is tests/export's).
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "kinetune-receding-horizon-export";
  std::filesystem::create_directories(dir);
  toolbox::CaseConfig c = toolbox::GeneralTwoHertzDesign().suite->base;
  const std::size_t n =
      static_cast<std::size_t>(toolbox::BuildClosedLoop<double>(c)->NumParameters());
  const nlohmann::json record = {{"case", c.ToJson()}, {"weights", std::vector<double>(n, 0.0)}};
  const std::string file = (dir / "controller.json").string();
  std::ofstream(file) << record.dump();
  const toolbox::ExportSource source = toolbox::LoadExportSource(file, "");
  std::filesystem::remove_all(dir);
  EXPECT_TRUE(source.config.controller.receding_horizon.Enabled());
  std::vector<std::string> names;
  for (const toolbox::ExportedFile& f :
       toolbox::ControllerFiles(source, {toolbox::ExportLanguage::kC,
                                         toolbox::ExportPrecision::kDouble})) {
    names.push_back(f.name);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"kt_controller.h", "kt_controller.c",
                                             "kt_horizon.h", "kt_horizon.c"}));
}

}  // namespace
}  // namespace kinetune

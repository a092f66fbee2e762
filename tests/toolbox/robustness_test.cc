// kinetune robustness: the perturbed loop, the sampler, the evaluation's reproducibility
// (same seed, same bits, any thread count), its statistics and its option checks.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/cli_runner.h"
#include <nlohmann/json.hpp>

#include "common/temp_path.h"

#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/general_design.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/perturbation_sampler.h"
#include "kinetune/toolbox/robustness/robustness_evaluation.h"
#include "kinetune/toolbox/robustness/robustness_statistics.h"

namespace kinetune::toolbox {
namespace {

const std::vector<double> kGains = {1.0, 4.0, 2.0};  // Kanayama's law, untuned

std::vector<CaseConfig> KanayamaCases() {
  std::vector<CaseConfig> cases;
  for (const char* name : {"paper-circle", "paper-lemniscate"}) {
    CaseConfig c = PresetCase(name);
    c.controller.kind = KanayamaKind{};
    cases.push_back(c);
  }
  return cases;
}

RobustnessOptions NoPerturbation() {
  RobustnessOptions o;
  static_cast<PerturbationSizes&>(o) = PerturbationSizes::Nominal();
  return o;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// An evaluation and its runs, kept by a RunCollector (the evaluation itself keeps only J).
struct Evaluated : RobustnessResult {
  std::vector<std::vector<RunOutcome>> runs;  // [path][sample]
};

Evaluated Evaluate(const std::vector<CaseConfig>& cases, const std::vector<double>& w,
                   const RobustnessOptions& o) {
  RunCollector collector;
  RobustnessResult r = EvaluateRobustness(cases, w, o, RobustnessRunOptions{.runs = &collector});
  Evaluated e;
  static_cast<RobustnessResult&>(e) = std::move(r);
  e.runs = collector.runs();
  return e;
}

double RunJ(const models::ClosedLoop<double>& loop, const models::LoopPerturbation& p) {
  double sum_sq = 0;
  loop.Run(std::span<const double>(kGains), p, [&](const models::StepRecord<double>& s) {
    sum_sq += s.error.x * s.error.x + s.error.y * s.error.y + s.error.theta * s.error.theta;
  });
  return sum_sq * (0.5 / loop.timing().horizon);
}

TEST(PerturbationSizes, NominalHasEverySizeZero) {
  // Every field, as WriteJson names them: a size added later must be zeroed by Nominal() too.
  nlohmann::json defaults, nominal;
  PerturbationSizes{}.WriteJson(&defaults);
  PerturbationSizes::Nominal().WriteJson(&nominal);
  ASSERT_EQ(nominal.size(), defaults.size());
  for (const auto& [key, value] : nominal.items()) {
    EXPECT_EQ(value.get<double>(), 0.0) << key;
    EXPECT_GT(defaults.at(key).get<double>(), 0.0) << key;
  }
}

TEST(PerturbedLoop, ZeroPerturbationIsTheNominalRolloutBitForBit) {
  for (const CaseConfig& c : KanayamaCases()) {
    const auto loop = BuildClosedLoop<double>(c);
    const double nominal = TrackingCost<double>(*loop, kGains);
    const int n = c.timing.horizon;
    std::vector<double> pose(3 * n, 0.0), wheels(2 * n, 0.0);
    models::LoopPerturbation zero;  // unit gains, explicit zero noise: the perturbed code path
    zero.pose_noise = pose;
    zero.wheel_speed_noise = wheels;
    EXPECT_TRUE(SameBits(RunJ(*loop, zero), nominal)) << c.name;
    EXPECT_TRUE(SameBits(RunJ(*loop, models::LoopPerturbation{}), nominal)) << c.name;
  }
}

TEST(PerturbedLoop, EachPerturbationChangesTheRolloutAndBadSizesThrow) {
  const CaseConfig c = KanayamaCases().front();
  const auto loop = BuildClosedLoop<double>(c);
  const double nominal = TrackingCost<double>(*loop, kGains);
  const int n = c.timing.horizon;
  models::LoopPerturbation gain;
  gain.wheel_speed_gain = {1.05, 0.95};
  EXPECT_NE(RunJ(*loop, gain), nominal);
  std::vector<double> pose(3 * n, 0.0);
  pose[2] = 0.1;  // the controller sees a heading 0.1 rad off at k = 0
  models::LoopPerturbation measured;
  measured.pose_noise = pose;
  EXPECT_NE(RunJ(*loop, measured), nominal);
  // The recorded pose is the true one: its first sample is the case's initial pose.
  loop->Run(std::span<const double>(kGains), measured, [&](const models::StepRecord<double>& s) {
    if (s.k == 0) {
      EXPECT_EQ(s.pose.theta, c.initial_pose.theta);
    }
  });
  std::vector<double> short_noise(2 * n - 1, 0.0);
  models::LoopPerturbation bad;
  bad.wheel_speed_noise = short_noise;
  EXPECT_THROW(RunJ(*loop, bad), std::invalid_argument);
}

TEST(PerturbationSampler, DrawsAreInRangeAndSampleIsTheSameRobotOnEveryPath) {
  RobustnessOptions o;
  models::DiffDriveParams robot;
  const models::Pose<double> start{1.0, -2.0, 0.5};
  for (int i = 0; i < 200; ++i) {
    const std::uint64_t seed = SampleSeed(7, i);
    const RealRobotSample s = DrawRealRobot(o, seed, robot, start);
    EXPECT_LE(std::abs(s.robot.axle_length_m / robot.axle_length_m - 1), o.axle_length_error);
    for (double g : s.wheel_speed_gain) EXPECT_LE(std::abs(g - 1), o.wheel_radius_error);
    EXPECT_LE(std::abs(s.initial_pose.x - start.x), o.position_offset_m);
    EXPECT_LE(std::abs(s.initial_pose.y - start.y), o.position_offset_m);
    EXPECT_LE(std::abs(s.initial_pose.theta - start.theta), o.heading_offset_rad);
    const RealRobotSample again = DrawRealRobot(o, seed, robot, start);
    EXPECT_EQ(again.robot.axle_length_m, s.robot.axle_length_m);
    EXPECT_EQ(again.wheel_speed_gain, s.wheel_speed_gain);
  }
  EXPECT_NE(SampleSeed(7, 0), SampleSeed(7, 1));
  EXPECT_NE(SampleSeed(7, 0), SampleSeed(8, 0));
}

TEST(PerturbationSampler, BoxMullerDeviatesAreStandardNormal) {
  solvers::Rng rng(123);
  std::vector<double> z(20001);
  FillNormal(rng, 2.0, z);
  double mean = 0, sq = 0;
  for (double v : z) mean += v;
  mean /= z.size();
  for (double v : z) sq += (v - mean) * (v - mean);
  const double sd = std::sqrt(sq / (z.size() - 1));
  // Standard errors: 2 / sqrt(n) = 0.014 for the mean, about 0.01 for the deviation.
  EXPECT_NEAR(mean, 0.0, 0.06);
  EXPECT_NEAR(sd, 2.0, 0.05);
}

TEST(PerturbationSampler, FillNormalIsBoxMullerPairAfterPair) {
  // The blocked fill (sin and cos in SIMD lanes) against StandardNormalPair's libm calls, bit
  // for bit: odd and even sizes, within one block of pairs and over several.
  for (const std::size_t size : {1u, 2u, 7u, 128u, 129u, 1001u}) {
    solvers::Rng filled_rng(99), paired_rng(99);
    std::vector<double> filled(size);
    FillNormal(filled_rng, 0.3, filled);
    for (std::size_t i = 0; i < size; i += 2) {
      double z0 = 0, z1 = 0;
      StandardNormalPair(paired_rng, &z0, &z1);
      EXPECT_TRUE(SameBits(filled[i], z0 * 0.3)) << size << " " << i;
      if (i + 1 < size) {
        EXPECT_TRUE(SameBits(filled[i + 1], z1 * 0.3)) << size << " " << i + 1;
      }
    }
    EXPECT_EQ(filled_rng(), paired_rng()) << "the same draws: " << size;
  }
}

TEST(Robustness, SameSeedSameBitsWhateverTheThreadCount) {
  RobustnessOptions o;
  o.samples = 12;
  o.jobs = 1;
  const Evaluated one = Evaluate(KanayamaCases(), kGains, o);
  o.jobs = 3;
  const Evaluated three = Evaluate(KanayamaCases(), kGains, o);
  ASSERT_EQ(one.paths.size(), 2u);
  bool any_differs_from_nominal = false;
  for (std::size_t p = 0; p < one.paths.size(); ++p) {
    for (int i = 0; i < o.samples; ++i) {
      EXPECT_TRUE(SameBits(one.runs[p][i].J, three.runs[p][i].J)) << p << " " << i;
      any_differs_from_nominal |= one.runs[p][i].J != one.paths[p].nominal_J;
    }
  }
  EXPECT_TRUE(any_differs_from_nominal);
  EXPECT_TRUE(SameBits(one.overall.p95_J, three.overall.p95_J));
  o.seed = 2;
  const Evaluated other = Evaluate(KanayamaCases(), kGains, o);
  EXPECT_NE(other.runs[0][0].J, one.runs[0][0].J);
}

TEST(Robustness, RunsInSimdLanesAreTheRunsOneByOne) {
  // The general design's network (feedforward twist, wheel-speed limit) with small weights
  // runs in the batch kernel's lanes; each run is recomputed here alone, from the sampler and
  // ClosedLoop::Run's perturbed form: the same J, largest position error and tube verdict,
  // bit for bit, with every perturbation on.
  std::vector<CaseConfig> cases = {PresetCase("paper-circle"), PresetCase("paper-lemniscate")};
  for (CaseConfig& c : cases) {
    c.controller = GeneralTwoHertzDesign().suite->base.controller;
    c.controller.receding_horizon = {};  // the network alone, in lanes
  }
  std::vector<double> w(BuildClosedLoop<double>(cases[0])->NumParameters());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 0.05 * std::sin(0.37 * i + 0.1);
  RobustnessOptions o;
  o.samples = 37;  // not a multiple of any vector width: some blocks are partly filled
  o.jobs = 2;
  const Evaluated r = Evaluate(cases, w, o);
  int left = 0;
  for (std::size_t p = 0; p < cases.size(); ++p) {
    const CaseConfig& c = cases[p];
    const int horizon = c.timing.horizon;
    for (int i = 0; i < o.samples; ++i) {
      const std::uint64_t seed = SampleSeed(o.seed, i);
      const RealRobotSample real = DrawRealRobot(o, seed, c.robot, c.initial_pose);
      std::vector<double> pose_noise(3 * horizon), wheel_noise(2 * horizon);
      const models::LoopPerturbation perturbation =
          DrawNoise(o, seed, horizon, real, pose_noise, wheel_noise);
      const models::ClosedLoop<double> loop = LoopBuilder<double>(c).Build(
          {.real_robot = real.robot, .initial_pose = real.initial_pose});
      double sum_sq = 0, max_sq = 0;
      bool entered = false, out = false;
      loop.Run(std::span<const double>(w), perturbation, [&](const models::StepRecord<double>& s) {
        const double position_sq = s.error.x * s.error.x + s.error.y * s.error.y;
        sum_sq += position_sq + s.error.theta * s.error.theta;
        max_sq = std::max(max_sq, position_sq);
        if (position_sq <= o.tube_radius_m * o.tube_radius_m) {
          entered = true;
        } else if (entered) {
          out = true;
        }
      });
      const RunOutcome& run = r.runs[p][i];
      const std::string what = c.name + " sample " + std::to_string(i);
      EXPECT_TRUE(SameBits(run.J, sum_sq * (0.5 / horizon))) << what;
      EXPECT_TRUE(SameBits(run.max_position_error, std::sqrt(max_sq))) << what;
      EXPECT_EQ(run.left_tube, out || !entered) << what;
      EXPECT_FALSE(run.diverged) << what;
      left += run.left_tube;
    }
  }
  // The tube is tight enough that some runs leave it and others keep it.
  EXPECT_GT(left, 0);
  EXPECT_LT(left, 2 * o.samples);
}

TEST(Robustness, ZeroPerturbationGivesTheNominalJBitForBit) {
  RobustnessOptions o = NoPerturbation();
  o.samples = 3;
  const Evaluated r = Evaluate(KanayamaCases(), kGains, o);
  for (std::size_t i = 0; i < r.paths.size(); ++i) {
    const PathRobustness& p = r.paths[i];
    const double nominal = TrackingCost<double>(*BuildClosedLoop<double>(p.config), kGains);
    EXPECT_TRUE(SameBits(p.nominal_J, nominal)) << p.config.name;
    for (const RunOutcome& run : r.runs[i]) {
      EXPECT_TRUE(SameBits(run.J, nominal)) << p.config.name;
      EXPECT_FALSE(run.diverged);
    }
    EXPECT_EQ(p.stats.median_J, nominal);
    EXPECT_EQ(p.stats.worst_J, nominal);
  }
}

TEST(Robustness, RunsKeepTheControllersRecedingHorizon) {
  // The runs are the controller as configured: under its receding horizon, an unperturbed run
  // is the nominal refined rollout, bit for bit (not the controller alone).
  std::vector<CaseConfig> cases = KanayamaCases();
  for (CaseConfig& c : cases) {
    c.actuators.max_wheel_speed_mps = 0.5;
    c.controller.receding_horizon = {.steps = 8, .rate_weight = 1.0, .max_iterations = 20};
  }
  RobustnessOptions o = NoPerturbation();
  o.samples = 2;
  const Evaluated r = Evaluate(cases, kGains, o);
  for (std::size_t i = 0; i < r.paths.size(); ++i) {
    const PathRobustness& p = r.paths[i];
    const double refined = TrackingCost<double>(*BuildClosedLoop<double>(p.config), kGains);
    CaseConfig alone = p.config;
    alone.controller.receding_horizon = {};
    EXPECT_NE(refined, TrackingCost<double>(*BuildClosedLoop<double>(alone), kGains));
    for (const RunOutcome& run : r.runs[i]) {
      EXPECT_TRUE(SameBits(run.J, refined)) << p.config.name;
    }
  }
}

TEST(Robustness, StatisticsOfAHandComputedSet) {
  // J = 1 .. 20 and one diverged run: n = 21, median x_(11) = 11, the 95th percentile at
  // h = 0.95 (n - 1) = 19 is x_(20) = 20 exactly, the worst is the diverged run (+infinity).
  std::vector<RunOutcome> runs;
  for (int j = 1; j <= 20; ++j) runs.push_back({double(j), 0.1, false, j == 3 || j == 7});
  const double inf = std::numeric_limits<double>::infinity();
  runs.push_back({inf, inf, true, true});
  const RunStatistics s = Summarise(runs);
  EXPECT_EQ(s.runs, 21);
  EXPECT_EQ(s.median_J, 11.0);
  EXPECT_EQ(s.p95_J, 20.0);
  EXPECT_EQ(s.worst_J, inf);
  EXPECT_DOUBLE_EQ(s.diverged_fraction, 1.0 / 21);
  EXPECT_DOUBLE_EQ(s.left_tube_fraction, 3.0 / 21);
  EXPECT_TRUE(ToJson(s)["worst_J"].is_null());
  EXPECT_THROW(Summarise(std::vector<RunOutcome>{}), std::invalid_argument);
}

TEST(Robustness, LeavingTheTubeIsCounted) {
  // Feedforward only (zero gains) on wheels up to 30 % off: nothing brings the robot back.
  const std::vector<double> open_loop = {0.0, 0.0, 0.0};
  RobustnessOptions o = NoPerturbation();
  o.samples = 8;
  o.wheel_radius_error = 0.3;
  const Evaluated drifting = Evaluate(KanayamaCases(), open_loop, o);
  EXPECT_GT(drifting.overall.left_tube_fraction, 0.0);
  for (const std::vector<RunOutcome>& path : drifting.runs) {
    for (const RunOutcome& r : path) {
      // Leaving the tube needs a position error beyond the tube radius.
      if (r.left_tube) {
        EXPECT_GT(r.max_position_error, o.tube_radius_m);
      }
    }
  }
  o.tube_radius_m = 100;
  const Evaluated wide = Evaluate(KanayamaCases(), open_loop, o);
  EXPECT_EQ(wide.overall.left_tube_fraction, 0.0);
  EXPECT_EQ(wide.overall.diverged_fraction, 0.0);
}

TEST(Robustness, StatisticsFromTheKeptJAreThoseOfEveryRun) {
  // The evaluation keeps each run's J only, sorts each path's and merges them for the overall
  // quantiles: the statistics are Summarise's of the runs the sink saw, bit for bit. 2 x 37
  // runs: the overall median interpolates between two order statistics of different paths.
  RobustnessOptions o;
  o.samples = 37;
  o.jobs = 2;
  const Evaluated r = Evaluate(KanayamaCases(), kGains, o);
  std::vector<RunOutcome> all;
  for (std::size_t p = 0; p < r.paths.size(); ++p) {
    ASSERT_EQ(r.runs[p].size(), 37u);
    const RunStatistics expected = Summarise(r.runs[p]);
    EXPECT_TRUE(SameBits(r.paths[p].stats.median_J, expected.median_J)) << p;
    EXPECT_TRUE(SameBits(r.paths[p].stats.p95_J, expected.p95_J)) << p;
    EXPECT_TRUE(SameBits(r.paths[p].stats.worst_J, expected.worst_J)) << p;
    EXPECT_EQ(r.paths[p].stats.left_tube_fraction, expected.left_tube_fraction) << p;
    EXPECT_TRUE(std::is_sorted(r.sorted_J.begin() + 37 * p, r.sorted_J.begin() + 37 * (p + 1)));
    all.insert(all.end(), r.runs[p].begin(), r.runs[p].end());
  }
  const RunStatistics overall = Summarise(all);
  EXPECT_TRUE(SameBits(r.overall.median_J, overall.median_J));
  EXPECT_TRUE(SameBits(r.overall.p95_J, overall.p95_J));
  EXPECT_TRUE(SameBits(r.overall.worst_J, overall.worst_J));
  EXPECT_EQ(r.overall.runs, 74);
  EXPECT_EQ(r.overall.left_tube_fraction, overall.left_tube_fraction);
  // The paths differ: the pooled median is neither path's.
  EXPECT_NE(r.overall.median_J, r.paths[0].stats.median_J);
  EXPECT_NE(r.overall.median_J, r.paths[1].stats.median_J);
}

TEST(Robustness, MoreRunsThanItKeepsAreRefusedBeforeAnyWork) {
  RobustnessOptions o;
  o.samples = 1'000'000'000;
  try {
    EvaluateRobustness(KanayamaCases(), kGains, o);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--samples = 1000000000; must be at most 5000000 on 2 "
                                          "path(s)", 0), 0u) << e.what();
  }
  o.samples = static_cast<int>(RobustnessOptions::kMaxRuns / 2);
  EXPECT_NO_THROW(o.ValidateFor(2));
  o.samples += 1;
  EXPECT_THROW(o.ValidateFor(2), ConfigError);
}

TEST(Robustness, BadOptionsNameTheOption) {
  const auto message = [](RobustnessOptions o) {
    try {
      EvaluateRobustness(KanayamaCases(), kGains, o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::vector<std::pair<std::string, void (*)(RobustnessOptions&)>> bad = {
      {"--samples = 0", [](RobustnessOptions& o) { o.samples = 0; }},
      {"--jobs = -1", [](RobustnessOptions& o) { o.jobs = -1; }},
      {"--position-offset = -1", [](RobustnessOptions& o) { o.position_offset_m = -1; }},
      {"--heading-offset = 4", [](RobustnessOptions& o) { o.heading_offset_rad = 4; }},
      {"--axle-error = 1", [](RobustnessOptions& o) { o.axle_length_error = 1; }},
      {"--wheel-radius-error = -0.1", [](RobustnessOptions& o) { o.wheel_radius_error = -0.1; }},
      {"--pose-noise-position = nan",
       [](RobustnessOptions& o) { o.pose_noise_position_m = std::nan(""); }},
      {"--pose-noise-heading = -1", [](RobustnessOptions& o) { o.pose_noise_heading_rad = -1; }},
      {"--wheel-noise = -1", [](RobustnessOptions& o) { o.wheel_speed_noise_mps = -1; }},
      {"--tube = 0", [](RobustnessOptions& o) { o.tube_radius_m = 0; }},
      {"--friction-spread = 1.5", [](RobustnessOptions& o) { o.plant.tyre_friction.size = 1.5; }},
      {"--torque-limit-spread = -1", [](RobustnessOptions& o) { o.plant.torque_limit.size = -1; }},
  };
  for (const auto& [expected, spoil] : bad) {
    RobustnessOptions o;
    spoil(o);
    EXPECT_EQ(message(o).rfind(expected, 0), 0u) << message(o);
  }
  EXPECT_THROW(EvaluateRobustness(KanayamaCases(), {1.0, 2.0}, RobustnessOptions{}),
               ConfigError);  // weights that do not fit the controller
}

// ---- the command ------------------------------------------------------------------------

using test_support::CliResult;
CliResult Kinetune(const std::string& args) { return test_support::RunKinetune(args); }

std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(RobustnessCommand, WritesTheFolderReproduciblyAndRejectsBadInput) {
  const std::filesystem::path dir = test_support::TestTempPath("kinetune-robustness");
  std::filesystem::create_directories(dir);
  const std::string controller = (dir / "controller.json").string();
  {
    std::ofstream out(controller);
    out << nlohmann::json{{"case", KanayamaCases().front().ToJson()}, {"weights", kGains}}.dump();
  }
  const std::string common = "robustness " + controller + " --samples 6 --no-figures -q -o ";
  const CliResult one = Kinetune(common + (dir / "one").string() + " --jobs 1");
  ASSERT_EQ(one.status, 0) << one.out;
  const CliResult two = Kinetune(common + (dir / "two").string() + " --jobs 2");
  ASSERT_EQ(two.status, 0) << two.out;
  EXPECT_EQ(ReadText(dir / "one" / "runs.csv"), ReadText(dir / "two" / "runs.csv"));
  const auto json = nlohmann::json::parse(ReadText(dir / "one" / "robustness.json"));
  EXPECT_EQ(json["samples"], 6);
  EXPECT_EQ(json["seed"], 1);
  EXPECT_EQ(json["paths"][0]["name"], "paper-circle");
  EXPECT_EQ(json["overall"]["runs"], 6);
  EXPECT_TRUE(std::filesystem::exists(dir / "one" / "robustness.md"));

  // An existing folder is kept without --force; bad options exit 2 naming the option.
  const CliResult again = Kinetune(common + (dir / "one").string() + " --seed 5");
  EXPECT_EQ(again.status, 2) << again.out;
  EXPECT_EQ(nlohmann::json::parse(ReadText(dir / "one" / "robustness.json"))["seed"], 1);
  const CliResult bad = Kinetune(common + (dir / "bad").string() + " --tube -1");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--tube = -1; must be"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  std::filesystem::remove_all(dir);
}

TEST(Robustness, SpreadsAreRelativeWithAPercentSignAndAbsoluteWithout) {
  const Spread relative = ParseSpread("--friction-spread", "30%");
  EXPECT_TRUE(relative.relative);
  EXPECT_EQ(relative.size, 0.3);
  EXPECT_EQ(relative.Apply(2.0, -1.0), 2.0 * (1 - 0.3));
  EXPECT_EQ(relative.Text(), "30%");
  const Spread absolute = ParseSpread("--chassis-mass-spread", "0.5");
  EXPECT_FALSE(absolute.relative);
  EXPECT_EQ(absolute.Apply(4.6, 1.0), 4.6 + 0.5);
  EXPECT_EQ(absolute.Text(), "0.5");
  for (const char* bad : {"", "%", "-1", "91%", "abc", "1e999", "0.5kg", "nan"}) {
    try {
      ParseSpread("--torque-limit-spread", bad);
      ADD_FAILURE() << bad;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--torque-limit-spread = " + std::string(bad) +
                                            "; must be", 0), 0u) << e.what();
    }
  }
  // Four independent draws in [-1, 1], a stream of their own: the robot's draws unchanged.
  const std::array<double, 4> u = DrawPlantUnits(SampleSeed(1, 0));
  for (double v : u) EXPECT_LE(std::abs(v), 1.0);
  EXPECT_NE(u[0], u[1]);
  EXPECT_EQ(u, DrawPlantUnits(SampleSeed(1, 0)));
  EXPECT_NE(u, DrawPlantUnits(SampleSeed(1, 1)));
}

// `kinetune ARGS` run by /bin/sh under an address-space limit (ulimit -v, KiB).
CliResult KinetuneUnderLimit(int limit_kib, const std::string& args) {
  const std::string command = "ulimit -v " + std::to_string(limit_kib) + " && " +
                              std::string(KINETUNE_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string WriteKanayamaController(const std::filesystem::path& dir, int horizon) {
  std::filesystem::create_directories(dir);
  CaseConfig c = KanayamaCases().front();
  c.timing.horizon = horizon;
  const std::string controller = (dir / "controller.json").string();
  std::ofstream(controller) << nlohmann::json{{"case", c.ToJson()}, {"weights", kGains}}.dump();
  return controller;
}

// A sanitizer's runtime reserves terabytes of shadow address space at start, so no program of a
// sanitizer build starts under an address-space limit: the tests that need one run in the
// plain build (scripts/test), not in scripts/sanitize's.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kUnderSanitizer = true;
#else
constexpr bool kUnderSanitizer = false;
#endif

TEST(RobustnessCommand, AHugeRunIsRefusedInOneLineWithoutAllocatingIt) {
  // A billion runs held in memory took 23 GB: under a 1 GB address-space limit the command
  // says in one line what it can hold, exit 2, and writes nothing.
  if (kUnderSanitizer) GTEST_SKIP() << "an address-space limit cannot hold a sanitizer's runtime";
  const std::filesystem::path dir = test_support::TestTempPath("kinetune-robustness-huge");
  const std::string controller = WriteKanayamaController(dir, 126);
  const CliResult r = KinetuneUnderLimit(
      1'000'000, "robustness " + controller + " --samples 1000000000 -q -o " +
                     (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out.rfind("kinetune: error: --samples = 1000000000; must be at most 10000000 ",
                        0),
            0u)
      << r.out;
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "not one line: " << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  std::filesystem::remove_all(dir);
}

TEST(RobustnessCommand, RunsStreamToTheirFileAndAnInterruptWritesNothing) {
  if (kUnderSanitizer) GTEST_SKIP() << "an address-space limit cannot hold a sanitizer's runtime";
  // Five million runs (two steps each), under a 700 MB address-space limit: runs.csv grows in
  // the hidden temporary folder while they run; SIGINT stops them, exit 130, and neither the
  // folder nor its temporary sibling is left.
  const std::filesystem::path dir = test_support::TestTempPath("kinetune-robustness-stream");
  const std::string controller = WriteKanayamaController(dir, 2);
  const std::filesystem::path out = dir / "rob";
  const std::string command = "ulimit -v 700000 && exec " + std::string(KINETUNE_CLI) +
                              " robustness " + controller + " --samples 5000000 --jobs 2 -q -o " +
                              out.string() + " > /dev/null 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until a runs.csv in a temporary sibling of the target holds many runs.
  std::uintmax_t streamed = 0;
  for (int i = 0; i < 300 && streamed < (1u << 20); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::filesystem::path runs = entry.path() / "runs.csv";
      std::error_code ec;
      if (entry.path() != out && std::filesystem::exists(runs, ec)) {
        streamed = std::max(streamed, std::filesystem::file_size(runs, ec));
      }
    }
  }
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_GE(streamed, 1u << 20) << "runs.csv did not grow while the runs ran";
  ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal, not by its handler";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  std::vector<std::string> left;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().filename() != "controller.json") left.push_back(entry.path().string());
  }
  EXPECT_TRUE(left.empty()) << left.front();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinetune::toolbox

// The batched rollout (models/batch_rollout.h) and TrackingProblem::EvaluateBatch against the
// single rollout, bit for bit: random, designed and diverging candidates, both integrators,
// every controller option the kernel covers, cases of different paths and horizons sharing a
// chunk, and every batch size around the SIMD width.

#include <algorithm>
#include <bit>
#include <iostream>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/general_design.h"
#include "kinetune/toolbox/config/suite_config.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "common/candidates.h"
#include "common/controller_variants.h"
#include "common/same_bits.h"
#include "test_vectors.h"

namespace kinetune::toolbox {
namespace {

using models::BatchLane;
using models::RolloutSums;

using testing::SameBits;

void ExpectSameSums(const RolloutSums& batch, const RolloutSums& single, const std::string& what) {
  EXPECT_TRUE(SameBits(batch.error_sq, single.error_sq))
      << what << ": error_sq " << batch.error_sq << " vs " << single.error_sq;
  EXPECT_TRUE(SameBits(batch.wheel_sq, single.wheel_sq))
      << what << ": wheel_sq " << batch.wheel_sq << " vs " << single.wheel_sq;
  EXPECT_TRUE(SameBits(batch.wheel_step_sq, single.wheel_step_sq))
      << what << ": wheel_step_sq " << batch.wheel_step_sq << " vs " << single.wheel_step_sq;
  EXPECT_TRUE(SameBits(batch.max_position_sq, single.max_position_sq))
      << what << ": max_position_sq " << batch.max_position_sq << " vs " << single.max_position_sq;
  EXPECT_EQ(batch.finite, single.finite) << what;
  EXPECT_EQ(batch.entered_tube, single.entered_tube) << what;
  EXPECT_EQ(batch.left_tube, single.left_tube) << what;
}

using testing::Candidates;

using Loops = std::vector<std::shared_ptr<const models::ClosedLoop<double>>>;

// Runs every candidate on every loop in one batch, case-major (candidate-major when
// `interleaved`), and compares each lane with the loop run alone.
void ExpectBatchMatchesSingle(const Loops& loops,
                              const std::vector<std::vector<double>>& candidates,
                              const std::string& what, bool interleaved = false) {
  std::vector<BatchLane> lanes;
  for (std::size_t a = 0; a < (interleaved ? candidates.size() : loops.size()); ++a) {
    for (std::size_t b = 0; b < (interleaved ? loops.size() : candidates.size()); ++b) {
      lanes.push_back({loops[interleaved ? b : a].get(), candidates[interleaved ? a : b].data()});
    }
  }
  std::vector<RolloutSums> sums(lanes.size());
  models::RunRolloutBatch(lanes, sums);
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    ExpectSameSums(sums[i], models::RunRolloutSums(lanes[i]), what + " lane " + std::to_string(i));
  }
}

CaseConfig WithStructure(CaseConfig c, const std::string& integrator) {
  c.integrator = integrator;
  return c;
}

TEST(BatchRollout, CoversTheMlpOnEulerAndExactZoh) {
  EXPECT_TRUE(models::BatchRolloutSupports(*BuildClosedLoop<double>(PresetCase("paper-circle"))));
  CaseConfig kanayama = PresetCase("paper-circle");
  kanayama.controller.kind = KanayamaKind{};
  std::string why;
  EXPECT_FALSE(models::BatchRolloutSupports(*BuildClosedLoop<double>(kanayama), &why));
  EXPECT_NE(why.find("kanayama"), std::string::npos) << why;
  // Kanayama's law under a network has lanes: the network's, and the law's own in lanes.
  CaseConfig residual = PresetCase("paper-circle");
  residual.controller.kind = KanayamaResidualKind{};
  EXPECT_TRUE(models::BatchRolloutSupports(*BuildClosedLoop<double>(residual)));
  EXPECT_GE(models::BatchRolloutLanes(), 1);
  EXPECT_FALSE(models::BatchRolloutIsa().empty());
}

TEST(BatchRollout, PaperCasesBitIdenticalOnBothIntegrators) {
  for (const char* integrator : {"euler", "exact_zoh"}) {
    for (const char* name : {"paper-circle", "paper-lemniscate"}) {
      const auto loop = BuildClosedLoop<double>(WithStructure(PresetCase(name), integrator));
      ExpectBatchMatchesSingle({loop}, Candidates(189, 21, 7),
                               std::string(name) + "/" + integrator);
    }
  }
}

TEST(BatchRollout, EveryInstructionSetGivesTheSameBits) {
  // The kernel is compiled for every instruction set Highway targets; each one this machine
  // runs (AVX-512, AVX2, SSE4, ... forced in turn) gives the single rollout's bits.
  const auto circle =
      BuildClosedLoop<double>(WithStructure(PresetCase("paper-circle"), "exact_zoh"));
  const auto lemniscate = BuildClosedLoop<double>(PresetCase("paper-lemniscate"));
  const auto candidates = Candidates(189, 19, 13);
  std::vector<std::string> isas;
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    isas.push_back(models::BatchRolloutIsa());
    ExpectBatchMatchesSingle({circle, lemniscate}, candidates, "isa " + isas.back());
  }
  hwy::SetSupportedTargetsForTest(0);  // the machine's own again
  EXPECT_FALSE(isas.empty());
  std::string list;
  for (const auto& isa : isas) list += " " + isa;
  RecordProperty("instruction_sets", list);
  std::cout << "instruction sets checked:" << list << "\n";
}

TEST(BatchRollout, EveryControllerOptionBitIdentical) {
  for (const testing::ControllerVariant& v : testing::BatchedControllerVariants()) {
    for (const char* integrator : {"euler", "exact_zoh"}) {
      CaseConfig c = WithStructure(PresetCase("paper-lemniscate"), integrator);
      v.apply(&c);
      const auto loop = BuildClosedLoop<double>(c);
      ExpectBatchMatchesSingle({loop}, Candidates(loop->NumParameters(), 13, 11),
                               v.name + "/" + integrator);
    }
  }
}

TEST(BatchRollout, CasesOfDifferentPathsAndHorizonsShareChunks) {
  // The general design's structure over a generated suite: every case its own path, start,
  // horizon and actuators, so that a chunk mixes lanes that end at different steps.
  SuiteConfig suite = *GeneralTwoHertzDesign().suite;
  suite.base.controller.receding_horizon = {};  // the network alone: lanes and derivatives
  suite.counts = {{"circle", 3}, {"figure_eight", 2}, {"weave", 2}, {"lane_change", 1},
                  {"curve", 3}, {"straight", 1}};
  suite.horizon_s = {20.0, 45.0};
  Loops loops;
  for (const CaseConfig& c : GenerateSuite(suite)) loops.push_back(BuildClosedLoop<double>(c));
  const int n = loops.front()->NumParameters();
  // One candidate over all cases (lanes = cases), then several candidates.
  ExpectBatchMatchesSingle(loops, Candidates(n, 0, 3), "one candidate per case");
  ExpectBatchMatchesSingle(loops, Candidates(n, 5, 5), "candidates x cases");
  // Interleaved (candidate-major): every chunk holds different cases.
  ExpectBatchMatchesSingle(loops, Candidates(n, 3, 9), "interleaved", true);

  // With the twist ahead: each lane previews its own path and holds its own last sample.
  models::MlpStructure& mlp = suite.base.controller.Get<MlpKind>();
  mlp.inputs.push_back(models::MlpInput::kReferenceTurnRateAhead);
  mlp.inputs.push_back(models::MlpInput::kReferenceSpeedAhead);
  mlp.preview_steps = 6;
  Loops previewing;
  for (const CaseConfig& c : GenerateSuite(suite)) {
    previewing.push_back(BuildClosedLoop<double>(c));
  }
  const int np = previewing.front()->NumParameters();
  ExpectBatchMatchesSingle(previewing, Candidates(np, 5, 5), "preview: candidates x cases");
  ExpectBatchMatchesSingle(previewing, Candidates(np, 3, 9), "preview: interleaved", true);
}

TEST(BatchRollout, SumsAreTheObjectivesSums) {
  // ObjectiveOfSums gives TrackingObjective's bits, with and without objective terms.
  CaseConfig c = PresetCase("paper-circle");
  const auto loop = BuildClosedLoop<double>(c);
  const auto w = testing::TestVector();
  const RolloutSums sums = models::RunRolloutSums({loop.get(), w.data()});
  EXPECT_TRUE(
      SameBits(ObjectiveOfSums({}, c.timing.horizon, sums), TrackingCost<double>(*loop, w)));
  ObjectiveTerms terms;
  terms.control_effort_weight = 0.3;
  terms.wheel_rate_weight = 5.0;
  EXPECT_TRUE(SameBits(ObjectiveOfSums(terms, c.timing.horizon, sums),
                       TrackingObjective<double>(*loop, terms, w)));
}

// Perturbations of every kind (perturbation.h), each lane its own, with nominal lanes in the
// same chunks: the robustness Monte Carlo's batches.
struct PerturbedLane {
  std::vector<double> pose_noise, wheel_noise;
  models::LoopPerturbation perturbation;
  bool nominal = false;
};

std::vector<PerturbedLane> Perturbations(int horizon, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> gain(0.8, 1.2);
  std::vector<PerturbedLane> out(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    PerturbedLane& lane = out[i];
    const int kind = i % 6;  // nominal, gains, pose noise, wheel noise, all, all and large
    lane.nominal = kind == 0;
    if (kind == 1 || kind >= 4) lane.perturbation.wheel_speed_gain = {gain(rng), gain(rng)};
    const double scale = kind == 5 ? 0.5 : 0.02;
    if (kind == 2 || kind >= 4) {
      lane.pose_noise.resize(3 * static_cast<std::size_t>(horizon));
      for (double& v : lane.pose_noise) v = scale * normal(rng);
    }
    if (kind == 3 || kind >= 4) {
      lane.wheel_noise.resize(2 * static_cast<std::size_t>(horizon));
      for (double& v : lane.wheel_noise) v = scale * normal(rng);
    }
  }
  for (PerturbedLane& lane : out) {  // spans once the vectors are in place
    lane.perturbation.pose_noise = lane.pose_noise;
    lane.perturbation.wheel_speed_noise = lane.wheel_noise;
  }
  return out;
}

TEST(BatchRollout, PerturbedRobotsBitIdenticalWithTheirTubes) {
  // Every lane against ClosedLoop::Run's perturbed form alone, on both integrators, with the
  // sums and the tube statistics, at every chunk size up to two vectors and one over.
  const int width = models::BatchRolloutLanes();
  for (const char* integrator : {"euler", "exact_zoh"}) {
    for (const char* name : {"paper-circle", "paper-lemniscate"}) {
      const auto loop = BuildClosedLoop<double>(WithStructure(PresetCase(name), integrator));
      const auto candidates = Candidates(189, 6, 17);
      const auto perturbations = Perturbations(loop->timing().horizon, 2 * width + 1, 23);
      for (int size = 1; size <= 2 * width + 1; ++size) {
        std::vector<BatchLane> lanes;
        for (int l = 0; l < size; ++l) {
          const PerturbedLane& p = perturbations[l];
          // Tube radii from tight (often left) to loose (never left).
          lanes.push_back({loop.get(), candidates[(l + size) % candidates.size()].data(),
                           p.nominal ? nullptr : &p.perturbation, 0.02 * (1 + l % 4)});
        }
        std::vector<RolloutSums> sums(lanes.size());
        models::RunRolloutBatch(lanes, sums);
        for (int l = 0; l < size; ++l) {
          ExpectSameSums(sums[l], models::RunRolloutSums(lanes[l]),
                         std::string(name) + "/" + integrator + " size " +
                             std::to_string(size) + " lane " + std::to_string(l));
        }
      }
    }
  }
}

// The batch of `lanes` on every instruction set this machine runs gives `expected`.
void ExpectEveryInstructionSetGives(const std::vector<BatchLane>& lanes,
                                    const std::vector<RolloutSums>& expected) {
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    std::vector<RolloutSums> sums(lanes.size());
    models::RunRolloutBatch(lanes, sums);
    for (std::size_t i = 0; i < lanes.size(); ++i) {
      ExpectSameSums(sums[i], expected[i],
                     models::BatchRolloutIsa() + " lane " + std::to_string(i));
    }
  }
  hwy::SetSupportedTargetsForTest(0);  // the machine's own again
}

TEST(BatchRollout, PerturbedResidualPolicyBitIdenticalOnEveryInstructionSet) {
  // Kanayama's law under a network, on perturbed robots with actuators, in lanes on every
  // instruction set this machine runs, against ClosedLoop::Run alone.
  CaseConfig c = WithStructure(PresetCase("paper-lemniscate"), "exact_zoh");
  KanayamaResidualKind kind;
  kind.network.hidden_size = 5;
  kind.wheel_speed_limit_mps = 0.45;
  c.controller.kind = kind;
  c.actuators.max_wheel_speed_mps = 0.5;
  c.actuators.servo_time_constant_s = 0.2;
  const auto loop = BuildClosedLoop<double>(c);
  const int width = models::BatchRolloutLanes();
  const auto candidates = Candidates(loop->NumParameters(), 5, 41);
  const auto perturbations = Perturbations(loop->timing().horizon, 2 * width + 1, 43);
  std::vector<BatchLane> lanes;
  for (int l = 0; l < 2 * width + 1; ++l) {
    const PerturbedLane& p = perturbations[l];
    lanes.push_back({loop.get(), candidates[l % candidates.size()].data(),
                     p.nominal ? nullptr : &p.perturbation, 0.05 * (1 + l % 3)});
  }
  std::vector<RolloutSums> expected;
  for (const BatchLane& lane : lanes) expected.push_back(models::RunRolloutSums(lane));
  ExpectEveryInstructionSetGives(lanes, expected);
}

TEST(BatchRollout, PerturbedRobotsOnEveryInstructionSetAndEveryPath) {
  // Cases of different paths and horizons, perturbed, on every instruction set this machine
  // runs: the robustness Monte Carlo over a suite.
  SuiteConfig suite = *GeneralTwoHertzDesign().suite;
  suite.base.controller.receding_horizon = {};  // the network alone: lanes and derivatives
  suite.counts = {{"circle", 2}, {"figure_eight", 2}, {"weave", 1}, {"curve", 2}, {"straight", 1}};
  suite.horizon_s = {20.0, 45.0};
  Loops loops;
  int longest = 0;
  for (const CaseConfig& c : GenerateSuite(suite)) {
    loops.push_back(BuildClosedLoop<double>(c));
    longest = std::max(longest, c.timing.horizon);
  }
  // Two random candidates, a feedforward-only one (zero weights) and one whose outputs are NaN.
  auto candidates = Candidates(loops.front()->NumParameters(), 2, 29);
  candidates.resize(3);
  candidates[2].assign(candidates[0].size(), 0.0);
  candidates.push_back(std::vector<double>(candidates[0].size(), std::nan("")));
  std::vector<std::vector<PerturbedLane>> perturbations;
  for (const auto& loop : loops) {
    perturbations.push_back(Perturbations(loop->timing().horizon, candidates.size(), 31));
  }
  std::vector<BatchLane> lanes;
  for (std::size_t c = 0; c < loops.size(); ++c) {
    for (std::size_t w = 0; w < candidates.size(); ++w) {
      const PerturbedLane& p = perturbations[c][w];
      lanes.push_back({loops[c].get(), candidates[w].data(),
                       p.nominal ? nullptr : &p.perturbation, 0.2 + 0.4 * (c % 2)});
    }
  }
  std::vector<RolloutSums> expected;
  for (const BatchLane& lane : lanes) expected.push_back(models::RunRolloutSums(lane));
  bool some_left = false, some_kept = false, some_diverged = false;
  for (const RolloutSums& e : expected) {
    some_left |= e.left_tube;
    some_kept |= e.entered_tube && !e.left_tube;
    some_diverged |= !e.finite;
  }
  EXPECT_TRUE(some_left && some_kept && some_diverged)
      << "the lanes cover every outcome: left " << some_left << " kept " << some_kept
      << " diverged " << some_diverged;
  ExpectEveryInstructionSetGives(lanes, expected);
}

TEST(BatchRollout, RejectsPerturbationsThatDoNotFitTheHorizon) {
  const auto loop = BuildClosedLoop<double>(PresetCase("paper-circle"));
  const auto w = testing::TestVector();
  const std::vector<double> short_noise(3 * (loop->timing().horizon - 1), 0.0);
  models::LoopPerturbation bad;
  bad.pose_noise = short_noise;
  std::vector<BatchLane> lanes(8, BatchLane{loop.get(), w.data()});
  lanes[5].perturbation = &bad;
  std::vector<RolloutSums> sums(lanes.size());
  try {
    models::RunRolloutBatch(lanes, sums);
    ADD_FAILURE() << "a pose noise one step short was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pose_noise"), std::string::npos) << e.what();
  }
}

TEST(BatchRollout, RejectsMismatchedSizes) {
  std::vector<BatchLane> lanes(2);
  std::vector<RolloutSums> sums(1);
  EXPECT_THROW(models::RunRolloutBatch(lanes, sums), std::invalid_argument);
}

// Evaluate one by one vs EvaluateBatch at every batch size from 1 to 2 widths + 3.
void ExpectEvaluateBatchMatches(const TrackingProblem& problem, const std::string& what) {
  std::vector<std::vector<double>> candidates = Candidates(problem.Dimension(), 17, 21);
  std::vector<double> nan_weights(problem.Dimension(), 0.1);
  nan_weights[problem.Dimension() / 2] = std::numeric_limits<double>::quiet_NaN();
  candidates.insert(candidates.begin() + 2, nan_weights);
  std::vector<double> expected;
  for (const auto& w : candidates) expected.push_back(problem.Evaluate(w));
  const int width = problem.PreferredBatchSize();
  for (std::size_t size = 1; size <= static_cast<std::size_t>(2 * width + 3); ++size) {
    for (std::size_t begin = 0; begin < candidates.size(); begin += size) {
      const std::size_t count = std::min(size, candidates.size() - begin);
      std::vector<const double*> points;
      for (std::size_t i = 0; i < count; ++i) points.push_back(candidates[begin + i].data());
      std::vector<double> values(count);
      problem.EvaluateBatch(points, values);
      for (std::size_t i = 0; i < count; ++i) {
        EXPECT_TRUE(SameBits(values[i], expected[begin + i]))
            << what << " batch " << size << " candidate " << begin + i << ": " << values[i]
            << " vs " << expected[begin + i];
        EXPECT_FALSE(std::isnan(values[i]));
      }
    }
  }
}

TEST(TrackingProblemBatch, EqualsEvaluateOnPaperCases) {
  for (const char* integrator : {"euler", "exact_zoh"}) {
    for (const char* name : {"paper-circle", "paper-lemniscate"}) {
      const TrackingProblem problem(WithStructure(PresetCase(name), integrator));
      EXPECT_EQ(problem.PreferredBatchSize(), models::BatchRolloutLanes());
      ExpectEvaluateBatchMatches(problem, std::string(name) + "/" + integrator);
    }
  }
}

TEST(TrackingProblemBatch, MultiCaseEvaluateIsTheWeightedMeanOfItsCases) {
  // Evaluate runs a multi-case problem's cases side by side; it must equal the mean of the
  // single-case objectives computed the old way, in case order.
  SuiteConfig suite = *GeneralTwoHertzDesign().suite;
  suite.base.controller.receding_horizon = {};  // the network alone: lanes and derivatives
  suite.counts = {{"circle", 2}, {"figure_eight", 1}, {"weave", 1}, {"curve", 3}, {"straight", 1}};
  std::vector<TrackingCase> cases;
  double total = 0;
  int i = 0;
  for (const CaseConfig& c : GenerateSuite(suite)) {
    cases.push_back(MakeTrackingCase(c, 1.0 + 0.25 * (i++ % 3)));
    total += cases.back().weight;
  }
  const TrackingProblem problem(cases);
  for (const auto& w : Candidates(problem.Dimension(), 6, 31)) {
    double j = 0;
    for (const TrackingCase& c : cases)
      j += c.weight * TrackingObjective<double>(*c.loop, c.terms, w);
    j /= total;
    const double expected = std::isfinite(j) ? j : std::numeric_limits<double>::infinity();
    EXPECT_TRUE(SameBits(problem.Evaluate(w), expected))
        << problem.Evaluate(w) << " vs " << expected;
  }
  ExpectEvaluateBatchMatches(problem, "suite");
}

TEST(TrackingProblemBatch, UnsupportedLoopsFallBackToSingleRollouts) {
  CaseConfig kanayama = PresetCase("paper-circle");
  kanayama.controller.kind = KanayamaKind{};
  const TrackingProblem problem(kanayama);
  EXPECT_EQ(problem.PreferredBatchSize(), 1);
  ExpectEvaluateBatchMatches(problem, "kanayama");
}

TEST(TrackingProblemBatch, ConcurrentBatchesGiveTheSerialValues) {
  // Every thread has its own scratch: batches evaluated at once on four threads give the
  // values of one thread.
  const TrackingProblem problem(PresetCase("paper-lemniscate"));
  const auto candidates = Candidates(problem.Dimension(), 20, 41);
  std::vector<const double*> points;
  for (const auto& w : candidates) points.push_back(w.data());
  std::vector<double> expected(points.size());
  problem.EvaluateBatch(points, expected);
  std::vector<std::vector<double>> got(4, std::vector<double>(points.size()));
  std::vector<std::thread> threads;
  for (auto& values : got) {
    threads.emplace_back([&problem, &points, &values] {
      for (int r = 0; r < 3; ++r) problem.EvaluateBatch(points, values);
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& values : got) {
    for (std::size_t i = 0; i < values.size(); ++i) EXPECT_TRUE(SameBits(values[i], expected[i]));
  }
}

// The same problem without its batch capability: the population is evaluated one by one.
class OneByOne final : public solvers::Problem {
 public:
  explicit OneByOne(const TrackingProblem& inner) : inner_(inner) {}
  std::string Name() const override { return inner_.Name(); }
  int Dimension() const override { return inner_.Dimension(); }
  solvers::Bounds GetBounds() const override { return inner_.GetBounds(); }
  double Evaluate(std::span<const double> x) const override { return inner_.Evaluate(x); }

 private:
  const TrackingProblem& inner_;
};

TEST(TrackingProblemBatch, SolversMakeTheSameDecisionsWithBatchesOnThreads) {
  // CFA-ABC at both presets (the paper's evaluates every firefly move at once; the
  // enhanced one evaluates generations and bee phases as batches), serial and on two
  // threads: the batched problem gives every run's best point and value to the bit.
  const TrackingProblem batched(PresetCase("paper-circle"));
  const OneByOne single(batched);
  for (const char* preset : {"paper", "kinetune"}) {
    for (bool parallel : {false, true}) {
      solvers::OptionMap options = {{"preset", std::string(preset)},
                                    {"max_evaluations", 3000.0},
                                    {"parallel", parallel},
                                    {"threads", 2.0},
                                    {"seed", 5.0}};
      const auto solver = solvers::MakeSolver("cfa_abc", options);
      ASSERT_NE(solver, nullptr);
      const solvers::Summary a = solver->Minimize(batched);
      const solvers::Summary b = solver->Minimize(single);
      const std::string what = std::string(preset) + (parallel ? " on 2 threads" : " serial");
      EXPECT_TRUE(SameBits(a.best_f, b.best_f)) << what << ": " << a.best_f << " vs " << b.best_f;
      EXPECT_EQ(a.best_x, b.best_x) << what;
      EXPECT_EQ(a.evaluations, b.evaluations) << what;
    }
  }
}

}  // namespace
}  // namespace kinetune::toolbox

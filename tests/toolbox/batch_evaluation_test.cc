// The batched rollout (models/batch_rollout.h) and TrackingProblem::EvaluateBatch against the
// single rollout, bit for bit: random, designed and diverging candidates, both integrators,
// every controller option the kernel covers, cases of different paths and horizons sharing a
// chunk, and every batch size around the SIMD width.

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
#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/config/general_design.h"
#include "kinetune/toolbox/config/suite_config.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "test_vectors.h"

namespace kinetune::toolbox {
namespace {

using models::BatchLane;
using models::RolloutSums;

// Equal bits (any two NaNs count as equal: the problem maps both to +inf).
bool SameBits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

void ExpectSameSums(const RolloutSums& batch, const RolloutSums& single, const std::string& what) {
  EXPECT_TRUE(SameBits(batch.error_sq, single.error_sq))
      << what << ": error_sq " << batch.error_sq << " vs " << single.error_sq;
  EXPECT_TRUE(SameBits(batch.wheel_sq, single.wheel_sq))
      << what << ": wheel_sq " << batch.wheel_sq << " vs " << single.wheel_sq;
  EXPECT_TRUE(SameBits(batch.wheel_step_sq, single.wheel_step_sq))
      << what << ": wheel_step_sq " << batch.wheel_step_sq << " vs " << single.wheel_step_sq;
}

// Candidates of every kind: uniform in the box, far outside it (saturated nodes), the
// reference test vector (a smooth, tracking controller), zero, tiny, and weights that make
// the rollout overflow.
std::vector<std::vector<double>> Candidates(int dimension, int random_count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<std::vector<double>> out;
  for (int c = 0; c < random_count; ++c) {
    std::vector<double> w(dimension);
    const double scale = c % 3 == 0 ? 1.0 : c % 3 == 1 ? 0.2 : 6.0;
    for (double& v : w) v = scale * unit(rng);
    out.push_back(w);
  }
  if (dimension == 189) out.push_back(testing::TestVector());
  out.push_back(std::vector<double>(dimension, 0.0));
  out.push_back(std::vector<double>(dimension, 1e-300));
  std::vector<double> overflow(dimension, 0.0);
  overflow[dimension - 2] = 1e300;
  overflow[dimension - 1] = -1e300;
  out.push_back(overflow);
  std::vector<double> huge(dimension, 1e200);
  out.push_back(huge);
  return out;
}

using Loops = std::vector<std::shared_ptr<const models::ClosedLoop<double>>>;

// Runs every candidate on every loop in one batch, case-major (candidate-major when
// `interleaved`), and compares each lane with the loop run alone.
void ExpectBatchMatchesSingle(const Loops& loops, const std::vector<std::vector<double>>& candidates,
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
    ExpectSameSums(sums[i], models::RunRolloutSums(*lanes[i].loop, lanes[i].params),
                   what + " lane " + std::to_string(i));
  }
}

CaseConfig WithStructure(CaseConfig c, const std::string& integrator) {
  c.integrator = integrator;
  return c;
}

TEST(BatchRollout, CoversTheMlpOnEulerAndExactZoh) {
  EXPECT_TRUE(models::BatchRolloutSupports(*BuildClosedLoop<double>(PresetCase("paper-circle"))));
  CaseConfig kanayama = PresetCase("paper-circle");
  kanayama.controller.type = "kanayama";
  std::string why;
  EXPECT_FALSE(models::BatchRolloutSupports(*BuildClosedLoop<double>(kanayama), &why));
  EXPECT_NE(why.find("kanayama"), std::string::npos) << why;
  EXPECT_GE(models::BatchRolloutLanes(), 1);
  EXPECT_FALSE(models::BatchRolloutIsa().empty());
}

TEST(BatchRollout, PaperCasesBitIdenticalOnBothIntegrators) {
  for (const char* integrator : {"euler", "exact_zoh"}) {
    for (const char* name : {"paper-circle", "paper-lemniscate"}) {
      const auto loop = BuildClosedLoop<double>(WithStructure(PresetCase(name), integrator));
      ExpectBatchMatchesSingle({loop}, Candidates(189, 21, 7), std::string(name) + "/" + integrator);
    }
  }
}

TEST(BatchRollout, EveryInstructionSetGivesTheSameBits) {
  // The kernel is compiled for every instruction set Highway targets; each one this machine
  // runs (AVX-512, AVX2, SSE4, ... forced in turn) gives the single rollout's bits.
  const auto circle = BuildClosedLoop<double>(WithStructure(PresetCase("paper-circle"), "exact_zoh"));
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
  struct Variant {
    std::string name;
    void (*apply)(CaseConfig*);
  };
  const std::vector<Variant> variants = {
      {"feedforward_twist, v_ref and w_ref, hidden 10, limit",
       [](CaseConfig* c) {
         c->controller.mlp.inputs.push_back(models::MlpInput::kReferenceSpeed);
         c->controller.mlp.inputs.push_back(models::MlpInput::kReferenceTurnRate);
         c->controller.mlp.hidden_size = 10;
         c->controller.mlp.output = models::MlpOutput::kFeedforwardTwist;
         c->controller.mlp.wheel_speed_limit_mps = 0.3;
       }},
      {"the twist ahead (preview 3, the last sample over the final steps), lead 0",
       [](CaseConfig* c) {
         c->controller.mlp.inputs = {models::MlpInput::kErrorX, models::MlpInput::kErrorY,
                                     models::MlpInput::kErrorTheta,
                                     models::MlpInput::kReferenceTurnRateAhead,
                                     models::MlpInput::kReferenceSpeed,
                                     models::MlpInput::kReferenceSpeedAhead};
         c->controller.mlp.preview_steps = 3;
         c->controller.mlp.output = models::MlpOutput::kFeedforwardTwist;
         c->controller.mlp.wheel_speed_limit_mps = 0.5;
         c->timing.reference_lead = 0;
       }},
      {"twist output, logistic, 3 inputs",
       [](CaseConfig* c) {
         c->controller.mlp.inputs = {models::MlpInput::kErrorX, models::MlpInput::kErrorY,
                                     models::MlpInput::kErrorTheta};
         c->controller.mlp.hidden_size = 7;
         c->controller.mlp.activation = models::Activation::kLogistic;
         c->controller.mlp.output = models::MlpOutput::kTwist;
       }},
      {"tanh, hidden 1",
       [](CaseConfig* c) {
         c->controller.mlp.activation = models::Activation::kTanh;
         c->controller.mlp.hidden_size = 1;
       }},
      {"actuators: speed and acceleration limits",
       [](CaseConfig* c) {
         c->actuators.max_wheel_speed_mps = 0.4;
         c->actuators.max_wheel_acceleration_mps2 = 0.3;
       }},
      {"actuators: delay and speed limit, lead 0",
       [](CaseConfig* c) {
         c->actuators.delay_steps = 1;
         c->actuators.max_wheel_speed_mps = 0.25;
         c->timing.reference_lead = 0;
       }},
  };
  for (const Variant& v : variants) {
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
  SuiteConfig suite = *GeneralDesign().suite;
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
  models::MlpStructure& mlp = suite.base.controller.mlp;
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
  const RolloutSums sums = models::RunRolloutSums(*loop, w.data());
  EXPECT_TRUE(SameBits(ObjectiveOfSums({}, c.timing.horizon, sums), TrackingCost<double>(*loop, w)));
  ObjectiveTerms terms;
  terms.control_effort_weight = 0.3;
  terms.wheel_rate_weight = 5.0;
  EXPECT_TRUE(SameBits(ObjectiveOfSums(terms, c.timing.horizon, sums),
                       TrackingObjective<double>(*loop, terms, w)));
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
  SuiteConfig suite = *GeneralDesign().suite;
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
    for (const TrackingCase& c : cases) j += c.weight * TrackingObjective<double>(*c.loop, c.terms, w);
    j /= total;
    const double expected = std::isfinite(j) ? j : std::numeric_limits<double>::infinity();
    EXPECT_TRUE(SameBits(problem.Evaluate(w), expected)) << problem.Evaluate(w) << " vs " << expected;
  }
  ExpectEvaluateBatchMatches(problem, "suite");
}

TEST(TrackingProblemBatch, UnsupportedLoopsFallBackToSingleRollouts) {
  CaseConfig kanayama = PresetCase("paper-circle");
  kanayama.controller.type = "kanayama";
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

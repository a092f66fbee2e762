// The derivative passes' forward sweeps in SIMD lanes: a rollout run by
// models::RunRolloutBatch keeps a trace (the heading's sin and cos, the network's hidden values
// and outputs), and RolloutDerivatives replays it instead of computing those again. The oracle
// is the same pass without a trace: the objective, the gradient, the residuals, the wheel
// speeds and both Jacobians must be the same bits, for random, saturated, zero and diverging
// candidates, every controller option and actuator the batch covers, objective terms, both
// integrators, suites of different paths and horizons and every instruction set the machine
// runs.

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/general_design.h"
#include "kinetune/toolbox/config/suite_config.h"
#include "kinetune/toolbox/problem/rollout_derivatives.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "common/candidates.h"
#include "common/controller_variants.h"
#include "common/same_bits.h"

namespace kinetune::toolbox {
namespace {

using models::BatchLane;
using models::RolloutSums;

using testing::SameBits;

using testing::Candidates;

struct Loop {
  std::shared_ptr<const models::ClosedLoop<double>> loop;
  std::shared_ptr<const RolloutDerivatives> derivatives;
};

Loop MakeLoop(const CaseConfig& c) {
  auto loop = BuildClosedLoop<double>(c);
  return {loop, std::make_shared<const RolloutDerivatives>(loop, c.objective_terms)};
}

// Every lane (loop x candidate, in `lanes` order) through RunRolloutBatch with a trace, then
// each pass with its trace against the pass without one.
void ExpectReplayMatches(const std::vector<Loop>& loops,
                         const std::vector<std::vector<double>>& candidates,
                         const std::string& what) {
  std::vector<BatchLane> lanes;
  std::vector<const Loop*> of;
  std::vector<const std::vector<double>*> at;
  std::vector<std::vector<double>> traces;
  for (const Loop& l : loops) {
    for (const auto& w : candidates) {
      lanes.push_back({l.loop.get(), w.data()});
      of.push_back(&l);
      at.push_back(&w);
      traces.emplace_back(l.derivatives->TraceSize(), std::nan(""));
    }
  }
  for (std::size_t i = 0; i < lanes.size(); ++i) lanes[i].trace = traces[i].data();
  std::vector<RolloutSums> sums(lanes.size());
  models::RunRolloutBatch(lanes, sums);
  // The lanes share chunks of up to 2 x lanes; a chunk of 1 or 2 runs as single rollouts.
  const std::size_t chunk = 2 * static_cast<std::size_t>(models::BatchRolloutLanes());
  const std::size_t alone = chunk <= 2 ? lanes.size()
                            : lanes.size() % chunk <= 2 ? lanes.size() % chunk : 0;
  DerivativeWorkspace workspace;
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const std::string lane = what + " lane " + std::to_string(i);
    ASSERT_EQ(sums[i].traced, i < lanes.size() - alone) << lane << " of " << lanes.size();
    if (!sums[i].traced) continue;
    const RolloutDerivatives& d = *of[i]->derivatives;
    const std::vector<double>& w = *at[i];
    const std::size_t p = w.size();
    std::vector<double> g_plain(p, 0.0), g_replayed(p, 0.0);
    const double plain = d.CostAndGradient(w, 0.7, g_plain, &workspace);
    const double replayed = d.CostAndGradient(w, 0.7, g_replayed, &workspace, traces[i].data());
    ASSERT_TRUE(SameBits(plain, replayed)) << lane << ": objective " << replayed << " vs " << plain;
    if (std::isfinite(plain)) {
      for (std::size_t j = 0; j < p; ++j) {
        ASSERT_TRUE(SameBits(g_plain[j], g_replayed[j]))
            << lane << ": gradient entry " << j << " " << g_replayed[j] << " vs " << g_plain[j];
      }
    }
    // The forward sensitivity pass: residuals, wheel speeds and both Jacobians.
    const std::size_t r = d.NumResiduals();
    const std::size_t u = d.NumWheelSpeeds();
    std::vector<double> a[4] = {std::vector<double>(r), std::vector<double>(r * p),
                                std::vector<double>(u), std::vector<double>(u * p)};
    std::vector<double> b[4] = {a[0], a[1], a[2], a[3]};
    RolloutDerivatives::ForwardOutputs out_plain{0.9, a[0], a[1], a[2], a[3]};
    RolloutDerivatives::ForwardOutputs out_replayed{0.9, b[0], b[1], b[2], b[3], traces[i].data()};
    const bool finite_plain = d.Forward(w, out_plain, &workspace);
    const bool finite_replayed = d.Forward(w, out_replayed, &workspace);
    ASSERT_EQ(finite_plain, finite_replayed) << lane;
    if (!finite_plain) continue;
    for (int o = 0; o < 4; ++o) {
      for (std::size_t j = 0; j < a[o].size(); ++j) {
        ASSERT_TRUE(SameBits(a[o][j], b[o][j]))
            << lane << ": forward output " << o << " entry " << j << " " << b[o][j] << " vs "
            << a[o][j];
      }
    }
  }
}

TEST(BatchedForwardSweep, EveryControllerOptionActuatorAndTermReplaysTheSameBits) {
  std::vector<testing::ControllerVariant> variants = testing::BatchedControllerVariants();
  variants.insert(variants.begin(), {"the paper's network", [](CaseConfig*) {}});
  for (std::size_t v = 0; v < variants.size(); ++v) {
    for (const char* integrator : {"euler", "exact_zoh"}) {
      std::vector<Loop> loops;
      for (const char* name : {"paper-circle", "paper-lemniscate"}) {
        CaseConfig c = PresetCase(name);
        c.integrator = integrator;
        variants[v].apply(&c);
        if (v % 2 == 1) {  // the objective's terms on every other variant
          c.objective_terms.control_effort_weight = 0.2;
          c.objective_terms.wheel_rate_weight = 3.0;
        }
        loops.push_back(MakeLoop(c));
      }
      // 9 or 10 candidates x 2 loops: full chunks, and a partial one or lanes alone.
      ExpectReplayMatches(loops, Candidates(loops[0].loop->NumParameters(), 5, 17),
                          variants[v].name + "/" + integrator);
    }
  }
}

TEST(BatchedForwardSweep, SuitesOfDifferentPathsAndHorizonsOnEveryInstructionSet) {
  // The general design's cases, each its own path, start and horizon: a chunk's lanes end at
  // different steps, and each trace holds its own horizon only.
  SuiteConfig suite = *GeneralTwoHertzDesign().suite;
  suite.base.controller.receding_horizon = {};  // the network alone: lanes and derivatives
  suite.counts = {{"circle", 2}, {"figure_eight", 2}, {"weave", 1}, {"lane_change", 1},
                  {"curve", 2}, {"straight", 1}};
  suite.horizon_s = {20.0, 45.0};
  std::vector<Loop> loops;
  for (const CaseConfig& c : GenerateSuite(suite)) loops.push_back(MakeLoop(c));
  const auto candidates = Candidates(loops.front().loop->NumParameters(), 1, 23);
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    // One candidate per lane: lanes are cases.
    for (const auto& w : candidates) {
      ExpectReplayMatches(loops, {w}, models::BatchRolloutIsa() + " suite");
    }
  }
  hwy::SetSupportedTargetsForTest(0);
}

TEST(BatchedForwardSweep, TraceIsWrittenOnlyWithinTheHorizonAndOnlyInLanes) {
  CaseConfig c = PresetCase("paper-circle");
  const Loop loop = MakeLoop(c);
  const std::vector<double> w(loop.loop->NumParameters(), 0.05);
  const std::size_t size = loop.derivatives->TraceSize();
  EXPECT_EQ(size, static_cast<std::size_t>(c.timing.horizon) *
                      models::BatchTraceStride(*loop.loop));
  EXPECT_EQ(models::BatchTraceStride(*loop.loop), 4 + 17);
  // Two lanes run as single rollouts: no trace. Four share a chunk: each trace is filled, and
  // the guard entry after it is untouched.
  for (const std::size_t count : {std::size_t{2}, std::size_t{4}}) {
    std::vector<std::vector<double>> traces(count, std::vector<double>(size + 1, -7.0));
    std::vector<BatchLane> lanes;
    for (auto& t : traces) lanes.push_back({loop.loop.get(), w.data(), nullptr, 0, t.data()});
    std::vector<RolloutSums> sums(count);
    models::RunRolloutBatch(lanes, sums);
    for (std::size_t i = 0; i < count; ++i) {
      EXPECT_EQ(sums[i].traced, count > 2);
      EXPECT_EQ(traces[i][0] == -7.0, count <= 2);
      EXPECT_EQ(traces[i][size - 1] == -7.0, count <= 2);
      EXPECT_EQ(traces[i][size], -7.0);
    }
  }
  // Lanes that run for their traces only are not run where they would run alone: their sums
  // stay as the caller left them. In a chunk they run as any other.
  for (const std::size_t count : {std::size_t{1}, std::size_t{2}, std::size_t{3}}) {
    std::vector<std::vector<double>> traces(count, std::vector<double>(size));
    std::vector<BatchLane> lanes;
    for (auto& t : traces) lanes.push_back({loop.loop.get(), w.data(), nullptr, 0, t.data(), true});
    RolloutSums untouched;
    untouched.error_sq = -1.0;
    std::vector<RolloutSums> sums(count, untouched);
    models::RunRolloutBatch(lanes, sums);
    const RolloutSums alone = models::RunRolloutSums({loop.loop.get(), w.data()});
    for (std::size_t i = 0; i < count; ++i) {
      EXPECT_EQ(sums[i].traced, count > 2);
      EXPECT_EQ(sums[i].error_sq, count > 2 ? alone.error_sq : -1.0);
    }
  }
  CaseConfig kanayama = PresetCase("paper-circle");
  kanayama.controller.kind = KanayamaKind{};
  const auto law = BuildClosedLoop<double>(kanayama);
  const std::vector<double> law_gains = {1.0, 4.0, 2.0};
  std::vector<RolloutSums> law_sums(1);
  law_sums[0].error_sq = -1.0;
  const std::vector<BatchLane> law_lane = {
      {law.get(), law_gains.data(), nullptr, 0, nullptr, true}};
  models::RunRolloutBatch(law_lane, law_sums);
  EXPECT_EQ(law_sums[0].error_sq, -1.0) << "a loop the batch does not cover runs alone";

  // A perturbed lane with a trace is refused before any lane runs.
  models::LoopPerturbation gains;
  gains.wheel_speed_gain = {1.1, 0.9};
  std::vector<double> trace(size);
  std::vector<BatchLane> lanes(4, BatchLane{loop.loop.get(), w.data()});
  lanes[2].perturbation = &gains;
  lanes[2].trace = trace.data();
  std::vector<RolloutSums> sums(lanes.size());
  EXPECT_THROW(models::RunRolloutBatch(lanes, sums), std::invalid_argument);
}

TEST(BatchedForwardSweep, MultiCaseGradientIsTheCaseByCaseSum) {
  // TrackingProblem::EvaluateWithGradient runs its cases' forward sweeps in blocks of lanes;
  // it must give the bits of the case-by-case passes without traces, in case order, for more
  // cases than one block holds and for cases that cannot share a chunk (another integrator).
  SuiteConfig suite = *GeneralTwoHertzDesign().suite;
  suite.base.controller.receding_horizon = {};  // the network alone: lanes and derivatives
  suite.counts = {{"circle", 8}, {"figure_eight", 8}, {"weave", 6}, {"curve", 10},
                  {"straight", 3}};
  suite.horizon_s = {15.0, 30.0};
  std::vector<TrackingCase> cases;
  int i = 0;
  for (CaseConfig c : GenerateSuite(suite)) {
    if (i % 11 == 5 || i % 11 == 6) c.integrator = "exact_zoh";
    if (i % 7 == 3) c.objective_terms.wheel_rate_weight = 2.0;
    cases.push_back(MakeTrackingCase(c, 1.0 + 0.25 * (i++ % 3)));
  }
  ASSERT_GT(cases.size(), 2u * models::BatchRolloutLanes());
  TrackingProblemOptions constrained;
  constrained.wheel_speed_constraint_mps = 0.4;
  constrained.wheel_acceleration_constraint_mps2 = 0.5;
  const TrackingProblem problem(cases, constrained);
  double total = 0;
  std::vector<RolloutDerivatives> derivatives;
  for (const TrackingCase& c : cases) {
    total += c.weight;
    derivatives.emplace_back(c.loop, c.terms);
  }
  DerivativeWorkspace workspace;
  for (const auto& w : Candidates(problem.Dimension(), 4, 37)) {
    std::vector<double> expected_g(w.size(), 0.0);
    double j = 0;
    for (std::size_t k = 0; k < cases.size(); ++k) {
      j += cases[k].weight *
           derivatives[k].CostAndGradient(w, cases[k].weight / total, expected_g, &workspace);
    }
    j /= total;
    std::vector<double> g(w.size());
    const double value = problem.EvaluateWithGradient(w, g);
    bool finite = std::isfinite(j);
    for (double v : expected_g) finite = finite && std::isfinite(v);
    if (!finite) {
      EXPECT_EQ(value, std::numeric_limits<double>::infinity());
      continue;
    }
    ASSERT_TRUE(SameBits(value, j)) << value << " vs " << j;
    ASSERT_TRUE(SameBits(value, problem.Evaluate(w)));
    for (std::size_t k = 0; k < g.size(); ++k) {
      ASSERT_TRUE(SameBits(g[k], expected_g[k])) << "entry " << k << ": " << g[k] << " vs "
                                                 << expected_g[k];
    }
    // The residuals and the constraints (the commanded wheel speeds, their steps) with their
    // Jacobians, against each case's forward pass without a trace, case after case.
    const std::size_t p = w.size();
    std::vector<double> residuals(problem.NumResiduals()), jacobian(residuals.size() * p);
    std::vector<double> constraints(problem.NumConstraints()), cjacobian(constraints.size() * p);
    ASSERT_TRUE(problem.EvaluateResiduals(w, residuals, jacobian));
    ASSERT_TRUE(problem.EvaluateConstraints(w, constraints, cjacobian));
    std::size_t row = 0, crow = 0;
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const RolloutDerivatives& d = derivatives[k];
      const std::size_t rows = d.NumResiduals();
      const std::size_t wheels = d.NumWheelSpeeds();
      std::vector<double> r(rows), rj(rows * p), u(wheels), uj(wheels * p);
      ASSERT_TRUE(d.Forward(w, {std::sqrt(cases[k].weight / total), r, rj, u, uj}, &workspace));
      for (std::size_t e = 0; e < rows; ++e) {
        ASSERT_TRUE(SameBits(residuals[row + e], r[e])) << "case " << k << " residual " << e;
      }
      for (std::size_t e = 0; e < rj.size(); ++e) {
        ASSERT_TRUE(SameBits(jacobian[row * p + e], rj[e])) << "case " << k << " Jacobian " << e;
      }
      for (std::size_t e = 0; e < wheels; ++e) {
        ASSERT_TRUE(SameBits(constraints[crow + e], u[e])) << "case " << k << " wheel " << e;
      }
      for (std::size_t e = 0; e < uj.size(); ++e) {
        ASSERT_TRUE(SameBits(cjacobian[crow * p + e], uj[e])) << "case " << k << " wheel row " << e;
      }
      row += rows;
      crow += 2 * wheels;  // the speeds, then their steps
    }
  }
}

}  // namespace
}  // namespace kinetune::toolbox

#include "kinetune/solvers/cfa_abc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace kinetune::solvers {

CfaAbcOptions CfaAbcOptions::Paper() { return CfaAbcOptions{}; }

CfaAbcOptions CfaAbcOptions::Kinetune() {
  CfaAbcOptions o;
  o.cfa = FireflyOptions::KinetuneCfa();
  o.abc = AbcOptions::Kinetune();
  // The paper design's evaluation count (~23,000), so that the presets compare at equal cost.
  o.stop.max_evaluations = 23000;
  // A quarter of the budget explores (CFA), the rest refines (ABC): CFA's gains flatten after
  // a few thousand evaluations, ABC's continue (validation/TUNING.md).
  o.cfa_share = 0.25;
  o.cfa.stop.max_iterations = 0;
  o.abc.stop.max_iterations = 0;
  // In the hybrid the CFA stage explores: a larger random step that anneals to 0.01, not 1e-4,
  // keeps the swarm from collapsing onto a poor controller early (lemniscate, 60 seeds of CFA
  // at 11,000 evaluations: 3 runs stuck above J = 0.01 with 0.2 / 1e-4, none with 0.4 / 0.01).
  o.cfa.alpha = 0.4;
  o.cfa.alpha_final = 0.01;
  // CFA's swarm has collapsed when it hands over; only its best is handed on, and ABC refines
  // it with a small colony (3 sources: the onlookers work on the best, the two others explore).
  o.handover = 1;
  o.abc.food_sources = 3;
  return o;
}

namespace {

// Keys the composite owns: the stages inherit them.
const std::vector<std::string> kInherited = {"seed",         "parallel",     "threads",
                                             "target_f",     "time_limit_s", "finish_iteration"};

// A stage's own cap combined with what the composite still allows (0 = no limit).
template <class T>
T Combine(T own, T cap) {
  if (cap <= 0) return own;
  if (own <= 0) return cap;
  return std::min(own, cap);
}

template <class StageOptions>
StageOptions Inherit(StageOptions stage, const CfaAbcOptions& o, std::uint64_t seed,
                     std::int64_t evaluations_left, int iterations_left, double time_left_s) {
  stage.seed = seed;
  stage.parallel = o.parallel;
  stage.threads = o.threads;
  stage.stop.target_f = o.stop.target_f;
  stage.stop.finish_iteration = o.stop.finish_iteration;
  stage.stop.time_limit_s = time_left_s;
  stage.stop.max_evaluations = Combine(stage.stop.max_evaluations, evaluations_left);
  stage.stop.max_iterations = Combine(stage.stop.max_iterations, iterations_left);
  return stage;
}

// Turns a stage's iterations into iterations of the composite run.
class StageForwarder final : public Observer {
 public:
  StageForwarder(SolverContext& context, std::int64_t evaluations_offset)
      : context_(context), offset_(evaluations_offset) {}
  ObserverAction OnIteration(const IterationRecord& record) override {
    return context_.ForwardStageIteration(record, offset_);
  }

 private:
  SolverContext& context_;
  std::int64_t offset_;
};

bool EndsTheRun(TerminationReason r) {
  return IsFailure(r) || r == TerminationReason::kUserStop ||
         r == TerminationReason::kTargetReached || r == TerminationReason::kTimeLimit;
}

// cfa_share > 0: the stages' evaluation caps from the share, their iteration caps lifted.
CfaAbcOptions ApplyShare(CfaAbcOptions o) {
  if (o.cfa_share <= 0.0) return o;
  o.cfa.stop.max_evaluations = std::max<std::int64_t>(
      1, std::llround(o.cfa_share * static_cast<double>(o.stop.max_evaluations)));
  o.cfa.stop.max_iterations = 0;
  o.abc.stop.max_evaluations = 0;
  o.abc.stop.max_iterations = 0;
  o.cfa_share = 0.0;
  return o;
}

}  // namespace

const OptionTable<CfaAbcOptions>& CfaAbcOptions::Table() {
  using O = CfaAbcOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendSolverOptionFields(&t);
    t.push_back(IntegerField<O>("handover", [](auto& o) -> auto& { return o.handover; },
                                Rule::AtLeast(0),
                                "CFA individuals (best first) seeding ABC, 0 = all it can take"));
    t.push_back(RealField<O>("cfa_share", [](auto& o) -> auto& { return o.cfa_share; },
                             Rule::Closed(0, 1),
                             "fraction of max_evaluations for CFA, 0 = the stages' own limits"));
    t.push_back(EnumField<O, HandoverFill>(
        "handover_fill", [](auto& o) -> auto& { return o.handover_fill; },
        {{"uniform", HandoverFill::kUniform}, {"around_best", HandoverFill::kAroundBest}},
        "where the food sources not handed over start"));
    t.push_back(RealField<O>("handover_radius", [](auto& o) -> auto& { return o.handover_radius; },
                             Rule::GreaterThan(0), "around_best radius, fraction of the box"));
    AppendNested(&t, FireflyOptions::Table(), &O::cfa, "cfa", kInherited);
    AppendNested(&t, AbcOptions::Table(), &O::abc, "abc", kInherited);
    return t;
  }();
  return table;
}

bool CfaAbcOptions::IsValid(std::string* why) const {
  if (!CheckOptionFields(*this, Table(), "CfaAbcOptions", why)) return false;
  if (cfa_share > 0.0 && stop.max_evaluations <= 0) {
    if (why != nullptr) {
      std::ostringstream os;
      os << "CfaAbcOptions::cfa_share = " << cfa_share
         << "; needs max_evaluations > 0 (the share is of the evaluation budget)";
      *why = os.str();
    }
    return false;
  }
  if (cfa_share > 0.0) return ApplyShare(*this).IsValid(why);
  // The stages as they will run (bounded by the composite's limits where theirs are 0).
  std::string stage_why;
  const FireflyOptions c = Inherit(cfa, *this, seed, stop.max_evaluations, stop.max_iterations,
                                   stop.time_limit_s);
  if (!c.IsValid(&stage_why)) {
    if (why != nullptr) *why = "CfaAbcOptions::cfa: " + stage_why;
    return false;
  }
  const AbcOptions a = Inherit(abc, *this, seed, stop.max_evaluations, stop.max_iterations,
                               stop.time_limit_s);
  if (!a.IsValid(&stage_why)) {
    if (why != nullptr) *why = "CfaAbcOptions::abc: " + stage_why;
    return false;
  }
  return true;
}

CfaAbcSolver::CfaAbcSolver(CfaAbcOptions options) : options_(std::move(options)) {}

OptionMap CfaAbcSolver::GetOptions() const {
  return GetOptionFields(options_, CfaAbcOptions::Table());
}

void CfaAbcSolver::Run(SolverContext& context) const {
  const CfaAbcOptions o = ApplyShare(options_);
  const Problem& problem = context.problem();

  // ---- stage 1: CFA from the caller's start (pseudo-code steps 1-14) ----
  FireflySolver cfa(Inherit(o.cfa, o, o.seed, o.stop.max_evaluations, o.stop.max_iterations,
                            o.stop.time_limit_s),
                    "cfa");
  StageForwarder forward_cfa(context, 0);
  std::vector<Observer*> cfa_observers{&forward_cfa};
  const Summary s1 = cfa.Minimize(problem, context.start(), cfa_observers);
  context.AbsorbStage(s1, "cfa");
  if (!s1.history.empty()) {
    context.summary().history.insert(context.summary().history.begin(), s1.history.front());
  }
  context.summary().initial_f = s1.initial_f;
  context.SetFinalPopulation(s1.population, s1.population_f);
  if (EndsTheRun(s1.termination)) {
    context.Stop(s1.termination, "cfa stage: " + s1.message);
    return;
  }

  const std::int64_t used = context.evaluations();
  const std::int64_t evaluations_left =
      o.stop.max_evaluations > 0 ? o.stop.max_evaluations - used : 0;
  const int iterations_left = o.stop.max_iterations > 0 ? o.stop.max_iterations - s1.iterations : 0;
  const double time_left =
      o.stop.time_limit_s > 0.0 ? o.stop.time_limit_s - context.ElapsedSeconds() : 0.0;
  if (o.stop.max_evaluations > 0 && evaluations_left <= 0) {
    context.Stop(TerminationReason::kBudgetExhausted, "budget spent by the cfa stage");
    return;
  }
  if (o.stop.max_iterations > 0 && iterations_left <= 0) {
    context.Stop(TerminationReason::kMaxIterations, "iterations spent by the cfa stage");
    return;
  }
  if (o.stop.time_limit_s > 0.0 && time_left <= 0.0) {
    context.Stop(TerminationReason::kTimeLimit, "time spent by the cfa stage");
    return;
  }

  // ---- hand-over: CFA's population, best first, with its values (step "best solution found
  // by CFA are regarded as initial point for ABC") ----
  const int food = o.abc.food_sources;
  const int available = static_cast<int>(s1.population.size());
  const int h = std::min(available, o.handover > 0 ? std::min(o.handover, food) : food);
  Start handover;
  handover.points.assign(s1.population.begin(), s1.population.begin() + h);
  handover.values.assign(s1.population_f.begin(), s1.population_f.begin() + h);
  if (!s1.best_x.empty() && (h == 0 || s1.best_f < handover.values.front())) {
    // A non-elitist stage (plain FA) may have lost its best point: hand it over first.
    handover.points.insert(handover.points.begin(), s1.best_x);
    handover.values.insert(handover.values.begin(), s1.best_f);
    if (static_cast<int>(handover.points.size()) > std::max(h, 1)) {
      handover.points.pop_back();
      handover.values.pop_back();
    }
  }

  if (o.handover_fill == HandoverFill::kAroundBest && !handover.points.empty()) {
    // The rest of the colony around CFA's best, from an engine of its own (seed
    // MixSeed(MixSeed(seed)), independent of both stages'). A Start carries values for all of
    // its points or none, so ABC re-evaluates the handed-over ones too (one extra evaluation
    // for handover = 1).
    const Bounds& b = context.bounds();
    Rng fill_rng(MixSeed(MixSeed(o.seed)));
    const std::vector<double> centre = handover.points.front();
    while (static_cast<int>(handover.points.size()) < food) {
      std::vector<double> x = centre;
      for (std::size_t m = 0; m < x.size(); ++m) {
        x[m] += Uniform(fill_rng, -1.0, 1.0) * o.handover_radius * (b.upper[m] - b.lower[m]);
      }
      ApplyBoundHandling(BoundHandling::kClip, b, x, fill_rng);
      handover.points.push_back(std::move(x));
    }
    handover.values.clear();
  }

  // ---- stage 2: ABC with what is left (steps 15-20) ----
  AbcSolver abc(
      Inherit(o.abc, o, MixSeed(o.seed), evaluations_left, iterations_left, time_left));
  StageForwarder forward_abc(context, used);
  std::vector<Observer*> abc_observers{&forward_abc};
  const Summary s2 = abc.Minimize(problem, handover, abc_observers);
  context.AbsorbStage(s2, "abc");
  if (!s2.population.empty()) context.SetFinalPopulation(s2.population, s2.population_f);
  context.Stop(s2.termination, "abc stage: " + s2.message);
}

}  // namespace kinetune::solvers

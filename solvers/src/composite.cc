#include "kinetune/solvers/composite.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "kinetune/solvers/local_solver.h"
#include "kinetune/solvers/random.h"
#include "kinetune/solvers/thread_pool.h"

namespace kinetune::solvers {

namespace {

template <class T>
T Combine(T own, T cap) {
  if (cap <= 0) return own;
  if (own <= 0) return cap;
  return std::min(own, cap);
}

bool EndsTheRun(TerminationReason r) {
  return IsFailure(r) || r == TerminationReason::kUserStop ||
         r == TerminationReason::kTargetReached || r == TerminationReason::kTimeLimit;
}

// Forwards a stage's iterations as iterations of the composite.
class StageForwarder final : public Observer {
 public:
  StageForwarder(SolverContext& context, std::int64_t offset)
      : context_(context), offset_(offset) {}
  ObserverAction OnIteration(const IterationRecord& record) override {
    return context_.ForwardStageIteration(record, offset_);
  }

 private:
  SolverContext& context_;
  std::int64_t offset_;
};

int ResolveThreads(const SolverOptions& o) {
  if (!o.parallel) return 1;
  int n = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, n);
}

std::string Prefixed(const OptionMap& map, const std::string& prefix, OptionMap* out) {
  // Common keys are the composite's: they are not echoed per stage.
  static const std::vector<std::string> kCommon = {"seed",         "max_evaluations",
                                                   "target_f",     "time_limit_s",
                                                   "parallel",     "threads",
                                                   "finish_iteration"};
  for (const auto& [key, value] : map) {
    if (std::find(kCommon.begin(), kCommon.end(), key) != kCommon.end()) continue;
    (*out)[prefix + "." + key] = value;
  }
  return prefix;
}

}  // namespace

void ApplyStageLimits(const StageLimits& limits, SolverOptions* stage) {
  stage->seed = limits.seed;
  stage->stop.max_evaluations = Combine(stage->stop.max_evaluations, limits.max_evaluations);
  stage->stop.time_limit_s = Combine(stage->stop.time_limit_s, limits.time_limit_s);
  stage->stop.target_f = std::max(stage->stop.target_f, limits.target_f);
  stage->parallel = limits.parallel;
  stage->threads = limits.threads;
}

// ---- multi-start ---------------------------------------------------------------------------

const OptionTable<MultiStartOptions>& MultiStartOptions::Table() {
  using O = MultiStartOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendSolverOptionFields(&t);
    t.push_back(IntegerField<O>("starts", [](auto& o) -> auto& { return o.starts; },
                                Rule::AtLeast(1), "local runs from points of the box"));
    t.push_back(RealField<O>("start_scale", [](auto& o) -> auto& { return o.start_scale; },
                             Rule::OpenClosed(0, 1),
                             "sampled starts shrunk towards the box centre by this factor"));
    t.push_back(BoolField<O>("fill_budget", [](auto& o) -> auto& { return o.fill_budget; },
                             "restart from new points until the budget is spent"));
    return t;
  }();
  return table;
}

bool MultiStartOptions::IsValid(std::string* why) const {
  if (!CheckOptionFields(*this, Table(), "MultiStartOptions", why)) return false;
  if (fill_budget && stop.max_evaluations <= 0 && stop.time_limit_s <= 0.0) {
    if (why != nullptr) {
      *why = "MultiStartOptions::fill_budget = true; needs a budget to fill: max_evaluations > 0 "
             "or time_limit_s > 0";
    }
    return false;
  }
  return true;
}

void RunMultiStart(SolverContext& context, const MultiStartOptions& o, const StageFactory& stage) {
  const Problem& problem = context.problem();
  const int starts = o.starts;
  // The starting points, evaluated by the framework as one batch (history[0], initial_f).
  std::vector<std::vector<double>> points = context.InitialPopulation(starts);
  ShrinkSampledPoints(context, o.start_scale, &points);
  const std::vector<double> values = context.EvaluateInitial(points);
  if (context.stopped()) return;
  const std::int64_t initial = context.evaluations();

  const StopCriteria& stop = o.stop;
  std::int64_t share = 0;
  // The starts the budget can fund: all of them, unless it leaves fewer evaluations than there
  // are starts (each then gets one; the rest are not run, or the budget would be overshot).
  int funded = starts;
  if (stop.max_evaluations > 0) {
    const std::int64_t left = stop.max_evaluations - initial;
    share = std::max<std::int64_t>(1, left / starts);
    funded = static_cast<int>(std::clamp<std::int64_t>(left, 0, starts));
    if (funded == 0) {
      context.Stop(TerminationReason::kBudgetExhausted,
                   std::to_string(initial) + " evaluations, budget " +
                       std::to_string(stop.max_evaluations) + ": spent on the starting points");
    }
  }
  const int threads = o.stage_thread_safe ? ResolveThreads(o) : 1;
  std::unique_ptr<ThreadPool> pool;
  if (threads > 1) pool = std::make_unique<ThreadPool>(threads);

  std::vector<std::vector<double>> bests;
  std::vector<double> best_fs;
  int failed = 0;
  int converged = 0;
  int discarded = 0;
  int best_run = -1;
  std::string first_failure;
  TerminationReason first_failure_reason = TerminationReason::kProblemError;
  std::string best_message;
  bool stop_now = false;
  std::int64_t total_evaluations = initial;
  // Takes run i's Summary into the composite (in run order) and applies the stop rules.
  auto absorb = [&](int i, Summary& s) {
    // AbsorbStage counts the stages' evaluations only; the starts' evaluations are added back
    // by the forwarded record below.
    context.AbsorbStage(s, "stage");
    total_evaluations += s.evaluations;
    if (s.termination == TerminationReason::kConverged) ++converged;
    if (IsFailure(s.termination)) {
      ++failed;
      if (first_failure.empty()) {
        first_failure = "start " + std::to_string(i) + ": " + s.message;
        first_failure_reason = s.termination;
      }
    }
    // A run that failed after finding a finite point (a local solver stalling) still counts.
    if (!s.best_x.empty() && std::isfinite(s.best_f)) {
      bests.push_back(s.best_x);
      best_fs.push_back(s.best_f);
      if (best_run < 0 || s.best_f < best_fs[best_run]) {
        best_run = static_cast<int>(bests.size()) - 1;
        std::ostringstream os;
        os << "start " << i << " (f = " << s.best_f << "): " << s.message;
        best_message = os.str();
      }
    }
    IterationRecord record;
    record.solver = s.solver;
    record.evaluations = total_evaluations;
    record.best_f = context.best_f();
    record.best_x = context.best_x();
    record.population_best_f = std::max(s.best_f, context.best_f());
    record.elapsed_s = context.ElapsedSeconds();
    if (context.ForwardStageIteration(record, 0) == ObserverAction::kStop) {
      context.Stop(TerminationReason::kUserStop, "stopped by an observer");
      stop_now = true;
    } else if (context.best_f() <= stop.target_f) {
      std::ostringstream os;
      os << "best objective " << context.best_f() << " <= target_f " << stop.target_f;
      context.Stop(TerminationReason::kTargetReached, os.str());
      stop_now = true;
    } else if (stop.max_evaluations > 0 && context.evaluations() >= stop.max_evaluations) {
      std::ostringstream os;
      os << context.evaluations() << " evaluations, budget " << stop.max_evaluations;
      context.Stop(TerminationReason::kBudgetExhausted, os.str());
      stop_now = true;
    } else if (stop.time_limit_s > 0.0 && context.ElapsedSeconds() >= stop.time_limit_s) {
      std::ostringstream os;
      os << "time limit " << stop.time_limit_s << " s";
      context.Stop(TerminationReason::kTimeLimit, os.str());
      stop_now = true;
    }
  };
  for (int begin = 0; begin < funded && !stop_now; begin += threads) {
    const int end = std::min(funded, begin + threads);
    std::vector<Summary> runs(end - begin);
    StageLimits limits;
    limits.max_evaluations = share;
    limits.target_f = stop.target_f;
    limits.parallel = false;  // the runs themselves are what runs in parallel
    limits.threads = 1;
    if (stop.time_limit_s > 0.0) {
      limits.time_limit_s = stop.time_limit_s - context.ElapsedSeconds();
      if (limits.time_limit_s <= 0.0) {
        context.Stop(TerminationReason::kTimeLimit, "time limit reached before start " +
                                                        std::to_string(begin));
        break;
      }
    }
    auto run_one = [&](int b) {
      const int i = begin + b;
      StageLimits own = limits;
      own.seed = MixSeed(o.seed + static_cast<std::uint64_t>(i));
      std::unique_ptr<Solver> solver = stage(own);
      runs[b] = solver->Minimize(problem, Start{{points[i]}, {values[i]}});
    };
    if (pool && end - begin > 1) {
      pool->ParallelFor(end - begin, run_one);
    } else {
      for (int b = 0; b < end - begin; ++b) run_one(b);
    }
    // In start order, as a serial loop would.
    for (int b = 0; b < end - begin; ++b) {
      if (stop_now) {
        ++discarded;
        continue;
      }
      absorb(begin + b, runs[b]);
    }
  }
  // Restarts: the budget the starts left, spent from new points of the box.
  int restarts = 0;
  for (int i = starts; o.fill_budget && !stop_now && !context.stopped(); ++i) {
    StageLimits own;
    own.target_f = stop.target_f;
    own.parallel = false;
    own.threads = 1;
    own.seed = MixSeed(o.seed + static_cast<std::uint64_t>(i));
    if (stop.time_limit_s > 0.0) {
      own.time_limit_s = stop.time_limit_s - context.ElapsedSeconds();
      if (own.time_limit_s <= 0.0) {
        std::ostringstream os;
        os << "time limit " << stop.time_limit_s << " s (" << restarts << " restarts)";
        context.Stop(TerminationReason::kTimeLimit, os.str());
        break;
      }
    }
    // A sampled point shrunk towards the centre, as the sampled starts are.
    std::vector<double> x = context.SamplePoint();
    const Bounds& box = context.bounds();
    for (std::size_t m = 0; m < x.size() && o.start_scale != 1.0; ++m) {
      const double c = 0.5 * (box.lower[m] + box.upper[m]);
      x[m] = std::clamp(c + o.start_scale * (x[m] - c), box.lower[m], box.upper[m]);
    }
    double f = 0.0;
    if (!context.Evaluate(x, &f)) {
      context.Stop(TerminationReason::kBudgetExhausted,
                   std::to_string(context.evaluations()) + " evaluations, budget " +
                       std::to_string(stop.max_evaluations));
      break;
    }
    ++total_evaluations;
    if (stop.max_evaluations > 0) {
      own.max_evaluations = stop.max_evaluations - total_evaluations;
      if (own.max_evaluations <= 0) {
        // The last evaluation went to the restart's point itself (it competes as a sample).
        std::ostringstream os;
        os << total_evaluations << " evaluations, budget " << stop.max_evaluations << " ("
           << restarts << " restarts)";
        context.Stop(TerminationReason::kBudgetExhausted, os.str());
        break;
      }
    }
    ++restarts;
    std::unique_ptr<Solver> solver = stage(own);
    Summary s = solver->Minimize(problem, Start{{x}, {f}});
    absorb(i, s);
  }
  context.AddCounter("starts", starts);
  if (o.fill_budget) context.AddCounter("restarts", restarts);
  context.AddCounter("failed_runs", failed);
  context.AddCounter("converged_runs", converged);
  context.AddCounter("discarded_runs", discarded);
  if (!bests.empty()) context.SetFinalPopulation(bests, best_fs);
  if (bests.empty() && !first_failure.empty()) {
    context.Stop(first_failure_reason, "every local run failed; first failure, " + first_failure);
  }
  // Every start ran: the composite's natural end; "converged" only if every run was.
  std::ostringstream os;
  os << starts << " starts (" << converged << " converged, " << failed << " ended in failure";
  if (funded < starts) os << ", " << starts - funded << " without budget";
  os << "); best from " << best_message;
  context.Stop(converged == starts ? TerminationReason::kConverged
                                   : TerminationReason::kMaxIterations,
               os.str());
}

MultiStartSolver::MultiStartSolver(std::string name, StageFactory stage,
                                   MultiStartOptions options, OptionMap stage_options)
    : name_(std::move(name)),
      stage_(std::move(stage)),
      options_(std::move(options)),
      stage_options_(std::move(stage_options)) {}

bool MultiStartSolver::IsValid(std::string* why) const {
  if (!options_.IsValid(why)) return false;
  if (!stage_) {
    if (why != nullptr) *why = "MultiStartSolver: no stage solver";
    return false;
  }
  // The stage as RunMultiStart will make it.
  StageLimits limits;
  limits.seed = options_.seed;
  limits.target_f = options_.stop.target_f;
  limits.time_limit_s = options_.stop.time_limit_s;
  if (options_.stop.max_evaluations > 0) {
    limits.max_evaluations = std::max<std::int64_t>(
        1, (options_.stop.max_evaluations - options_.starts) / options_.starts);
  }
  const std::unique_ptr<Solver> probe = stage_(limits);
  if (!probe) {
    if (why != nullptr) *why = "MultiStartSolver: the stage factory made no solver";
    return false;
  }
  std::string stage_why;
  if (!probe->IsValid(&stage_why)) {
    if (why != nullptr) *why = "MultiStartSolver '" + name_ + "' stage: " + stage_why;
    return false;
  }
  return true;
}

OptionMap MultiStartSolver::GetOptions() const {
  OptionMap map = GetOptionFields(options_, MultiStartOptions::Table());
  Prefixed(stage_options_, "stage", &map);
  return map;
}

// ---- X then Y ------------------------------------------------------------------------------

const OptionTable<PolishOptions>& PolishOptions::Table() {
  using O = PolishOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendSolverOptionFields(&t);
    t.push_back(RealField<O>(
        "first_share", [](auto& o) -> auto& { return o.first_share; }, Rule::OpenClosed(0, 1),
        "share of max_evaluations for the first stage (when a budget is set)"));
    return t;
  }();
  return table;
}

bool PolishOptions::IsValid(std::string* why) const {
  return CheckOptionFields(*this, Table(), "PolishOptions", why);
}

PolishSolver::PolishSolver(std::string name, std::string first_name, StageFactory first,
                           std::string second_name, StageFactory second, PolishOptions options)
    : name_(std::move(name)),
      first_name_(std::move(first_name)),
      first_(std::move(first)),
      second_name_(std::move(second_name)),
      second_(std::move(second)),
      options_(std::move(options)) {}

bool PolishSolver::IsValid(std::string* why) const {
  if (!options_.IsValid(why)) return false;
  StageLimits limits;
  limits.seed = options_.seed;
  limits.target_f = options_.stop.target_f;
  limits.time_limit_s = options_.stop.time_limit_s;
  if (options_.stop.max_evaluations > 0) {
    limits.max_evaluations = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(
               std::floor(options_.first_share * options_.stop.max_evaluations)));
  }
  for (const auto* stage : {&first_, &second_}) {
    const std::unique_ptr<Solver> probe = (*stage) ? (*stage)(limits) : nullptr;
    if (!probe) {
      if (why != nullptr) *why = "PolishSolver '" + name_ + "': a stage factory made no solver";
      return false;
    }
    std::string stage_why;
    if (!probe->IsValid(&stage_why)) {
      if (why != nullptr) *why = "PolishSolver '" + name_ + "' stage " + probe->Name() + ": " +
                                 stage_why;
      return false;
    }
  }
  return true;
}

OptionMap PolishSolver::GetOptions() const {
  OptionMap map = GetOptionFields(options_, PolishOptions::Table());
  StageLimits limits;
  limits.seed = options_.seed;
  if (auto s = first_(limits)) Prefixed(s->GetOptions(), first_name_, &map);
  if (auto s = second_(limits)) Prefixed(s->GetOptions(), second_name_, &map);
  return map;
}

void PolishSolver::Run(SolverContext& context) const {
  const PolishOptions& o = options_;
  const Problem& problem = context.problem();
  const StopCriteria& stop = o.stop;

  // ---- stage 1 ----
  StageLimits limits;
  limits.seed = o.seed;
  limits.target_f = stop.target_f;
  limits.parallel = o.parallel;
  limits.threads = o.threads;
  limits.time_limit_s = stop.time_limit_s;
  if (stop.max_evaluations > 0) {
    limits.max_evaluations = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(std::floor(o.first_share * stop.max_evaluations)));
  }
  const std::unique_ptr<Solver> first = first_(limits);
  StageForwarder forward_first(context, 0);
  std::vector<Observer*> first_observers{&forward_first};
  const Summary s1 = first->Minimize(problem, context.start(), first_observers);
  context.AbsorbStage(s1, first_name_);
  if (!s1.history.empty()) {
    context.summary().history.insert(context.summary().history.begin(), s1.history.front());
  }
  context.summary().initial_f = s1.initial_f;
  context.SetFinalPopulation(s1.population, s1.population_f);
  std::ostringstream split;
  split << first_name_ << " " << s1.evaluations << " evaluations";
  if (EndsTheRun(s1.termination) || s1.best_x.empty()) {
    context.Stop(s1.termination, first_name_ + " stage: " + s1.message + " (" + split.str() +
                                     "; " + second_name_ + " skipped)");
    return;
  }
  const std::int64_t used = context.evaluations();
  if (stop.max_evaluations > 0 && used >= stop.max_evaluations) {
    context.Stop(TerminationReason::kBudgetExhausted,
                 "budget spent by the " + first_name_ + " stage (" + split.str() + ")");
    return;
  }

  // ---- stage 2: from the first stage's best point ----
  StageLimits second_limits = limits;
  second_limits.seed = MixSeed(o.seed);
  second_limits.max_evaluations = stop.max_evaluations > 0 ? stop.max_evaluations - used : 0;
  if (stop.time_limit_s > 0.0) {
    second_limits.time_limit_s = stop.time_limit_s - context.ElapsedSeconds();
    if (second_limits.time_limit_s <= 0.0) {
      context.Stop(TerminationReason::kTimeLimit,
                   "time spent by the " + first_name_ + " stage (" + split.str() + ")");
      return;
    }
  }
  const std::unique_ptr<Solver> second = second_(second_limits);
  StageForwarder forward_second(context, used);
  std::vector<Observer*> second_observers{&forward_second};
  const Summary s2 =
      second->Minimize(problem, Start{{s1.best_x}, {s1.best_f}}, second_observers);
  context.AbsorbStage(s2, second_name_);
  if (!s2.population.empty()) {
    context.SetFinalPopulation(s2.population, s2.population_f);
  } else if (!s2.best_x.empty()) {
    context.SetFinalPopulation({s2.best_x}, {s2.best_f});
  }
  split << ", then " << second_name_ << " " << s2.evaluations << " evaluations";
  // A local polish that stalls without improving on the first stage's best (a line search
  // failing at a kink, say) is a local solver's kProblemError, but not the hybrid's failure:
  // the first stage's point stands, and so does the reason that stage ended.
  const auto stalled = s2.counters.find("stalled");
  if (s2.termination == TerminationReason::kProblemError && stalled != s2.counters.end() &&
      stalled->second > 0 && !s1.best_x.empty()) {
    context.Stop(s1.termination, second_name_ + " stage: " + s2.message +
                                     "; could not improve on the " + first_name_ +
                                     " stage's best, which is kept (budget split: " +
                                     split.str() + ")");
    return;
  }
  context.Stop(s2.termination, second_name_ + " stage: " + s2.message + " (budget split: " +
                                   split.str() + ")");
}

}  // namespace kinetune::solvers

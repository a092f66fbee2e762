#include "kinetune/toolbox/design/design.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "kinetune/solvers/observers.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/solvers/thread_pool.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/open_loop_bound.h"

namespace kinetune::toolbox {

namespace {

// Which stage of a composite ran each iteration, for the convergence plot and history.csv.
class StageObserver final : public solvers::Observer {
 public:
  explicit StageObserver(std::vector<std::string>* stages) : stages_(stages) {}
  solvers::ObserverAction OnIteration(const solvers::IterationRecord& record) override {
    if (record.iteration >= 0) {
      if (stages_->size() <= static_cast<std::size_t>(record.iteration)) {
        stages_->resize(record.iteration + 1);
      }
      (*stages_)[record.iteration] = std::string(record.solver);
    }
    return solvers::ObserverAction::kContinue;
  }

 private:
  std::vector<std::string>* stages_;
};

// The case's open-loop bound for the report. One start (the feedforward speeds) suffices under
// Euler: all 8 starts of validation/results/open-loop-bound.md agree within 1% on both paper
// cases. Under exact ZOH it is the best of one local minimum, and the note says so.
void AddOpenLoopBound(DesignCaseResult* r) {
  const OpenLoopBoundOptions o = ReportBoundOptions();
  const std::string& solver = o.solver;
  const std::string& integrator = r->config.integrator;
  if (solver.empty()) {
    r->bound_note = "not computed: kinetune was built without Ceres and Ipopt";
    return;
  }
  try {
    const OpenLoopBound b = ComputeOpenLoopBound(r->config, o);
    r->open_loop_bound = b.J;
    r->bound_note = "J minimised over the wheel-speed sequence itself (" + solver +
                    " from the reference's feedforward speeds";
    if (integrator == "exact_zoh") r->bound_note += "; exact ZOH: a local minimum";
    if (b.bound_active) r->bound_note += "; the wheel-speed box is active";
    r->bound_note += ")";
  } catch (const std::exception& e) {  // e.g. cvode: OpenLoopProblem names the integrators
    r->bound_note = std::string("not computed: ") + e.what();
  }
}

// fn(i) for every case i on `threads` threads (0: one per core). Each call is a deterministic
// single-threaded run writing its own slot: the results do not depend on the thread count.
template <typename Fn>
void ParallelOverCases(std::size_t n, int threads, const Fn& fn) {
  const int wanted = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  const int used = std::max(1, std::min(wanted, static_cast<int>(n)));
  if (used == 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  solvers::ThreadPool pool(used);
  pool.ParallelFor(static_cast<int>(n), [&fn](int i) { fn(static_cast<std::size_t>(i)); });
}

// Kanayama's law tuned on one case alone, as validation/bound/generalisation tunes it on each
// held-out path (3000 evaluations, seed 1), single-threaded. Its J (eq. 38).
double TunedKanayamaJ(const CaseConfig& c) {
  DesignConfig d = KanayamaTuningDesign({c}, 3000);
  d.solver_options["parallel"] = false;
  d.seed = 1;
  DesignRunOptions quiet;
  quiet.open_loop_bound = false;
  const DesignResult r = RunDesign(d, quiet);
  if (!r.Ok()) {
    throw ConfigError("design '" + c.name + "': case_weights \"kanayama\": tuning Kanayama's law "
                      "failed: " + r.summary.message);
  }
  return r.J;
}

// SuiteConfig::case_weights == "kanayama": each case weighted by 1 / (its tuned Kanayama J),
// normalised to a mean of 1. The cases are tuned side by side, each single-threaded: the same
// weights whatever the thread count.
void ApplyKanayamaWeights(DesignConfig* config) {
  if (!solvers::HasSolver("cfa_abc_then_ceres")) {
    throw ConfigError("design '" + config->name + "': case_weights \"kanayama\" needs the Ceres "
                      "adapter (cfa_abc_then_ceres), which this build lacks");
  }
  const std::size_t n = config->cases.size();
  std::vector<double> j(n, 0.0);
  std::vector<std::exception_ptr> errors(n);
  ParallelOverCases(n, 0, [&](std::size_t i) {
    try {
      j[i] = TunedKanayamaJ(config->cases[i].config);
    } catch (...) {
      errors[i] = std::current_exception();  // the first case's error, whatever the schedule
    }
  });
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(j[i] > 0) || !std::isfinite(j[i])) {
      throw ConfigError("design '" + config->name + "': case_weights \"kanayama\": case '" +
                        config->cases[i].config.name + "' has no finite positive Kanayama J");
    }
    total += 1.0 / j[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    config->cases[i].weight = static_cast<double>(n) / (j[i] * total);
  }
}

}  // namespace

DesignConfig KanayamaTuningDesign(std::vector<CaseConfig> cases, std::int64_t budget) {
  DesignConfig d;
  d.name = "kanayama";
  for (CaseConfig& c : cases) {
    c.controller = ControllerConfig{.kind = KanayamaKind{.gain_bound = 20.0}};
    d.cases.push_back({std::move(c), 1.0});
  }
  d.solver = "cfa_abc_then_ceres";
  d.solver_options = {{"preset", std::string("kinetune")}};
  d.max_evaluations = budget;
  return d;
}

void ApplySuiteCaseWeights(DesignConfig* config) {
  if (config->suite && config->suite->case_weights == "kanayama") ApplyKanayamaWeights(config);
}

bool HasRecedingHorizon(const DesignConfig& config) {
  for (const WeightedCase& c : config.cases) {
    if (c.config.controller.receding_horizon.Enabled()) return true;
  }
  return false;
}

TrackingProblem MakeDesignProblem(const DesignConfig& config) {
  std::vector<TrackingCase> cases;
  const SuitePerturbations none;
  const SuitePerturbations& perturbations = config.suite ? config.suite->perturbations : none;
  for (std::size_t i = 0; i < config.cases.size(); ++i) {
    const WeightedCase& c = config.cases[i];
    // The solver tunes the controller alone: a receding horizon over its commands has no
    // derivatives and costs an optimisation per step; it refines what the design found.
    CaseConfig trained = c.config;
    trained.controller.receding_horizon = {};
    for (TrackingCase& copy :
         MakePerturbedTrackingCases(trained, c.weight, perturbations, static_cast<int>(i))) {
      cases.push_back(std::move(copy));
    }
  }
  // A suite's cases are named by the suite (48 names joined would make a progress line of
  // 1,000 characters); the perturbed copies are the same cases, counted once.
  const std::string name =
      config.suite ? SuiteLabel(config.suite->name, config.cases.size()) : std::string();
  try {
    return TrackingProblem(std::move(cases), {}, name);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("design '") + config.name + "': " + e.what());
  }
}

DesignResult RunDesign(const DesignConfig& design, const DesignRunOptions& options) {
  DesignConfig weighted_config = design;
  ApplySuiteCaseWeights(&weighted_config);
  const DesignConfig& config = weighted_config;
  std::string error;
  std::unique_ptr<solvers::Solver> solver =
      solvers::MakeSolver(config.solver, config.SolverOptionMap(), &error);
  if (!solver) throw ConfigError("design '" + config.name + "': solver: " + error);
  const TrackingProblem problem = MakeDesignProblem(config);

  DesignResult result;
  result.config = config;
  result.solver_options = solver->GetOptions();

  std::unique_ptr<solvers::ProgressObserver> progress;
  solvers::UserStopObserver user_stop(options.stop_flag);
  StageObserver stages(&result.iteration_stage);
  std::vector<solvers::Observer*> observers = {&stages, &user_stop};
  if (options.progress != nullptr) {
    progress = std::make_unique<solvers::ProgressObserver>(*options.progress,
                                                           options.progress_interval_s);
    observers.push_back(progress.get());
  }
  observers.insert(observers.end(), options.observers.begin(), options.observers.end());

  result.summary = solver->Minimize(problem, solvers::Start::Sample(), observers);
  if (result.iteration_stage.empty()) result.iteration_stage.resize(1);
  if (result.iteration_stage[0].empty()) {
    result.iteration_stage[0] =
        result.iteration_stage.size() > 1 ? result.iteration_stage[1] : config.solver;
  }
  if (!result.Ok()) return result;

  const std::vector<double>& x = result.summary.best_x;
  result.objective = problem.Evaluate(x);
  // Each case's results on its nominal robot, with its receding horizon (a robust design's
  // objective is over the cases' perturbed copies, and the solver's over the controller without
  // the horizon; J, like every design's, is that of the cases as configured).
  std::vector<TrackingCase> nominal;
  if ((config.suite && config.suite->perturbations.Any()) || HasRecedingHorizon(config)) {
    for (const WeightedCase& c : config.cases) {
      nominal.push_back(MakeTrackingCase(c.config, c.weight));
    }
  }
  double weighted_j = 0, total_weight = 0;  // Evaluate's sum and order: the same bits
  for (const TrackingCase& c : nominal.empty() ? problem.cases() : nominal) {
    DesignCaseResult r;
    r.name = c.name;
    r.weight = c.weight;
    r.metrics = ComputeMetrics(*c.loop, x, c.terms);
    weighted_j += c.weight * r.metrics.J;
    total_weight += c.weight;
    r.series = Simulate(*c.loop, x);
    r.config = config.cases[result.cases.size()].config;
    result.cases.push_back(std::move(r));
  }
  if (options.plant != nullptr) {
    // The plant's rollouts, one a case, of the loops J was measured on.
    const std::vector<TrackingCase>& loops = nominal.empty() ? problem.cases() : nominal;
    double weighted_plant = 0;
    for (std::size_t i = 0; i < result.cases.size(); ++i) {
      result.cases[i].plant = options.plant->evaluate(i, *loops[i].loop, x);
      weighted_plant += result.cases[i].weight * result.cases[i].plant->J;
    }
    result.plant_J = weighted_plant / total_weight;
    result.plant_name = options.plant->name;
    result.plant_config = options.plant->config;
  }
  const bool bounds = options.open_loop_bound && config.open_loop_bound;
  if (!config.open_loop_bound) {
    for (DesignCaseResult& r : result.cases) {
      r.bound_note = "not computed: the design's config says \"open_loop_bound\": false";
    }
  }
  if (bounds) {
    ParallelOverCases(result.cases.size(), options.bound_threads,
                      [&result](std::size_t i) { AddOpenLoopBound(&result.cases[i]); });
  }
  result.J = weighted_j / total_weight;
  if (!std::isfinite(result.J)) result.J = std::numeric_limits<double>::infinity();
  for (const CaseConfig& v : config.validation_cases) {
    DesignCaseResult r;
    r.name = v.name;
    r.config = v;
    const auto loop = BuildClosedLoop<double>(v);
    r.metrics = ComputeMetrics(*loop, x, v.objective_terms);
    if (options.plant != nullptr) {
      r.plant = options.plant->evaluate(config.cases.size() + result.validation.size(), *loop, x);
    }
    result.validation_J += r.metrics.J / static_cast<double>(config.validation_cases.size());
    result.validation.push_back(std::move(r));
  }
  if (!std::isfinite(result.validation_J)) {
    result.validation_J = std::numeric_limits<double>::infinity();
  }
  double weighted = 0, weights = 0;
  bool all = bounds;
  for (const DesignCaseResult& r : result.cases) {
    all = all && r.open_loop_bound.has_value();
    if (r.open_loop_bound) weighted += r.weight * *r.open_loop_bound;
    weights += r.weight;
  }
  if (all) result.open_loop_bound = weighted / weights;
  return result;
}

}  // namespace kinetune::toolbox

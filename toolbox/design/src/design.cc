#include "kinetune/toolbox/design/design.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>

#include "kinetune/solvers/observers.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/case_builder.h"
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
  const std::vector<std::string> names = solvers::SolverNames();
  const auto has = [&](const char* n) {
    return std::find(names.begin(), names.end(), n) != names.end();
  };
  const std::string solver = has("ceres") ? "ceres" : has("ipopt") ? "ipopt" : "";
  const std::string& integrator = r->config.integrator;
  if (solver.empty()) {
    r->bound_note = "not computed: kinetune was built without Ceres and Ipopt";
    return;
  }
  OpenLoopBoundOptions o;
  o.solver = solver;
  o.starts = 1;
  o.parallel = false;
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

}  // namespace

TrackingProblem MakeDesignProblem(const DesignConfig& config) {
  std::vector<TrackingCase> cases;
  for (const WeightedCase& c : config.cases) {
    cases.push_back(MakeTrackingCase(c.config, c.weight));
  }
  try {
    return TrackingProblem(std::move(cases));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("design '") + config.name + "': " + e.what());
  }
}

DesignResult RunDesign(const DesignConfig& config, const DesignRunOptions& options) {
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
  double weighted_j = 0, total_weight = 0;  // Evaluate's sum and order: the same bits
  for (const TrackingCase& c : problem.cases()) {
    DesignCaseResult r;
    r.name = c.name;
    r.weight = c.weight;
    r.metrics = ComputeMetrics(*c.loop, x, c.terms);
    weighted_j += c.weight * r.metrics.J;
    total_weight += c.weight;
    r.series = Simulate(*c.loop, x);
    r.config = config.cases[result.cases.size()].config;
    if (options.open_loop_bound) AddOpenLoopBound(&r);
    result.cases.push_back(std::move(r));
  }
  result.J = weighted_j / total_weight;
  if (!std::isfinite(result.J)) result.J = std::numeric_limits<double>::infinity();
  for (const CaseConfig& v : config.validation_cases) {
    DesignCaseResult r;
    r.name = v.name;
    r.config = v;
    r.metrics = ComputeMetrics(*BuildClosedLoop<double>(v), x, v.objective_terms);
    result.validation_J += r.metrics.J / static_cast<double>(config.validation_cases.size());
    result.validation.push_back(std::move(r));
  }
  if (!std::isfinite(result.validation_J)) {
    result.validation_J = std::numeric_limits<double>::infinity();
  }
  double weighted = 0, weights = 0;
  bool all = options.open_loop_bound;
  for (const DesignCaseResult& r : result.cases) {
    all = all && r.open_loop_bound.has_value();
    if (r.open_loop_bound) weighted += r.weight * *r.open_loop_bound;
    weights += r.weight;
  }
  if (all) result.open_loop_bound = weighted / weights;
  return result;
}

}  // namespace kinetune::toolbox

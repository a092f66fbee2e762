#include "kinetune/toolbox/design.h"

#include <memory>

#include "kinetune/solvers/observers.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/case_builder.h"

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

}  // namespace

TrackingProblem MakeDesignProblem(const DesignConfig& config) {
  std::vector<TrackingCase> cases;
  for (const WeightedCase& c : config.cases) {
    cases.push_back({c.config.name, BuildClosedLoop<double>(c.config), c.weight});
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
  result.J = problem.Evaluate(x);
  for (const TrackingCase& c : problem.cases()) {
    DesignCaseResult r;
    r.name = c.name;
    r.weight = c.weight;
    r.metrics = ComputeMetrics(*c.loop, x);
    r.series = Simulate(*c.loop, x);
    result.cases.push_back(std::move(r));
  }
  for (std::size_t i = 0; i < result.cases.size(); ++i) {
    result.cases[i].config = config.cases[i].config;
  }
  return result;
}

}  // namespace kinetune::toolbox

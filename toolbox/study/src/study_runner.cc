#include "kinetune/toolbox/study/study_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

#include "kinetune/toolbox/design/design_output.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "kinetune/toolbox/io/version.h"
#include "kinetune/toolbox/problem/open_loop_bound.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/study/machine.h"

namespace kinetune::toolbox {

namespace {

std::string Clock(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return text;
}

nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

// As a design computes it (ReportBoundOptions).
double StudyOpenLoopBound(const CaseConfig& config) {
  const OpenLoopBoundOptions o = ReportBoundOptions();
  if (o.solver.empty()) return std::numeric_limits<double>::quiet_NaN();
  try {
    return ComputeOpenLoopBound(config, o).J;
  } catch (const std::exception&) {  // an integrator without derivatives (cvode), say
    return std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace

nlohmann::json OptionMapJson(const solvers::OptionMap& options) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, value] : options) {
    std::visit([&out, &key = key](const auto& v) { out[key] = v; }, value);
  }
  return out;
}

StudyGrid MakeStudyGrid(const StudyConfig& study, const std::vector<StudyRun>& runs) {
  StudyGrid g;
  for (const StudySolver& solver : study.solvers) {
    solvers::OptionMap options = solver.options;
    // The budget binds: the registry lifts the solver's default iteration caps for it.
    if (solver.budget > 0) options["max_evaluations"] = static_cast<double>(solver.budget);
    if (solver.time_limit_s > 0) options["time_limit_s"] = solver.time_limit_s;
    g.grid.variants.push_back({solver.label, solver.name, options, ""});
  }
  std::map<std::pair<int, std::string>, int> problem_of;  // (case, integrator) -> problem
  for (const StudyRun& run : runs) {
    auto [it, added] = problem_of.try_emplace({run.case_index, run.integrator},
                                              static_cast<int>(g.grid.problems.size()));
    if (added) {
      CaseConfig c = study.cases[run.case_index];
      c.integrator = run.integrator;
      const auto suite = study.suites.find(c.name);
      std::shared_ptr<const TrackingProblem> problem;
      try {
        if (suite == study.suites.end()) {
          problem = std::make_shared<const TrackingProblem>(c);
        } else {
          std::vector<TrackingCase> cases;
          const auto found = study.suite_perturbations.find(c.name);
          const SuitePerturbations perturbations =
              found == study.suite_perturbations.end() ? SuitePerturbations{} : found->second;
          for (std::size_t i = 0; i < suite->second.size(); ++i) {
            CaseConfig member = suite->second[i];
            member.integrator = run.integrator;
            for (TrackingCase& copy : MakePerturbedTrackingCases(member, 1.0, perturbations,
                                                                 static_cast<int>(i))) {
              cases.push_back(std::move(copy));
            }
          }
          problem = std::make_shared<const TrackingProblem>(
              std::move(cases), TrackingProblemOptions{}, SuiteLabel(c.name, suite->second.size()));
        }
      } catch (const std::invalid_argument& e) {
        throw ConfigError("study '" + study.name + "': case '" + c.name + "': " + e.what());
      }
      g.grid.problems.push_back({c.name + "/" + run.integrator, problem});
      g.tracking.push_back(std::move(problem));
      // A suite's bound would be one per case: left out (a design over the suite reports them).
      g.open_loop_bounds.push_back(suite == study.suites.end()
                                       ? StudyOpenLoopBound(c)
                                       : std::numeric_limits<double>::quiet_NaN());
    }
    g.runs.push_back({run.solver_index, it->second, run.seed});
  }
  return g;
}

nlohmann::json StudyRecord(const StudyConfig& study, const StudyRun& run, const GridRecord& record,
                           const TrackingProblem& problem, double open_loop_bound) {
  const StudySolver& solver = study.solvers[run.solver_index];
  nlohmann::json history = nlohmann::json::array();
  for (const auto& [evaluations, best_f] : record.history) {
    history.push_back({evaluations, Finite(best_f)});
  }
  // J is the objective at the best point evaluated again: equal to best_f (a check that the
  // solver reports the objective it was given); a failed run has none (null, ranked last).
  const bool ok = record.ok && !record.best_x.empty();
  const double J = ok ? problem.Evaluate(record.best_x) : std::numeric_limits<double>::quiet_NaN();
  nlohmann::json out = {{"key", run.key},
                        {"case", study.cases[run.case_index].name},
                        {"integrator", run.integrator},
                        {"label", solver.label},
                        {"solver", solver.name},
                        {"seed_index", run.seed_index},
                        {"seed", run.seed},
                        {"budget", solver.budget},
                        {"time_limit_s", solver.time_limit_s},
                        {"J", Finite(J)},
                        {"evaluations", record.evaluations},
                        {"iterations", record.iterations},
                        {"wall_time_s", record.wall_time_s},
                        {"termination", record.termination},
                        {"message", record.message},
                        {"history", history},
                        {"options", OptionMapJson(record.options)},
                        {"kinetune_version", kinetune::kVersion}};
  if (std::isfinite(open_loop_bound)) out["open_loop_bound"] = open_loop_bound;
  // A run under a time limit depends on the machine it ran on: say which.
  if (solver.time_limit_s > 0) out["machine"] = MachineDescription();
  if (ok && problem.cases().size() == 1) {
    out["metrics"] = MetricsJson(ComputeMetrics(*problem.cases().front().loop, record.best_x));
  }
  if (problem.cases().size() > 1) out["suite_cases"] = problem.cases().size();
  return out;
}

StudyRunCount RunStudy(const StudyConfig& study, StudyResultsFile& results,
                       const StudyRunOptions& options) {
  const std::vector<StudyRun> all = EnumerateRuns(study);
  std::vector<StudyRun> pending;
  for (const auto& run : all) {
    if (results.finished().count(run.key) == 0) pending.push_back(run);
  }
  StudyRunCount count;
  count.total = static_cast<int>(all.size());
  count.skipped = count.total - static_cast<int>(pending.size());
  const StudyGrid g = MakeStudyGrid(study, pending);

  std::mutex mutex;  // guards the fields below and the progress stream
  std::map<std::string, double> best_by_case;
  int done = 0;
  const auto start = std::chrono::steady_clock::now();
  auto report_progress = [&]() {
    if (options.progress == nullptr) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int finished = count.skipped + done;
    const double eta = done > 0 ? elapsed / done * (count.total - finished) : 0.0;
    std::string best;
    for (const auto& [name, j] : best_by_case) {
      char text[96];
      std::snprintf(text, sizeof text, "%s%s %.4g", best.empty() ? "" : ", ", name.c_str(), j);
      best += text;
    }
    *options.progress << "study " << study.name << ": " << finished << "/" << count.total
                      << " runs, elapsed " << Clock(elapsed) << ", eta "
                      << (done > 0 ? Clock(eta) : std::string("?")) << ", best J: " << best
                      << std::endl;
  };

  GridOptions grid_options;
  grid_options.threads = options.jobs;
  grid_options.stop = options.stop;
  grid_options.on_record = [&](std::size_t i, const GridRecord& record) {
    const StudyRun& run = pending[i];
    nlohmann::json line;
    try {
      const int problem = g.runs[i].problem;
      line = StudyRecord(study, run, record, *g.tracking[problem], g.open_loop_bounds[problem]);
      results.Append(line);
    } catch (const std::exception& e) {
      throw std::runtime_error("study " + study.name + ": run " + run.key + ": " + e.what());
    }
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    const std::string& name = study.cases[run.case_index].name;
    if (line["J"].is_number()) {
      const double J = line["J"].get<double>();
      auto it = best_by_case.find(name);
      if (it == best_by_case.end() || J < it->second) best_by_case[name] = J;
    }
    report_progress();
  };
  {
    std::lock_guard<std::mutex> lock(mutex);
    report_progress();
  }
  RunGrid(g.grid, g.runs, grid_options);
  count.done = done;
  count.interrupted = options.stop != nullptr && options.stop->load();
  return count;
}

}  // namespace kinetune::toolbox

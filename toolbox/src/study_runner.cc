#include "kinetune/toolbox/study_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <thread>

#include "kinetune/toolbox/design_output.h"
#include "kinetune/toolbox/version.h"

namespace kinetune::toolbox {

namespace {

std::string Clock(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return text;
}

nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

}  // namespace

nlohmann::json OptionMapJson(const solvers::OptionMap& options) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, value] : options) {
    std::visit([&out, &key = key](const auto& v) { out[key] = v; }, value);
  }
  return out;
}

DesignConfig RunDesignConfig(const StudyConfig& study, const StudyRun& run) {
  const StudySolver& solver = study.solvers[run.solver_index];
  DesignConfig design;
  design.name = run.key;
  CaseConfig c = study.cases[run.case_index];
  c.integrator = run.integrator;
  design.cases.push_back({c, 1.0});
  design.solver = solver.name;
  design.solver_options = solver.options;
  // Runs are the unit of parallelism; inside a run the population is evaluated serially.
  // (Results do not depend on this either way: it only avoids oversubscribing the cores.)
  if (design.solver_options.count("parallel") == 0) design.solver_options["parallel"] = false;
  design.seed = run.seed;
  design.max_evaluations = solver.budget;
  design.integrator = run.integrator;
  return design;
}

nlohmann::json RunRecord(const StudyConfig& study, const StudyRun& run,
                         const DesignResult& result) {
  const StudySolver& solver = study.solvers[run.solver_index];
  const solvers::Summary& s = result.summary;
  nlohmann::json history = nlohmann::json::array();
  for (const auto& h : s.history) history.push_back({h.evaluations, Finite(h.best_f)});
  nlohmann::json record = {
      {"key", run.key},
      {"case", study.cases[run.case_index].name},
      {"integrator", run.integrator},
      {"label", solver.label},
      {"solver", solver.name},
      {"seed_index", run.seed_index},
      {"seed", run.seed},
      {"budget", solver.budget},
      {"J", Finite(result.J)},
      {"evaluations", s.evaluations},
      {"iterations", s.iterations},
      {"wall_time_s", s.wall_time_s},
      {"termination", std::string(solvers::TerminationReasonName(s.termination))},
      {"message", s.message},
      {"history", history},
      {"options", OptionMapJson(result.solver_options)},
      {"kinetune_version", kinetune::kVersion}};
  if (!result.cases.empty()) record["metrics"] = MetricsJson(result.cases.front().metrics);
  return record;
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
  // Validate every run's design up front: a bad config fails before any work.
  for (const auto& run : pending) ValidateDesignSolver(RunDesignConfig(study, run), study.name);

  const int jobs = std::max(1, std::min<int>(options.jobs > 0 ? options.jobs
                                                              : static_cast<int>(std::max(
                                                                    1u, std::thread::hardware_concurrency())),
                                             static_cast<int>(std::max<std::size_t>(1, pending.size()))));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards the fields below and the progress stream
  std::map<std::string, double> best_by_case;
  std::string first_error;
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

  auto worker = [&]() {
    while (!failed) {
      if (options.stop != nullptr && options.stop->load()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= pending.size()) return;
      const StudyRun& run = pending[i];
      DesignRunOptions design_options;
      design_options.stop_flag = options.stop;
      try {
        const DesignResult result = RunDesign(RunDesignConfig(study, run), design_options);
        if (result.UserStopped()) return;  // in flight when stopped: not recorded
        results.Append(RunRecord(study, run, result));
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        const std::string& name = study.cases[run.case_index].name;
        if (std::isfinite(result.J)) {
          auto it = best_by_case.find(name);
          if (it == best_by_case.end() || result.J < it->second) best_by_case[name] = result.J;
        }
        report_progress();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        if (first_error.empty()) first_error = run.key + ": " + e.what();
        failed = true;
      }
    }
  };
  {
    std::lock_guard<std::mutex> lock(mutex);
    report_progress();
  }
  std::vector<std::thread> threads;
  for (int t = 0; t < jobs; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failed) throw std::runtime_error("study " + study.name + ": run " + first_error);
  count.done = done;
  count.interrupted = options.stop != nullptr && options.stop->load();
  return count;
}

}  // namespace kinetune::toolbox

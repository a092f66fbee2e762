#include "kinetune/toolbox/study/grid.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "kinetune/solvers/observers.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {

namespace {

void CheckRun(const Grid& grid, const GridRun& run) {
  if (run.variant < 0 || run.variant >= static_cast<int>(grid.variants.size()) || run.problem < 0 ||
      run.problem >= static_cast<int>(grid.problems.size()) ||
      !grid.problems[run.problem].problem) {
    throw std::invalid_argument("grid run (variant " + std::to_string(run.variant) + ", problem " +
                                std::to_string(run.problem) + ") is not a run of a grid of " +
                                std::to_string(grid.variants.size()) + " variants and " +
                                std::to_string(grid.problems.size()) + " problems");
  }
}

}  // namespace

NamedProblem CaseProblem(const CaseConfig& config) {
  return {config.name, std::make_shared<TrackingProblem>(config)};
}

std::vector<std::uint64_t> SeedRange(int count, std::uint64_t first) {
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < count; ++i) seeds.push_back(first + static_cast<std::uint64_t>(i));
  return seeds;
}

std::vector<GridRun> GridRuns(const Grid& grid, const std::vector<std::uint64_t>& seeds) {
  std::vector<GridRun> runs;
  for (int v = 0; v < static_cast<int>(grid.variants.size()); ++v) {
    for (int p = 0; p < static_cast<int>(grid.problems.size()); ++p) {
      for (std::uint64_t s : seeds) runs.push_back({v, p, s});
    }
  }
  return runs;
}

std::unique_ptr<solvers::Solver> MakeRunSolver(const SolverVariant& variant, std::uint64_t seed) {
  solvers::OptionMap map = variant.options;
  map["seed"] = static_cast<double>(seed);
  // Runs are the unit of parallelism; inside a run the population is evaluated serially.
  if (map.count("parallel") == 0) map["parallel"] = false;
  std::string error;
  std::unique_ptr<solvers::Solver> solver = solvers::MakeSolver(variant.solver, map, &error);
  if (!solver) throw ConfigError("variant '" + variant.label + "': " + error);
  return solver;
}

GridRecord RunOne(const Grid& grid, const GridRun& run, const std::atomic<bool>* stop) {
  CheckRun(grid, run);
  const std::unique_ptr<solvers::Solver> solver =
      MakeRunSolver(grid.variants[run.variant], run.seed);
  const solvers::Problem& problem = *grid.problems[run.problem].problem;
  solvers::UserStopObserver user_stop(stop);
  std::vector<solvers::Observer*> observers;
  if (stop != nullptr) observers.push_back(&user_stop);
  const solvers::Summary s = solver->Minimize(problem, solvers::Start::Sample(), observers);
  const solvers::Bounds bounds = problem.GetBounds();
  GridRecord r;
  static_cast<GridRun&>(r) = run;
  r.finished = s.termination != solvers::TerminationReason::kUserStop;
  r.ok = s.Ok();
  r.message = s.message;
  r.best_f = s.best_f;
  r.best_x = s.best_x;
  r.evaluations = s.evaluations;
  r.iterations = s.iterations;
  r.wall_time_s = s.wall_time_s;
  r.termination = std::string(solvers::TerminationReasonName(s.termination));
  r.counters = s.counters;
  for (const solvers::HistoryRecord& h : s.history) r.history.emplace_back(h.evaluations, h.best_f);
  for (const solvers::Summary& stage : s.stages) {
    r.stage_evaluations.push_back(stage.evaluations);
    r.stage_best_f.push_back(stage.best_f);
    r.stage_spread.push_back(PopulationSpread(stage.population, bounds));
  }
  r.options = solver->GetOptions();
  return r;
}

std::vector<GridRecord> RunGrid(const Grid& grid, const std::vector<GridRun>& runs,
                                const GridOptions& options) {
  for (const SolverVariant& v : grid.variants) MakeRunSolver(v, 1);  // a bad option fails now
  std::vector<GridRecord> records(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    CheckRun(grid, runs[i]);
    static_cast<GridRun&>(records[i]) = runs[i];
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards first_error and the progress stream
  std::exception_ptr first_error;
  std::atomic<std::size_t> finished{0};
  const auto start = std::chrono::steady_clock::now();
  auto stopping = [&] {
    return failed.load() || (options.stop != nullptr && options.stop->load());
  };
  auto worker = [&] {
    for (std::size_t i = next++; i < runs.size() && !stopping(); i = next++) {
      try {
        GridRecord& r = records[i];
        r = RunOne(grid, runs[i], options.stop);
        if (!r.finished) continue;
        if (options.on_record) options.on_record(i, r);
        if (options.progress == nullptr) continue;
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        char line[512];  // a longer label is cut short, nothing else
        std::snprintf(
            line, sizeof line,
            "[%4zu/%zu %6.0f s] %-28s %-18s seed %2llu  J = %-11.5g %7lld evals %6.2f s\n",
            finished.fetch_add(1) + 1, runs.size(), elapsed, grid.variants[r.variant].label.c_str(),
            grid.problems[r.problem].name.c_str(), static_cast<unsigned long long>(r.seed),
            r.best_f, static_cast<long long>(r.evaluations), r.wall_time_s);
        std::lock_guard<std::mutex> lock(mutex);
        *options.progress << line << std::flush;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
      }
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int wanted = options.threads > 0 ? options.threads : static_cast<int>(cores);
  const int threads = std::max(1, std::min<int>(wanted, static_cast<int>(runs.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
  return records;
}

std::vector<const GridRecord*> Cell(const std::vector<GridRecord>& records, int variant,
                                    int problem) {
  std::vector<const GridRecord*> cell;
  for (const GridRecord& r : records) {
    if (r.finished && r.variant == variant && r.problem == problem) cell.push_back(&r);
  }
  std::sort(cell.begin(), cell.end(),
            [](const GridRecord* a, const GridRecord* b) { return a->seed < b->seed; });
  return cell;
}

CellStats Summarize(const std::vector<const GridRecord*>& cell) {
  CellStats s;
  std::vector<double> f, evaluations, wall;
  for (const GridRecord* r : cell) {
    ++s.count;
    if (!r->ok) ++s.failures;
    f.push_back(r->best_f);
    evaluations.push_back(static_cast<double>(r->evaluations));
    wall.push_back(r->wall_time_s);
    s.total_wall_s += r->wall_time_s;
  }
  if (f.empty()) return s;
  static_cast<OrderStatistics&>(s) = Describe(f);
  s.median_evaluations = Median(evaluations);
  s.max_evaluations = *std::max_element(evaluations.begin(), evaluations.end());
  s.median_wall_s = Median(wall);
  return s;
}

double MedianBestAt(const std::vector<const GridRecord*>& cell, std::int64_t evaluations) {
  std::vector<double> values;
  for (const GridRecord* r : cell) {
    double v = std::numeric_limits<double>::infinity();
    for (const auto& [e, f] : r->history) {
      if (e > evaluations) break;
      v = f;
    }
    values.push_back(v);
  }
  return Median(values);
}

double PopulationSpread(const std::vector<std::vector<double>>& population,
                        const solvers::Bounds& bounds) {
  if (population.size() < 2) return 0.0;
  const std::size_t n = population.front().size();
  double sum = 0.0;
  for (std::size_t m = 0; m < n; ++m) {
    double mean = 0.0;
    for (const auto& x : population) mean += x[m];
    mean /= static_cast<double>(population.size());
    double var = 0.0;
    for (const auto& x : population) var += (x[m] - mean) * (x[m] - mean);
    const double width = bounds.upper[m] - bounds.lower[m];
    if (width > 0) sum += std::sqrt(var / static_cast<double>(population.size())) / width;
  }
  return sum / static_cast<double>(n);
}

}  // namespace kinetune::toolbox

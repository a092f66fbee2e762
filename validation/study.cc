#include "study.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "kinetune/solvers/registry.h"
#include "kinetune/solvers/solver.h"
#include "kinetune/toolbox/atomic_file.h"
#include "kinetune/toolbox/case_config.h"
#include "kinetune/toolbox/tracking_problem.h"
#include "kinetune/toolbox/version.h"

#ifndef KINETUNE_VALIDATION_RESULTS_DIR
#define KINETUNE_VALIDATION_RESULTS_DIR "validation/results"
#endif

namespace kinetune::validation {

NamedProblem PaperCase(const std::string& name) {
  return {name, std::make_shared<toolbox::TrackingProblem>(toolbox::PresetCase(name))};
}

std::vector<NamedProblem> PaperCases() {
  return {PaperCase("paper-circle"), PaperCase("paper-lemniscate")};
}

std::vector<std::uint64_t> Seeds(int count, std::uint64_t first) {
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < count; ++i) seeds.push_back(first + static_cast<std::uint64_t>(i));
  return seeds;
}

namespace {

std::unique_ptr<solvers::Solver> Build(const Variant& v, std::uint64_t seed) {
  solvers::OptionMap map = v.options;
  map["seed"] = static_cast<double>(seed);
  map["parallel"] = false;  // the grid is parallel over runs; each run is serial
  std::string error;
  std::unique_ptr<solvers::Solver> solver = solvers::MakeSolver(v.solver, map, &error);
  if (!solver) throw std::runtime_error("variant '" + v.label + "': " + error);
  return solver;
}

}  // namespace

std::vector<RunRecord> RunGrid(const std::vector<Variant>& variants,
                               const std::vector<NamedProblem>& problems,
                               const std::vector<std::uint64_t>& seeds,
                               const GridOptions& options) {
  struct Job {
    int variant, problem;
    std::uint64_t seed;
  };
  std::vector<Job> jobs;
  for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
    Build(variants[v], 1);  // fail early, before any run, on a bad option
    for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
      for (std::uint64_t s : seeds) jobs.push_back({v, p, s});
    }
  }
  std::vector<RunRecord> records(jobs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex print_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (std::size_t i = next++; i < jobs.size(); i = next++) {
      const Job& job = jobs[i];
      const auto solver = Build(variants[job.variant], job.seed);
      const solvers::Problem& problem = *problems[job.problem].problem;
      const solvers::Summary s = solver->Minimize(problem);
      const solvers::Bounds bounds = problem.GetBounds();
      RunRecord& r = records[i];
      r.variant = job.variant;
      r.problem = job.problem;
      r.seed = job.seed;
      r.best_f = s.best_f;
      r.best_x = s.best_x;
      r.evaluations = s.evaluations;
      r.iterations = s.iterations;
      r.wall_time_s = s.wall_time_s;
      r.termination = std::string(solvers::TerminationReasonName(s.termination));
      r.counters = s.counters;
      for (const solvers::Summary& stage : s.stages) {
        r.stage_evaluations.push_back(stage.evaluations);
        r.stage_best_f.push_back(stage.best_f);
        r.stage_spread.push_back(PopulationSpread(stage.population, bounds));
      }
      for (const solvers::HistoryRecord& h : s.history) r.history.emplace_back(h.evaluations, h.best_f);
      r.ok = s.Ok();
      r.message = s.message;
      const std::size_t d = ++done;
      if (options.progress) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard<std::mutex> lock(print_mutex);
        std::fprintf(stderr, "[%4zu/%zu %6.0f s] %-28s %-18s seed %2llu  J = %-11.5g %7lld evals %6.2f s\n",
                     d, jobs.size(), elapsed, variants[job.variant].label.c_str(),
                     problems[job.problem].name.c_str(), static_cast<unsigned long long>(job.seed),
                     r.best_f, static_cast<long long>(r.evaluations), r.wall_time_s);
      }
    }
  };
  const int n = std::max(1, std::min<int>(options.threads, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  return records;
}

std::vector<const RunRecord*> Cell(const std::vector<RunRecord>& records, int variant,
                                   int problem) {
  std::vector<const RunRecord*> cell;
  for (const RunRecord& r : records) {
    if (r.variant == variant && r.problem == problem) cell.push_back(&r);
  }
  std::sort(cell.begin(), cell.end(),
            [](const RunRecord* a, const RunRecord* b) { return a->seed < b->seed; });
  return cell;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(values.size() - 1, lo + 1);
  const double w = pos - static_cast<double>(lo);
  return w == 0.0 ? values[lo] : values[lo] * (1.0 - w) + values[hi] * w;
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

double MedianBestAt(const std::vector<const RunRecord*>& cell, std::int64_t evaluations) {
  std::vector<double> values;
  for (const RunRecord* r : cell) {
    double v = std::numeric_limits<double>::infinity();
    for (const auto& [e, f] : r->history) {
      if (e > evaluations) break;
      v = f;
    }
    values.push_back(v);
  }
  return Median(values);
}

double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }

Stats Summarize(const std::vector<const RunRecord*>& cell) {
  Stats s;
  std::vector<double> f, evals, wall;
  for (const RunRecord* r : cell) {
    ++s.count;
    if (!r->ok) ++s.failures;
    f.push_back(r->best_f);
    evals.push_back(static_cast<double>(r->evaluations));
    wall.push_back(r->wall_time_s);
    s.total_wall_s += r->wall_time_s;
  }
  if (f.empty()) return s;
  s.median = Median(f);
  s.q1 = Quantile(f, 0.25);
  s.q3 = Quantile(f, 0.75);
  s.best = *std::min_element(f.begin(), f.end());
  s.worst = *std::max_element(f.begin(), f.end());
  s.median_evaluations = Median(evals);
  s.max_evaluations = *std::max_element(evals.begin(), evals.end());
  s.median_wall_s = Median(wall);
  return s;
}

std::string Fmt(double v, int significant) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : (v < 0 ? "-inf" : "nan");
  if (v == 0.0) return "0";
  const double a = std::fabs(v);
  std::ostringstream os;
  if (a >= 1e-3 && a < 1e6) {
    const int digits_before = a >= 1.0 ? static_cast<int>(std::floor(std::log10(a))) + 1 : 0;
    int decimals = significant - digits_before;
    if (a < 1.0) decimals = significant - 1 - static_cast<int>(std::floor(std::log10(a)));
    os << std::fixed << std::setprecision(std::max(0, decimals)) << v;
  } else {
    os << std::scientific << std::setprecision(significant - 1) << v;
  }
  return os.str();
}

std::string Table::Markdown() const {
  std::ostringstream os;
  auto line = [&os](const std::vector<std::string>& cells) {
    os << "|";
    for (const std::string& c : cells) os << " " << c << " |";
    os << "\n";
  };
  line(header_);
  os << "|";
  for (std::size_t i = 0; i < header_.size(); ++i) os << (i == 0 ? " --- |" : " ---: |");
  os << "\n";
  for (const auto& row : rows_) line(row);
  return os.str();
}

namespace {
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

std::string RunsCsv(const std::vector<RunRecord>& records, const std::vector<Variant>& variants,
                    const std::vector<NamedProblem>& problems) {
  std::ostringstream os;
  os << "# kinetune " << kinetune::kVersion << "\n";
  os << "variant,solver,problem,seed,best_f,evaluations,iterations,wall_time_s,termination,"
        "stage_evaluations,stage_best_f,counters\n";
  for (const RunRecord& r : records) {
    std::ostringstream stages, stage_f, counters;
    for (std::size_t i = 0; i < r.stage_evaluations.size(); ++i) {
      stages << (i ? ";" : "") << r.stage_evaluations[i];
      stage_f << (i ? ";" : "") << std::setprecision(17) << r.stage_best_f[i];
    }
    bool first = true;
    for (const auto& [k, v] : r.counters) {
      counters << (first ? "" : ";") << k << "=" << v;
      first = false;
    }
    os << CsvField(variants[r.variant].label) << "," << variants[r.variant].solver << ","
       << problems[r.problem].name << "," << r.seed << "," << std::setprecision(17) << r.best_f
       << "," << r.evaluations << "," << r.iterations << "," << std::setprecision(4)
       << r.wall_time_s << "," << r.termination << "," << stages.str() << "," << stage_f.str()
       << "," << CsvField(counters.str()) << "\n";
  }
  return os.str();
}

std::string SettingsMarkdown(const std::vector<Variant>& variants) {
  std::ostringstream os;
  os << "## Solver settings\n\nEvery option of each variant's solver as built by "
        "`solvers::MakeSolver` (seed and parallel are set per run: seed = the run's seed, "
        "parallel = false).\n\n";
  for (const Variant& v : variants) {
    const auto solver = Build(v, 1);
    os << "<details><summary><b>" << v.label << "</b>: <code>" << v.solver;
    for (const auto& [k, val] : v.options) os << " " << k << "=" << solvers::FormatOptionValue(val);
    os << "</code></summary>\n\n```\n";
    for (const auto& [k, val] : solver->GetOptions()) {
      if (k == "seed" || k == "parallel") continue;
      os << k << " = " << solvers::FormatOptionValue(val) << "\n";
    }
    os << "```\n</details>\n\n";
  }
  return os.str();
}

std::string HeaderMarkdown(const std::string& title, std::span<char*> argv,
                           const std::vector<std::uint64_t>& seeds, int threads) {
  std::ostringstream os;
  os << "# " << title << "\n\n";
  os << "- kinetune version: " << kinetune::kVersion << "\n";
  os << "- command: `";
  for (std::size_t i = 0; i < argv.size(); ++i) {
    std::string a = argv[i];
    if (i == 0) a = std::filesystem::path(a).filename().string();
    os << (i ? " " : "") << a;
  }
  os << "`\n";
  os << "- seeds: " << seeds.size() << " (";
  if (!seeds.empty()) os << seeds.front() << ".." << seeds.back();
  os << "), the same seeds for every variant; each run is serial (parallel = false), runs in "
        "parallel on "
     << threads << " worker threads (results do not depend on the thread count)\n";
  os << "- wall times are of this machine, shared with other jobs: indicative only\n\n";
  return os.str();
}

void WriteResult(const std::string& directory, const std::string& name,
                 const std::string& content) {
  std::filesystem::create_directories(directory);
  const std::string path = (std::filesystem::path(directory) / name).string();
  toolbox::WriteFileAtomically(path, content);
  std::fprintf(stderr, "wrote %s\n", path.c_str());
}

void ParseAssignment(const std::string& assignment, solvers::OptionMap* map) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument("option '" + assignment + "': expected key=value");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  if (value == "true" || value == "false") {
    (*map)[key] = value == "true";
    return;
  }
  char* end = nullptr;
  const double d = std::strtod(value.c_str(), &end);
  if (!value.empty() && end == value.c_str() + value.size()) {
    (*map)[key] = d;
    return;
  }
  (*map)[key] = value;
}

std::string DefaultResultsDir() { return KINETUNE_VALIDATION_RESULTS_DIR; }

}  // namespace kinetune::validation

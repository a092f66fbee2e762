#include "kinetune/toolbox/study/grid_output.h"

#include <filesystem>
#include <iomanip>
#include <sstream>

#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/io/version.h"

namespace kinetune::toolbox {

namespace {

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string RunsCsv(const Grid& grid, const std::vector<GridRecord>& records, bool header) {
  std::ostringstream os;
  if (header) {
    os << "# kinetune " << kinetune::kVersion << "\n";
    os << "variant,solver,problem,seed,best_f,evaluations,iterations,wall_time_s,termination,"
          "stage_evaluations,stage_best_f,counters\n";
  }
  for (const GridRecord& r : records) {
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
    const SolverVariant& variant = grid.variants[r.variant];
    os << CsvField(variant.label) << "," << variant.solver << "," << grid.problems[r.problem].name
       << "," << r.seed << "," << std::setprecision(17) << r.best_f << "," << r.evaluations << ","
       << r.iterations << "," << std::setprecision(4) << r.wall_time_s << "," << r.termination
       << "," << stages.str() << "," << stage_f.str() << "," << CsvField(counters.str()) << "\n";
  }
  return os.str();
}

std::string SettingsMarkdown(const std::vector<SolverVariant>& variants) {
  std::ostringstream os;
  os << "## Solver settings\n\nEvery option of each variant's solver as built by "
        "`solvers::MakeSolver` (seed and parallel are set per run: seed = the run's seed, "
        "parallel = false).\n\n";
  for (const SolverVariant& v : variants) {
    const auto solver = MakeRunSolver(v, 1);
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

std::string HeaderMarkdown(const std::string& title, std::span<char* const> argv,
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

ResultsFolder::ResultsFolder(std::string folder, std::ostream* log)
    : folder_(std::move(folder)), log_(log) {
  PrepareOutputFolder(folder_, "results folder");
}

std::string ResultsFolder::Path(const std::string& name) const {
  return (std::filesystem::path(folder_) / name).string();
}

std::string ResultsFolder::Write(const std::string& name, const std::string& content) const {
  const std::string path = Path(name);
  WriteFileAtomically(path, content);
  if (log_ != nullptr) *log_ << "wrote " << path << std::endl;
  return path;
}

}  // namespace kinetune::toolbox

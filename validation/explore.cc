// explore: any solver configurations on the paper cases (or benchmarks) over many seeds, one
// summary table. The tool behind the tuning log in validation/TUNING.md: every number there
// is the output of a command of this program.
//
//   explore --problems circle,lemniscate --seeds 15 --set preset=kinetune
//           --set max_evaluations=44000 --variant "base" --variant "g3 cfa.gamma=3"
//
// A variant is "LABEL key=value ..." (a key solver=NAME picks the solver, default cfa_abc);
// --set assignments apply to every variant first.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <sstream>

#include "baselines.h"
#include "kinetune/solvers/benchmarks.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"
#include "program.h"

namespace kt = kinetune::toolbox;
namespace kv = kinetune::validation;

namespace {

kt::NamedProblem ProblemByName(const std::string& name) {
  if (name == "circle") return kt::CaseProblem(kt::PresetCase("paper-circle"));
  if (name == "lemniscate") return kt::CaseProblem(kt::PresetCase("paper-lemniscate"));
  // benchmark-dimension, e.g. rastrigin-30
  const std::size_t dash = name.rfind('-');
  std::string error;
  if (dash != std::string::npos) {
    const int n = std::stoi(name.substr(dash + 1));
    auto b = kinetune::solvers::MakeBenchmark(name.substr(0, dash), n, &error);
    if (b) return {name, std::shared_ptr<const kinetune::solvers::Problem>(std::move(b))};
  }
  throw std::invalid_argument("problem '" + name +
                              "': expected circle, lemniscate or BENCHMARK-N (" + error + ")");
}

std::vector<double> BestValues(const std::vector<kt::GridRecord>& records, int variant,
                               int problem) {
  std::vector<double> f;
  for (const kt::GridRecord* r : kt::Cell(records, variant, problem)) f.push_back(r->best_f);
  return f;
}

// Two-sided rank-sum p of the variant's best J against the first variant's, same problem.
std::string RankSumP(const std::vector<kt::GridRecord>& records, int variant, int problem) {
  const auto a = BestValues(records, variant, problem);
  const auto b = BestValues(records, 0, problem);
  if (a.empty() || b.empty()) return "-";
  return kv::Fmt(kt::RankSumTest(a, b).p_value, 2);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run solver variants on the paper cases over many seeds"};
  std::string problems_arg = "circle,lemniscate";
  int num_seeds = 15;
  int first_seed = 1;
  int threads = 2;
  std::vector<std::string> sets, variant_args;
  std::string out;
  bool quiet = false;
  std::string trace_arg;
  double fail_above = 0;
  bool stage_stats = false;
  app.add_option("--problems", problems_arg, "comma list: circle, lemniscate, sphere-30, ...");
  app.add_option("--seeds", num_seeds, "number of seeds");
  app.add_option("--first-seed", first_seed, "first seed");
  app.add_option("--threads", threads, "worker threads");
  app.add_option("--set", sets, "key=value for every variant");
  app.add_option("--variant", variant_args, "\"LABEL key=value ...\"");
  app.add_option("--out", out, "also write the table (Markdown) to this file");
  app.add_flag("--quiet", quiet, "no per-run progress");
  app.add_option("--fail-above", fail_above, "also count the runs with J above this value");
  app.add_flag("--stage-stats", stage_stats,
               "per stage of a composite: median best J and final population spread");
  app.add_option("--trace", trace_arg,
                 "comma list of evaluation counts: median best-so-far at each");
  CLI11_PARSE(app, argc, argv);

  try {
    kv::RegisterBaselines();
    kt::Grid grid;
    auto& [variants, problems] = grid;
    std::stringstream ps(problems_arg);
    for (std::string p; std::getline(ps, p, ',');) problems.push_back(ProblemByName(p));
    if (variant_args.empty()) variant_args.push_back("base");
    for (const std::string& arg : variant_args) {
      std::stringstream vs(arg);
      kt::SolverVariant v;
      vs >> v.label;
      v.solver = "cfa_abc";
      for (const std::string& s : sets) kv::ParseAssignment(s, &v.options);
      for (std::string a; vs >> a;) kv::ParseAssignment(a, &v.options);
      if (auto it = v.options.find("solver"); it != v.options.end()) {
        v.solver = std::get<std::string>(it->second);
        v.options.erase(it);
      }
      variants.push_back(std::move(v));
    }
    const auto seeds = kt::SeedRange(num_seeds, static_cast<std::uint64_t>(first_seed));
    const auto records =
        kt::RunGrid(grid, kt::GridRuns(grid, seeds),
                    {.threads = threads, .progress = quiet ? nullptr : &std::cerr});
    std::vector<std::string> header{"variant"};
    for (const auto& p : problems) {
      header.push_back(p.name + " median");
      header.push_back("q1..q3");
      header.push_back("best..worst");
      if (fail_above > 0) header.push_back("runs > " + kv::Fmt(fail_above));
      // Whether a variant differs from the first one by more than the seed-to-seed spread.
      if (variants.size() > 1) header.push_back("p vs " + variants.front().label);
    }
    header.push_back("evals");
    kv::Table table(header);
    for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
      std::vector<std::string> row{variants[v].label};
      double evals = 0;
      for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
        const kt::CellStats s = kt::Summarize(kt::Cell(records, v, p));
        row.push_back(kv::Fmt(s.median, 4));
        row.push_back(kv::Fmt(s.q1) + ".." + kv::Fmt(s.q3));
        row.push_back(kv::Fmt(s.min) + ".." + kv::Fmt(s.max));
        if (fail_above > 0) {
          int above = 0;
          for (const kt::GridRecord* r : kt::Cell(records, v, p)) above += r->best_f > fail_above;
          row.push_back(std::to_string(above) + " / " + std::to_string(s.count));
        }
        if (variants.size() > 1) row.push_back(v == 0 ? "" : RankSumP(records, v, p));
        evals = std::max(evals, s.median_evaluations);
      }
      row.push_back(kv::Fmt(evals, 5));
      table.AddRow(row);
    }
    std::ostringstream os;
    if (!trace_arg.empty()) {
      std::vector<std::int64_t> at;
      std::stringstream ts(trace_arg);
      for (std::string t; std::getline(ts, t, ',');) at.push_back(std::stoll(t));
      std::vector<std::string> th{"variant", "problem"};
      for (std::int64_t e : at) th.push_back(std::to_string(e));
      kv::Table trace(th);
      for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
        for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
          std::vector<std::string> row{variants[v].label, problems[p].name};
          for (std::int64_t e : at)
            row.push_back(kv::Fmt(kt::MedianBestAt(kt::Cell(records, v, p), e)));
          trace.AddRow(row);
        }
      }
      os << "Median best-so-far against evaluations:\n\n" << trace.Markdown() << "\n";
    }
    if (stage_stats) {
      kv::Table st({"variant", "problem", "stage", "median evaluations", "median best J",
                    "median population spread (fraction of the box)"});
      for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
        for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
          const auto cell = kt::Cell(records, v, p);
          const std::size_t stages = cell.empty() ? 0 : cell.front()->stage_best_f.size();
          for (std::size_t i = 0; i < stages; ++i) {
            std::vector<double> e, f, spread;
            for (const kt::GridRecord* r : cell) {
              e.push_back(static_cast<double>(r->stage_evaluations[i]));
              f.push_back(r->stage_best_f[i]);
              spread.push_back(r->stage_spread[i]);
            }
            st.AddRow({variants[v].label, problems[p].name, std::to_string(i + 1),
                       kv::Fmt(kt::Median(e), 5), kv::Fmt(kt::Median(f), 4),
                       kv::Fmt(kt::Median(spread), 3)});
          }
        }
      }
      os << "Stages:\n\n" << st.Markdown() << "\n";
    }
    os << "`";
    for (int i = 0; i < argc; ++i) os << (i ? " " : "") << argv[i];
    os << "`\n\n" << table.Markdown();
    std::cout << os.str() << std::flush;
    if (!out.empty()) {
      kt::WriteFileAtomically(out, os.str() + "\n" + kt::RunsCsv(grid, records));
      std::cerr << "wrote " << out << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "explore: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

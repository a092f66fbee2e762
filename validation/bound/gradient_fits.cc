// Gradient-based fits of the paper's 189 weights, from a few seeds, beside CFA-ABC at
// the paper's budget and the open-loop lower bound: J, gap to the bound, evaluations, wall time.
//
//   build/validation/bound/gradient_fits [--case NAME]... [--seeds 3] [--starts 8]
//       [--start-scale 0.1] [--max-iterations 300] [--bound-starts 8] [--threads 2]
//       [--out validation/results]
// Writes gradient-fits.md and gradient-fits.csv (one row per run). The runs are a grid of the
// toolbox's study engine (each serial inside, seeded; the records do not depend on --threads).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/open_loop_bound.h"
#include "kinetune/toolbox/study/grid.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "program.h"

namespace kt = kinetune::toolbox;
using kinetune::validation::Format;

namespace {

// "converged 1, stalled 0": the local runs' own ends, summed over stages (a multi-start or a
// composite reports its own termination, not each local run's).
std::string LocalEnds(const std::map<std::string, std::int64_t>& counters) {
  std::int64_t converged = 0;
  std::int64_t stalled = 0;
  auto ends_with = [](const std::string& a, const std::string& b) {
    return a.size() >= b.size() && a.compare(a.size() - b.size(), b.size(), b) == 0;
  };
  bool local = false;
  for (const auto& [key, count] : counters) {
    if (ends_with(key, "converged")) converged += count, local = true;
    if (ends_with(key, "stalled")) stalled += count, local = true;
  }
  if (!local) return "-";
  return "converged " + std::to_string(converged) + ", stalled " + std::to_string(stalled);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Ceres and Ipopt fits of the paper's network, against CFA-ABC and the bound"};
  std::vector<std::string> cases = {"paper-circle", "paper-lemniscate"};
  int seeds = 3;
  int starts = 8;
  double start_scale = 0.1;
  int max_iterations = 300;
  int bound_starts = 8;
  std::string out_dir = kinetune::validation::DefaultResultsDir();
  int threads = 2;
  app.add_option("--case", cases, "preset name or case JSON (repeatable)");
  app.add_option("--seeds", seeds, "seeds per single-start solver")->capture_default_str();
  app.add_option("--starts", starts, "starts of the multi-start runs")->capture_default_str();
  app.add_option("--start-scale", start_scale, "sampled weights in [-scale, scale]")
      ->capture_default_str();
  app.add_option("--max-iterations", max_iterations, "per local run")->capture_default_str();
  app.add_option("--bound-starts", bound_starts, "starts of the open-loop bound")
      ->capture_default_str();
  app.add_option("--threads", threads, "runs in parallel (each is single-threaded)")
      ->capture_default_str();
  app.add_option("--out", out_dir, "folder for the table and the CSV")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const kt::ResultsFolder folder(out_dir, &std::cerr);
    const double iters = max_iterations;
    kt::Grid grid;
    grid.variants = {
        {"cfa_abc (paper preset)", "cfa_abc", {}, ""},
        {"ceres (LM; dense QR)", "ceres",
         {{"start_scale", start_scale}, {"max_iterations", iters}}, ""},
        {"ipopt (L-BFGS)", "ipopt", {{"start_scale", start_scale}, {"max_iterations", 3 * iters}},
         ""},
        {"cfa_abc_then_ceres", "cfa_abc_then_ceres", {{"ceres.max_iterations", iters}}, ""},
        {"ceres multi-start " + std::to_string(starts), "ceres",
         {{"start_scale", start_scale},
          {"max_iterations", iters},
          {"starts", static_cast<double>(starts)}},
         ""}};
    // Per case: the four single-start solvers, seed by seed, then the multi-start (seed 1).
    std::vector<double> bounds;
    std::vector<kt::GridRun> runs;
    for (const std::string& name : cases) {
      const kt::CaseConfig config = kt::LoadCaseConfig(name);
      kt::OpenLoopBoundOptions bo;
      bo.starts = bound_starts;
      bounds.push_back(kt::ComputeOpenLoopBound(config, bo).J);
      std::cout << config.name << ": open-loop bound " << Format(bounds.back()) << "\n";
      const int p = static_cast<int>(grid.problems.size());
      grid.problems.push_back(kt::CaseProblem(config));
      for (int s = 1; s <= seeds; ++s) {
        for (int v = 0; v < 4; ++v) runs.push_back({v, p, static_cast<std::uint64_t>(s)});
      }
      runs.push_back({4, p, 1});
    }
    const std::vector<kt::GridRecord> records = kt::RunGrid(grid, runs, {.threads = threads});
    std::ostringstream table, csv;

    table << "# Gradient-based fits of the paper's network\n\nEuler preset cases, 189 weights in "
             "[-1, 1]. Local runs start from weights uniform in [-"
          << start_scale << ", " << start_scale << "] (seeded), at most " << max_iterations
          << " Ceres iterations (3x for Ipopt); cfa_abc at the paper's budget (100 CFA + 100 ABC "
             "iterations); cfa_abc_then_ceres = that, then Ceres from its best. The bound is the "
             "open-loop lower bound (`bound`, "
          << bound_starts << " starts). Single-threaded runs.\n\nCommand: `";
    for (int i = 0; i < argc; ++i) table << (i ? " " : "") << argv[i];
    table << "`\n\n| case | solver | seed | J | J / bound | evaluations | wall time (s) | "
             "termination | local runs |\n|---|---|---|---|---|---|---|---|---|\n";
    csv << "case,solver,seed,J,bound,evaluations,wall_time_s,termination,message\n";
    for (int p = 0; p < static_cast<int>(grid.problems.size()); ++p) {
      const std::string& name = grid.problems[p].name;
      const double bound = bounds[p];
      table << "| " << name << " | open-loop bound | - | " << Format(bound)
            << " | 1 | - | - | - | - |\n";
      for (const kt::GridRecord& r : records) {
        if (r.problem != p) continue;
        const std::string& label = grid.variants[r.variant].label;
        table << "| " << name << " | " << label << " | " << r.seed << " | " << Format(r.best_f)
              << " | " << Format(r.best_f / bound, "%.3f") << " | " << r.evaluations << " | "
              << Format(r.wall_time_s, "%.2f") << " | " << r.termination << " | "
              << LocalEnds(r.counters) << " |\n";
        std::string message = r.message;
        std::replace(message.begin(), message.end(), ',', ';');
        csv << name << "," << label << "," << r.seed << "," << Format(r.best_f, "%.17g") << ","
            << Format(bound, "%.17g") << "," << r.evaluations << "," << r.wall_time_s << ","
            << r.termination << "," << message << "\n";
        std::cout << "  " << label << " seed " << r.seed << ": J " << Format(r.best_f) << " ("
                  << Format(r.best_f / bound, "%.3f") << " x bound), " << r.evaluations
                  << " evaluations, " << Format(r.wall_time_s, "%.2f") << " s\n";
      }
    }
    folder.Write("gradient-fits.md", table.str());
    folder.Write("gradient-fits.csv", csv.str());
  } catch (const std::exception& e) {
    std::cerr << "gradient_fits: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

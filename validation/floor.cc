// floor: how low J can go. Derivative-free designs are refined to convergence by spectral
// projected gradient descent (SPG: Barzilai-Borwein step, projection on the box, Armijo
// backtracking; Birgin, Martinez & Raydan, SIAM J. Optim. 10, 2000) with the exact gradient
// of the rollout (TrackingProblem::EvaluateWithGradient, the reverse pass of
// toolbox/tracking_gradient.h). Started from (a) the kinetune CFA-ABC designs at 44,000
// evaluations and (b) random starts (PSO at 3,000 evaluations, then SPG), it measures the local
// floor of the basin each design sits in: how far a design is from it, and whether the
// circle's quoted 0.0018 is reachable at all. This is an analysis, not a competitor: the
// gradient is not available to the derivative-free solvers.
//
//   build/validation/floor [--seeds 15] [--random-starts 8] [--iterations 20000]
//
// Writes floor.md and floor.csv.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>

#include "baselines.h"
#include "kinetune/toolbox/io/version.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"
#include "program.h"

namespace kt = kinetune::toolbox;
namespace kv = kinetune::validation;

namespace {

struct SpgResult {
  double start_f = 0, final_f = 0;
  int iterations = 0;
  std::int64_t gradient_evaluations = 0;
  int at_bound = 0;
};

// Monotone SPG on the box. Deterministic (no random draws).
SpgResult Spg(const kinetune::solvers::Problem& p, std::vector<double> x, int iterations) {
  const int n = p.Dimension();
  const kinetune::solvers::Bounds b = p.GetBounds();
  std::vector<double> g(n), xn(n), gn(n), d(n);
  SpgResult r;
  double f = p.EvaluateWithGradient(x, g);
  ++r.gradient_evaluations;
  r.start_f = f;
  double lambda = 1e-2;
  for (int it = 0; it < iterations; ++it) {
    double gd = 0;
    for (int i = 0; i < n; ++i) {
      d[i] = std::clamp(x[i] - lambda * g[i], b.lower[i], b.upper[i]) - x[i];
      gd += g[i] * d[i];
    }
    if (!(gd < 0)) break;  // projected gradient zero: a stationary point of the box problem
    double t = 1.0, fn = f;
    for (;;) {
      for (int i = 0; i < n; ++i) xn[i] = x[i] + t * d[i];
      fn = p.EvaluateWithGradient(xn, gn);
      ++r.gradient_evaluations;
      if (fn <= f + 1e-4 * t * gd || t < 1e-12) break;
      t *= 0.5;
    }
    if (!(fn <= f)) break;
    double ss = 0, sy = 0;
    for (int i = 0; i < n; ++i) {
      const double si = xn[i] - x[i], yi = gn[i] - g[i];
      ss += si * si;
      sy += si * yi;
    }
    x.swap(xn);
    g.swap(gn);
    f = fn;
    lambda = sy > 0 ? std::clamp(ss / sy, 1e-10, 1e10) : 1e-2;
    r.iterations = it + 1;
  }
  r.final_f = f;
  for (int i = 0; i < n; ++i) {
    r.at_bound += (x[i] <= b.lower[i] || x[i] >= b.upper[i]) ? 1 : 0;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The floor of J: exact-gradient SPG from the designs and from random starts"};
  int num_seeds = 15;
  int random_starts = 8;
  int iterations = 20000;
  int threads = 2;
  std::string out_dir = kv::DefaultResultsDir();
  app.add_option("--seeds", num_seeds, "kinetune designs (seeds 1..N) to refine");
  app.add_option("--random-starts", random_starts, "PSO (3,000 evaluations) starts, seeds 1..M");
  app.add_option("--iterations", iterations, "SPG iterations per start");
  app.add_option("--threads", threads, "worker threads");
  app.add_option("--out-dir", out_dir, "where floor.md and floor.csv are written");
  CLI11_PARSE(app, argc, argv);

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder out(out_dir, &std::cerr);
    kv::RegisterBaselines();
    kt::Grid grid;
    auto& [variants, problems] = grid;
    problems = kv::PaperCases();
    for (const kt::NamedProblem& p : problems) {
      if (!p.problem->HasGradient()) {
        throw std::runtime_error("problem '" + p.name + "' has no exact gradient");
      }
    }
    variants = {
        {"kinetune 44k", "cfa_abc",
         {{"preset", std::string("kinetune")}, {"max_evaluations", 44000.0}},
         "the designs of equal_evaluations"},
        {"PSO 3k", "pso", {{"max_evaluations", 3000.0}}, "random starts, roughly pre-shaped"},
    };
    // The designs on seeds 1..N, then the random starts on seeds 1..M.
    std::vector<kt::GridRun> runs;
    for (const kt::GridRun& r : kt::GridRuns(grid, kt::SeedRange(num_seeds))) {
      if (r.variant == 0) runs.push_back(r);
    }
    for (const kt::GridRun& r : kt::GridRuns(grid, kt::SeedRange(random_starts))) {
      if (r.variant == 1) runs.push_back(r);
    }
    // Each start is refined as soon as its run finishes, on the grid's thread that ran it.
    std::vector<SpgResult> spg(runs.size());
    std::mutex print;
    kt::GridOptions options{.threads = threads, .progress = &std::cerr};
    options.on_record = [&](std::size_t i, const kt::GridRecord& r) {
      spg[i] = Spg(*problems[r.problem].problem, r.best_x, iterations);
      std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "[%3zu/%zu] %-13s %-17s seed %2llu  J %.6g -> %.6g (%d it.)\n", i + 1,
                   runs.size(), variants[r.variant].label.c_str(), problems[r.problem].name.c_str(),
                   static_cast<unsigned long long>(r.seed), spg[i].start_f, spg[i].final_f,
                   spg[i].iterations);
    };
    const std::vector<kt::GridRecord> records = kt::RunGrid(grid, runs, options);
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream md, csv;
    md << kt::HeaderMarkdown(
        "The floor of J: designs refined to convergence with the exact gradient",
        std::span<char*>(argv, argc), kt::SeedRange(num_seeds), threads);
    md << "Each start is refined by SPG (projected on the box [-1, 1]^189, Armijo backtracking, "
          "Barzilai-Borwein steps) for at most "
       << iterations
       << " iterations with the exact gradient. The refined value is the floor of the basin the "
          "start lies in (a local minimum of the box-constrained problem, or close to it).\n\n";
    kv::Table t({"starts", "case", "count", "start J median", "refined J median",
                 "refined J best..worst", "gap median (start - refined)",
                 "weights at the box, median"});
    csv << "# kinetune " << kinetune::kVersion << "\nstarts,problem,seed,start_f,refined_f,"
           "spg_iterations,gradient_evaluations,at_bound\n";
    for (int v = 0; v < 2; ++v) {
      for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
        std::vector<double> start, fin, gap, bound;
        for (std::size_t i = 0; i < records.size(); ++i) {
          if (records[i].variant != v || records[i].problem != p) continue;
          start.push_back(spg[i].start_f);
          fin.push_back(spg[i].final_f);
          gap.push_back(spg[i].start_f - spg[i].final_f);
          bound.push_back(spg[i].at_bound);
          csv << variants[v].label << "," << problems[p].name << "," << records[i].seed << ","
              << std::setprecision(17) << spg[i].start_f << "," << spg[i].final_f << ","
              << spg[i].iterations << "," << spg[i].gradient_evaluations << "," << spg[i].at_bound
              << "\n";
        }
        if (start.empty()) continue;
        t.AddRow({variants[v].label, problems[p].name, std::to_string(start.size()),
                  kv::Fmt(kt::Median(start), 4), kv::Fmt(kt::Median(fin), 4),
                  kv::Fmt(*std::min_element(fin.begin(), fin.end()), 4) + ".." +
                      kv::Fmt(*std::max_element(fin.begin(), fin.end()), 4),
                  kv::Fmt(kt::Median(gap), 3), kv::Fmt(kt::Median(bound), 3)});
      }
    }
    md << t.Markdown() << "\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s on " << threads
       << " worker threads.\n\n";
    md << kt::SettingsMarkdown(variants);
    out.Write("floor.md", md.str());
    out.Write("floor.csv", csv.str());
    std::cout << t.Markdown();
  } catch (const std::exception& e) {
    std::cerr << "floor: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

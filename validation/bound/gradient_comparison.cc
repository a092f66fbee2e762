// gradient_comparison: the comparison of gradient-based fits of the paper's network
// with CFA-ABC, both cases, 15 seeds each: CFA-ABC at the paper's budget (both presets), Ceres,
// Ipopt, CFA-ABC then Ceres, and a multi-start Ceres whose wall time matches CFA-ABC's; the
// network that also receives the reference's feedforward speeds (v_ref, w_ref) as a row of its
// own; each row's gap to the open-loop lower bound. Plus a plot of best J against wall time.
//
//   build/validation/bound/gradient_comparison [--seeds 15] [--threads 2] [--out-dir DIR]
//   build/validation/bound/gradient_comparison --sweep [--seeds 5]     (the settings study)
//
// Writes gradient-comparison.md / .csv / -history.csv / .gp / .png, or with --sweep
// gradient-settings.md / .csv. Every number comes from the runs of the command; the records
// depend only on the seeds (each run is serial; wall times aside).

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/problem/open_loop_bound.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"
#include "program.h"

namespace kv = kinetune::validation;
namespace kt = kinetune::toolbox;

namespace {

// The paper case with the network that also sees v_ref and w_ref (10 inputs, 223 weights).
kt::NamedProblem FeedforwardCase(const std::string& preset) {
  kt::CaseConfig config = kt::PresetCase(preset);
  auto& mlp = config.controller.Get<kinetune::toolbox::MlpKind>();
  mlp.inputs.push_back(kinetune::models::MlpInput::kReferenceSpeed);
  mlp.inputs.push_back(kinetune::models::MlpInput::kReferenceTurnRate);
  config.name = preset + "+ff";
  return kt::CaseProblem(config);
}

// Gradient (Ipopt) and Jacobian (Ceres) evaluations of a run: the framework's counters of the
// run itself or of its stages ("ceres.jacobian_evaluations" of a composite). Ceres' own count
// of a single run carries the same name, so the stage prefixes are taken only for composites.
std::int64_t DerivativeEvaluations(const kt::GridRecord& r, bool composite) {
  std::int64_t n = 0;
  for (const auto& [key, count] : r.counters) {
    // A multi-start's runs are its "stage." counters.
    if (key == "gradient_evaluations" || key == "jacobian_evaluations" ||
        key == "stage.gradient_evaluations" || key == "stage.jacobian_evaluations") {
      n += composite ? 0 : count;
    }
    if (composite && (key == "ceres.jacobian_evaluations" || key == "ipopt.gradient_evaluations" ||
                      key == "ceres.gradient_evaluations")) {
      n += count;
    }
  }
  return n;
}

// "converged 12, max_iterations 3".
std::string Terminations(const std::vector<const kt::GridRecord*>& cell) {
  std::map<std::string, int> counts;
  for (const kt::GridRecord* r : cell) ++counts[r->termination];
  std::string out;
  for (const auto& [name, n] : counts)
    out += (out.empty() ? "" : ", ") + name + " " + std::to_string(n);
  return out;
}

std::string Percent(double ratio) {
  char b[32];
  std::snprintf(b, sizeof(b), "%+.1f%%", 100.0 * (ratio - 1.0));
  return b;
}

struct Row {
  std::string problem;
  int problem_index = 0;
  int variant = 0;
  const std::vector<kt::GridRecord>* records = nullptr;
  const std::vector<kt::SolverVariant>* variants = nullptr;
};

struct CellStats {
  kt::CellStats stats;
  double median_derivatives = 0;
};

CellStats StatsOf(const std::vector<kt::GridRecord>& records,
                  const std::vector<kt::SolverVariant>& variants, int v, int p) {
  CellStats c;
  const auto cell = kt::Cell(records, v, p);
  c.stats = kt::Summarize(cell);
  const bool composite = variants[v].solver.find("_then_") != std::string::npos;
  std::vector<double> d;
  for (const kt::GridRecord* r : cell)
    d.push_back(static_cast<double>(DerivativeEvaluations(*r, composite)));
  c.median_derivatives = kt::Median(d);
  return c;
}

void AddRows(kv::Table* table, const std::string& case_name, double bound,
             const std::vector<kt::GridRecord>& records,
             const std::vector<kt::SolverVariant>& variants, int p) {
  for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
    const CellStats c = StatsOf(records, variants, v, p);
    const kt::CellStats& s = c.stats;
    table->AddRow({case_name, variants[v].label, kv::Fmt(s.median, 4), kv::Fmt(s.min, 4),
                   kv::Fmt(s.max, 4), Percent(s.median / bound), Percent(s.min / bound),
                   kv::Fmt(s.median_evaluations, 5), kv::Fmt(c.median_derivatives, 4),
                   kv::Fmt(s.median_wall_s, 3), Terminations(kt::Cell(records, v, p))});
  }
}

const std::vector<std::string> kHeader = {
    "case", "solver", "median J", "best J", "worst J", "median gap to bound", "best gap",
    "median evaluations", "median gradient / Jacobian evaluations", "median wall time (s)",
    "terminations"};

// Best-so-far against wall time of one run (seed `seed`) of each variant, for the plot.
std::string HistoryCsv(const kt::Grid& grid, std::uint64_t seed) {
  std::ostringstream os;
  os << "case,solver,elapsed_s,evaluations,best_f\n";
  for (const kt::NamedProblem& p : grid.problems) {
    for (const kt::SolverVariant& v : grid.variants) {
      const kinetune::solvers::Summary s = kt::MakeRunSolver(v, seed)->Minimize(*p.problem);
      for (const auto& h : s.history) {
        if (!std::isfinite(h.best_f)) continue;
        char line[256];
        std::snprintf(line, sizeof(line), "%s,%s,%.6g,%lld,%.10g\n", p.name.c_str(),
                      v.label.c_str(), h.elapsed_s, static_cast<long long>(h.evaluations),
                      h.best_f);
        os << line;
      }
      std::cerr << "history " << p.name << " " << v.label << ": " << s.history.size()
                << " records\n";
    }
  }
  return os.str();
}

std::string GnuplotScript(const std::vector<kt::SolverVariant>& variants,
                          const std::vector<std::string>& cases, const std::vector<double>& bounds,
                          const std::string& csv, const std::string& png) {
  std::ostringstream gp;
  gp << "# Best J against wall time, seed 1 of each solver (gradient_comparison).\n"
     << "set datafile separator ','\nset terminal pngcairo size 1400,560\n"
     << "set output '" << png << "'\nset multiplot layout 1," << cases.size() << "\n"
     << "set termoption noenhanced\nset logscale xy\nset xlabel 'wall time (s)'\n"
     << "set ylabel 'best J'\n"
     << "set key top right font ',9'\nset grid\n";
  for (std::size_t c = 0; c < cases.size(); ++c) {
    gp << "set title '" << cases[c] << "'\nset yrange [" << 0.8 * bounds[c] << ":10]\n";
    gp << "plot ";
    for (std::size_t v = 0; v < variants.size(); ++v) {
      gp << "'" << csv << "' using (strcol(1) eq '" << cases[c] << "' && strcol(2) eq '"
         << variants[v].label << "' ? ($3 > 1e-4 ? $3 : 1e-4) : 1/0):5 with steps lw 2 title '"
         << variants[v].label << "', ";
    }
    gp << bounds[c] << " with lines dt 2 lc 'black' title 'open-loop bound'\n";
  }
  gp << "unset multiplot\n";
  return gp.str();
}

// CFA-ABC (kinetune preset) for `evaluations`, then `iterations` of Ceres LM from its best with
// the initial trust-region radius `radius` (normal-equations Cholesky: the same steps as QR
// here, half the time): the lemniscate target's candidate, its settings chosen by --sweep.
kt::SolverVariant ShortHybrid(int evaluations, int iterations, double radius) {
  std::ostringstream label;
  label << "CFA-ABC " << evaluations << " then Ceres " << iterations;
  if (radius != 1e4) label << " (radius " << radius << ")";
  return {label.str(), "cfa_abc_then_ceres",
          {{"preset", std::string("kinetune")},
           {"cfa_abc.max_evaluations", static_cast<double>(evaluations)},
           {"ceres.max_iterations", static_cast<double>(iterations)},
           {"ceres.initial_trust_region_radius", radius},
           {"ceres.linear_solver", std::string("dense_normal_cholesky")}},
          "a short hybrid: CFA-ABC kinetune at " + std::to_string(evaluations) +
              " evaluations, then " + std::to_string(iterations) + " Ceres iterations"};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Gradient-based fits (Ceres, Ipopt, hybrids) against CFA-ABC, with the bound"};
  int num_seeds = 15;
  int threads = 2;
  bool sweep = false;
  bool plot = true;
  int max_iterations = 300;
  int ms_starts = 2;
  int bound_starts = 8;
  std::string out_dir = kv::DefaultResultsDir();
  std::vector<std::string> explore;
  bool explore_ff = false;
  app.add_option("--explore", explore,
                 "'LABEL solver=NAME key=value ...': run these variants only, print the table, "
                 "write nothing (repeatable)");
  app.add_flag("--explore-ff", explore_ff, "--explore on the network with v_ref, w_ref inputs");
  app.add_option("--seeds", num_seeds, "seeds 1..N")->capture_default_str();
  app.add_option("--threads", threads, "worker threads (runs in parallel)")->capture_default_str();
  app.add_option("--max-iterations", max_iterations, "iteration cap of each Ceres run (Ipopt: 3x)")
      ->capture_default_str();
  app.add_option("--multi-starts", ms_starts,
                 "starts of the multi-start Ceres (chosen so that its wall time is CFA-ABC's)")
      ->capture_default_str();
  app.add_option("--bound-starts", bound_starts, "starts of the open-loop bound")
      ->capture_default_str();
  app.add_flag("--sweep", sweep, "the settings study instead (gradient-settings.md)");
  app.add_flag("!--no-plot", plot, "skip the convergence histories and the PNG");
  app.add_option("--out-dir", out_dir, "where the results are written")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (num_seeds < 1 || threads < 1 || max_iterations < 1 || ms_starts < 1 || bound_starts < 1) {
    std::cerr << "gradient_comparison: --seeds, --threads, --max-iterations, --multi-starts and "
                 "--bound-starts must be >= 1\n";
    return 2;
  }

  const auto t0 = std::chrono::steady_clock::now();
  try {
    std::optional<kt::ResultsFolder> out;  // --explore writes nothing
    if (explore.empty()) out.emplace(out_dir, &std::cerr);
    const std::vector<kt::NamedProblem> problems = kv::PaperCases();
    const std::vector<std::string> presets = {"paper-circle", "paper-lemniscate"};
    std::vector<double> bounds;
    for (const std::string& name : presets) {
      kt::OpenLoopBoundOptions bo;
      bo.starts = bound_starts;
      bo.threads = threads;
      bounds.push_back(kt::ComputeOpenLoopBound(kt::PresetCase(name), bo).J);
      std::cerr << name << ": open-loop bound " << bounds.back() << "\n";
    }
    const auto seeds = kt::SeedRange(num_seeds);
    const double iters = max_iterations;
    const std::string P = "preset";

    if (!explore.empty()) {
      kt::Grid grid;
      auto& [variants, ps] = grid;
      for (const std::string& spec : explore) {
        std::istringstream is(spec);
        kt::SolverVariant v;
        is >> v.label;
        v.solver = "ceres";
        for (std::string a; is >> a;) {
          if (a.rfind("solver=", 0) == 0) {
            v.solver = a.substr(7);
          } else {
            kv::ParseAssignment(a, &v.options);
          }
        }
        variants.push_back(v);
      }
      ps = explore_ff ? std::vector<kt::NamedProblem>{FeedforwardCase(presets[0]),
                                                      FeedforwardCase(presets[1])}
                      : problems;
      const auto records = kt::RunGrid(grid, kt::GridRuns(grid, seeds), {.threads = threads});
      kv::Table t(kHeader);
      for (int p = 0; p < 2; ++p) AddRows(&t, ps[p].name, bounds[p], records, variants, p);
      std::cout << t.Markdown();
      return 0;
    }
    if (sweep) {
      // The settings the defaults were chosen from: start distribution, trust region,
      // iteration caps, Ipopt's L-BFGS memory and tolerance.
      const kt::Grid grid = {
          {
              {"ceres LM; start 0.1; 100 it",
               "ceres",
               {{"start_scale", 0.1}, {"max_iterations", 100.0}},
               "adapter defaults"},
              {"ceres LM; start 1 (whole box)",
               "ceres",
               {{"start_scale", 1.0}, {"max_iterations", iters}},
               ""},
              {"ceres LM; start 0.01",
               "ceres",
               {{"start_scale", 0.01}, {"max_iterations", iters}},
               ""},
              {"ceres LM; start 0.1",
               "ceres",
               {{"start_scale", 0.1}, {"max_iterations", iters}},
               ""},
              {"ceres LM; start 0.1; radius 1",
               "ceres",
               {{"start_scale", 0.1},
                {"max_iterations", iters},
                {"initial_trust_region_radius", 1.0}},
               "initial trust region 1 instead of 1e4"},
              {"ceres LM; start 0.1; radius 1; Cholesky",
               "ceres",
               {{"start_scale", 0.1},
                {"max_iterations", iters},
                {"initial_trust_region_radius", 1.0},
                {"linear_solver", std::string("dense_normal_cholesky")}},
               ""},
              {"ceres dogleg; start 0.1",
               "ceres",
               {{"start_scale", 0.1},
                {"max_iterations", iters},
                {"trust_region", std::string("dogleg")}},
               ""},
              {"ceres LM; start 0.1; 1000 it",
               "ceres",
               {{"start_scale", 0.1}, {"max_iterations", 1000.0}},
               ""},
              {"ceres LM; start 0.1; ftol 1e-6",
               "ceres",
               {{"start_scale", 0.1}, {"max_iterations", iters}, {"function_tolerance", 1e-6}},
               "Ceres' own default tolerance"},
              {"ipopt m=6; start 0.1",
               "ipopt",
               {{"start_scale", 0.1}, {"max_iterations", 3 * iters}},
               "adapter default memory"},
              {"ipopt m=20; start 0.1",
               "ipopt",
               {{"start_scale", 0.1},
                {"max_iterations", 3 * iters},
                {"limited_memory_history", 20.0}},
               ""},
              {"ipopt m=6; start 0.01",
               "ipopt",
               {{"start_scale", 0.01}, {"max_iterations", 3 * iters}},
               ""},
              {"ipopt m=6; start 0.1; tol 1e-6",
               "ipopt",
               {{"start_scale", 0.1}, {"max_iterations", 3 * iters}, {"tolerance", 1e-6}},
               ""},
              // The short hybrid of the lemniscate target: CFA-ABC's share, Ceres' iterations and
              // its initial trust region (after CFA-ABC the start is good: 1e4 wastes iterations
              // on rejected steps).
              ShortHybrid(1000, 20, 1e4),
              ShortHybrid(1000, 15, 1e4),
              ShortHybrid(1000, 15, 100),
              ShortHybrid(1000, 15, 10),
              ShortHybrid(1000, 15, 1),
              ShortHybrid(1000, 12, 10),
              ShortHybrid(1000, 10, 10),
              ShortHybrid(700, 12, 10),
              ShortHybrid(2000, 10, 10),
              // Ipopt as the polish (examples/designs/paper-lemniscate-ipopt.json): its memory.
              {"CFA-ABC kinetune then ipopt m=6",
               "cfa_abc_then_ipopt",
               {{"preset", std::string("kinetune")}, {"ipopt.max_iterations", 3 * iters}},
               ""},
              {"CFA-ABC kinetune then ipopt m=20",
               "cfa_abc_then_ipopt",
               {{"preset", std::string("kinetune")},
                {"ipopt.max_iterations", 3 * iters},
                {"ipopt.limited_memory_history", 20.0}},
               ""},
          },
          problems};
      const auto& variants = grid.variants;
      const auto records = kt::RunGrid(grid, kt::GridRuns(grid, seeds),
                                       {.threads = threads, .progress = &std::cerr});
      kv::Table t(kHeader);
      for (int p = 0; p < 2; ++p) AddRows(&t, problems[p].name, bounds[p], records, variants, p);
      std::ostringstream md;
      md << kt::HeaderMarkdown("Gradient fits: settings study", std::span<char*>(argv, argc),
                               seeds, threads);
      md << "The paper's network (189 weights, Euler preset cases) fitted by Ceres and Ipopt "
            "under different start distributions and settings. `start S` = weights uniform in "
            "[-S, S] (seeded). Gaps are to the open-loop bound (circle "
         << kv::Fmt(bounds[0], 6) << ", lemniscate " << kv::Fmt(bounds[1], 6) << ").\n\n"
         << t.Markdown() << "\nProgram wall time: "
         << kv::Fmt(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3)
         << " s.\n\n" << kt::SettingsMarkdown(variants);
      out->Write("gradient-settings.md", md.str());
      out->Write("gradient-settings.csv", kt::RunsCsv(grid, records));
      std::cout << t.Markdown();
      return 0;
    }

    const kt::Grid grid = {{
        {"CFA-ABC paper", "cfa_abc", {{P, std::string("paper")}},
         "the paper's budget: 100 CFA iterations + 100 ABC cycles"},
        {"CFA-ABC kinetune", "cfa_abc", {{P, std::string("kinetune")}},
         "enhanced preset, 23,000 evaluations"},
        {"ceres", "ceres", {{"max_iterations", iters}}, "LM, dense QR, start in [-0.1, 0.1]"},
        {"ipopt", "ipopt", {{"max_iterations", 3 * iters}}, "L-BFGS, start in [-0.1, 0.1]"},
        {"cfa_abc_then_ceres", "cfa_abc_then_ceres",
         {{P, std::string("kinetune")}, {"ceres.max_iterations", iters}},
         "CFA-ABC kinetune (23,000 evaluations), then Ceres from its best"},
        ShortHybrid(1000, 12, 10),
        {"ceres multi-start " + std::to_string(ms_starts), "ceres",
         {{"max_iterations", iters}, {"starts", static_cast<double>(ms_starts)}},
         "best of the starts; the count chosen so that the wall time matches CFA-ABC's"},
    }, problems};
    const auto& variants = grid.variants;
    // The network that also sees the reference's feedforward speeds.
    const kt::Grid ff_grid = {
        {{"ceres; inputs + v_ref and w_ref", "ceres", {{"max_iterations", iters}},
          "the network with 10 inputs (223 weights)"},
         {"CFA-ABC kinetune; inputs + v_ref and w_ref", "cfa_abc", {{P, std::string("kinetune")}},
          "the same network, the metaheuristic"}},
        {FeedforwardCase(presets[0]), FeedforwardCase(presets[1])}};
    const auto& [ff_variants, ff_problems] = ff_grid;
    const kt::GridOptions options{.threads = threads, .progress = &std::cerr};
    const auto records = kt::RunGrid(grid, kt::GridRuns(grid, seeds), options);
    const auto ff_records = kt::RunGrid(ff_grid, kt::GridRuns(ff_grid, seeds), options);

    kv::Table t(kHeader);
    for (int p = 0; p < 2; ++p) {
      t.AddRow({problems[p].name, "open-loop bound", kv::Fmt(bounds[p], 6), "-", "-", "0", "0",
                "-", "-", "-", "-"});
      AddRows(&t, problems[p].name, bounds[p], records, variants, p);
      AddRows(&t, ff_problems[p].name, bounds[p], ff_records, ff_variants, p);
    }

    // The targets, stated with the measured numbers.
    kv::Table targets({"target", "measured", "met"});
    {
      double best_ratio = 1e300;
      std::string which;
      for (int v = 2; v < static_cast<int>(variants.size()); ++v) {
        const kt::CellStats s = kt::Summarize(kt::Cell(records, v, 0));
        if (s.min / bounds[0] < best_ratio)
          best_ratio = s.min / bounds[0], which = variants[v].label;
      }
      targets.AddRow({"circle: a gradient fit within 2% of the open-loop bound",
                      "best " + which + " J / bound = " + kv::Fmt(best_ratio, 4),
                      best_ratio <= 1.02 ? "yes" : "no"});
      const kt::CellStats paper = kt::Summarize(kt::Cell(records, 0, 1));
      const kt::CellStats kin = kt::Summarize(kt::Cell(records, 1, 1));
      const double cfa_median = std::min(paper.median, kin.median);
      const double cfa_wall = std::min(paper.median_wall_s, kin.median_wall_s);
      // The fastest gradient row whose median beats both presets' medians.
      std::string best_line = "no gradient row has a median J below both presets' medians";
      double best_wall = INFINITY;
      auto consider = [&](const std::vector<kt::GridRecord>& recs,
                          const std::vector<kt::SolverVariant>& vars) {
        for (int v = 0; v < static_cast<int>(vars.size()); ++v) {
          if (vars[v].solver == "cfa_abc") continue;
          const kt::CellStats s = kt::Summarize(kt::Cell(recs, v, 1));
          if (s.median >= cfa_median || s.median_wall_s >= best_wall) continue;
          best_wall = s.median_wall_s;
          std::ostringstream os;
          os << vars[v].label << ": median J " << kv::Fmt(s.median, 4) << " in "
             << kv::Fmt(s.median_wall_s, 3)
             << " s = " << kv::Fmt(s.median_wall_s / paper.median_wall_s, 3)
             << " x the paper preset's, " << kv::Fmt(s.median_wall_s / kin.median_wall_s, 3)
             << " x the kinetune preset's wall time";
          best_line = os.str();
        }
      };
      consider(records, variants);
      consider(ff_records, ff_variants);
      const bool met = best_wall < 0.1 * cfa_wall;
      targets.AddRow({"lemniscate: a gradient fit's median J below CFA-ABC's (paper preset " +
                          kv::Fmt(paper.median, 4) + " in " + kv::Fmt(paper.median_wall_s, 3) +
                          " s, kinetune preset " + kv::Fmt(kin.median, 4) + " in " +
                          kv::Fmt(kin.median_wall_s, 3) + " s) in under a tenth of its wall time",
                      best_line, met ? "yes" : "no"});
    }
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream md;
    md << kt::HeaderMarkdown("Gradient-based fits against CFA-ABC",
                             std::span<char*>(argv, argc), seeds, threads);
    md << "The paper's network (8 inputs, 17 hidden, 2 outputs: 189 weights in [-1, 1]) on the "
          "Euler preset cases, each solver from the same 15 seeds; `+ff` rows use the network "
          "that also receives v_ref and w_ref (223 weights). The open-loop bound is J minimised "
          "over the wheel-speed sequence itself ("
       << bound_starts
       << " starts; no controller from the case's initial pose can score lower). Gaps are J / "
          "bound - 1. Evaluations count every rollout-based call (objective, gradient, "
          "residuals with or without Jacobian); the next column counts the gradient (Ipopt) or "
          "Jacobian (Ceres) ones alone (a gradient is a reverse pass, a Jacobian forward "
          "sensitivities: each costs more than one rollout). Runs are serial inside, "
       << threads << " at a time; wall times are on a machine shared with other jobs.\n\n";
    md << t.Markdown() << "\n## Targets\n\n" << targets.Markdown() << "\n";
    md << "## Best J against wall time\n\n![best J vs wall time](gradient-comparison.png)\n\n"
          "Seed 1 of each solver (`gradient-comparison-history.csv`, plotted by "
          "`gradient-comparison.gp`).\n\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s.\n\n";
    std::vector<kt::SolverVariant> all = variants;
    all.insert(all.end(), ff_variants.begin(), ff_variants.end());
    md << kt::SettingsMarkdown(all);
    out->Write("gradient-comparison.md", md.str());
    // The +ff rows follow under their own column names (the committed file has them twice;
    // RunsCsv(ff_grid, ff_records, false) would give one header).
    const std::string ff_csv = kt::RunsCsv(ff_grid, ff_records);
    out->Write("gradient-comparison.csv",
               kt::RunsCsv(grid, records) + ff_csv.substr(ff_csv.find('\n') + 1));
    std::cout << t.Markdown() << "\n" << targets.Markdown();

    if (plot) {
      out->Write("gradient-comparison-history.csv", HistoryCsv(grid, seeds.front()));
      const std::filesystem::path dir(out->folder());
      const std::string png_tmp = out->Path(".gradient-comparison.png.tmp");
      out->Write("gradient-comparison.gp",
                 GnuplotScript(variants, {problems[0].name, problems[1].name}, bounds,
                               "gradient-comparison-history.csv", "gradient-comparison.png"));
      // gnuplot writes to a temporary file that is renamed: no half-written PNG.
      const std::string tmp_gp =
          out->Write(".gradient-comparison.gp.tmp",
                     GnuplotScript(variants, {problems[0].name, problems[1].name}, bounds,
                                   out->Path("gradient-comparison-history.csv"), png_tmp));
      const std::string command = "gnuplot '" + tmp_gp + "'";
      if (std::system(command.c_str()) == 0) {
        std::filesystem::rename(png_tmp, dir / "gradient-comparison.png");
        std::cout << "wrote " << (dir / "gradient-comparison.png").string() << "\n";
      } else {
        std::cerr << "gradient_comparison: gnuplot failed; no PNG written\n";
      }
      std::filesystem::remove(tmp_gp);
    }
  } catch (const std::exception& e) {
    std::cerr << "gradient_comparison: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

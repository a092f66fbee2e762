// pagmo_comparators: the algorithms the field already trusts, as pagmo2 implements them (de,
// sade, pso, cmaes, sga, xnes, bee_colony; pagmo's defaults, population 20), beside kinetune's
// CFA-ABC (kinetune preset) on both paper cases at equal evaluations.
//
//   build/validation/pagmo/pagmo_comparators [--seeds 15] [--threads 2] [--evaluations 44000]
//                                            [--cmaes-seeds 15]
//
// pagmo's cmaes costs about a minute of CPU per 44,000-evaluation run at n = 189 (docs/pagmo.md),
// so its seeds can be fewer (the table says how many). Run with
// GLIBC_TUNABLES=glibc.malloc.mmap_threshold=67108864:glibc.malloc.trim_threshold=268435456 to
// cut that by about half (same results); the results file records the variable.
//
// Writes pagmo-comparators.md and pagmo-comparators.csv.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "kinetune/solvers/pagmo_solvers.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"
#include "program.h"

namespace kt = kinetune::toolbox;
namespace kv = kinetune::validation;
using kinetune::solvers::OptionMap;

int main(int argc, char** argv) {
  CLI::App app{"pagmo's population methods beside CFA-ABC at equal evaluations"};
  kv::StudyCommandLine cli;
  int cmaes_seeds = 15;
  double evaluations = 44000;
  app.add_option("--evaluations", evaluations, "objective evaluations per run");
  app.add_option("--cmaes-seeds", cmaes_seeds, "seeds 1..N for pagmo_cmaes (slow at n = 189)");
  kv::AddStudyOptions(app, cli, "pagmo-comparators.md and pagmo-comparators.csv");
  CLI11_PARSE(app, argc, argv);
  kinetune::solvers::RegisterPagmoSolvers();

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder folder(cli.out_dir, &std::cerr);
    auto budget = [&](OptionMap m) {
      m["max_evaluations"] = evaluations;
      m["max_iterations"] = 0.0;
      return m;
    };
    const kt::Grid grid = {{
        {"CFA-ABC kinetune", "cfa_abc", budget({{"preset", std::string("kinetune")}}),
         "kinetune's enhanced preset"},
        {"pagmo_de", "pagmo_de", budget({}), "rand/1/exp, F 0.8, CR 0.9"},
        {"pagmo_sade", "pagmo_sade", budget({}), "rand/1/exp, jDE adaptation"},
        {"pagmo_pso", "pagmo_pso", budget({}), "constriction (variant 5), lbest 4"},
        {"pagmo_cmaes", "pagmo_cmaes", budget({}), "sigma0 0.5, automatic rates, clipped"},
        {"pagmo_sga", "pagmo_sga", budget({}),
         "exponential crossover 0.9, polynomial mutation 0.02, tournament 2"},
        {"pagmo_xnes", "pagmo_xnes", budget({}), "automatic rates, clipped"},
        {"pagmo_abc", "pagmo_abc", budget({}), "bee_colony, limit 20"},
    }, kv::PaperCases()};
    const auto& [variants, problems] = grid;
    const auto seeds = kt::SeedRange(cli.seeds);
    // Every solver but cmaes on the seeds, then cmaes on its own (fewer) seeds.
    const int cmaes = 4;
    std::vector<kt::GridRun> runs;
    for (const kt::GridRun& r : kt::GridRuns(grid, seeds)) {
      if (r.variant != cmaes) runs.push_back(r);
    }
    for (const kt::GridRun& r : kt::GridRuns(grid, kt::SeedRange(cmaes_seeds))) {
      if (r.variant == cmaes) runs.push_back(r);
    }
    const auto records = kt::RunGrid(grid, runs, {.threads = cli.threads, .progress = &std::cerr});
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream md;
    md << kt::HeaderMarkdown(
        "pagmo's population methods beside CFA-ABC at " + kv::Fmt(evaluations, 5) + " evaluations",
        std::span<char*>(argv, argc), seeds, cli.threads);
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    md << "- pagmo_cmaes seeds: " << cmaes_seeds << " (1.." << cmaes_seeds << "); GLIBC_TUNABLES: "
       << (tunables != nullptr ? std::string("`") + tunables + "`" : std::string("not set"))
       << "\n\n";
    md << "Every pagmo solver with pagmo's default parameters and a population of 20, "
          "evaluations counted by kinetune (docs/pagmo.md). p: two-sided rank-sum test of each "
          "row against CFA-ABC kinetune (Holm over the rows of a case); A12 < 0.5: the row "
          "tends to be better than CFA-ABC kinetune. Wall time: median seconds per run on this "
          "shared machine (it includes each algorithm's own overhead, e.g. cmaes' 189 x 189 "
          "covariance updates).\n\n";
    kv::Table t({"case", "solver", "seeds", "median J", "q1..q3", "best..worst", "p vs CFA-ABC",
                 "A12 vs CFA-ABC", "evaluations (max)", "median wall s", "note"});
    for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
      auto values = [&](int v) {
        std::vector<double> out;
        for (const kt::GridRecord* r : kt::Cell(records, v, p)) out.push_back(r->best_f);
        return out;
      };
      const std::vector<double> reference = values(0);
      std::vector<double> pv;
      for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
        pv.push_back(v == 0 ? 1.0 : kt::RankSumTest(values(v), reference).p_value);
      }
      const std::vector<double> holm = kt::HolmAdjust(pv);
      for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
        const kt::CellStats st = kt::Summarize(kt::Cell(records, v, p));
        t.AddRow(
            {problems[p].name, variants[v].label, std::to_string(st.count), kv::Fmt(st.median, 4),
             kv::Fmt(st.q1, 4) + ".." + kv::Fmt(st.q3, 4),
             kv::Fmt(st.min, 4) + ".." + kv::Fmt(st.max, 4), v == 0 ? "-" : kv::Fmt(holm[v], 2),
             v == 0 ? "-" : kv::Fmt(kt::VarghaDelaneyA12(values(v), reference), 2),
             kv::Fmt(st.max_evaluations, 5), kv::Fmt(st.median_wall_s, 3), variants[v].note});
      }
    }
    md << t.Markdown() << "\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s on " << cli.threads
       << " worker threads.\n\n";
    md << kt::SettingsMarkdown(variants);
    folder.Write("pagmo-comparators.md", md.str());
    folder.Write("pagmo-comparators.csv", kt::RunsCsv(grid, records));
    std::cout << t.Markdown();
  } catch (const std::exception& e) {
    std::cerr << "pagmo_comparators: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// equal_evaluations: the enhanced CFA-ABC (kinetune preset) against the faithful one and
// against established population methods, all at 44,000 objective evaluations, 15 seeds, on
// both paper cases, against the medians "DE, PSO, a GA" were said to reach there (about 0.0018 on
// the circle, 0.0025 on the lemniscate); the baselines are run here too (validation/baselines.h),
// so that the comparison is between numbers measured by this repository.
//
//   build/validation/equal_evaluations [--seeds 15] [--threads 2] [--evaluations 44000]
//
// Writes equal_evaluations.md and equal_evaluations.csv.

#include <CLI/CLI.hpp>

#include <array>
#include <chrono>
#include <limits>
#include <iostream>
#include <sstream>

#include "baselines.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "program.h"

namespace kt = kinetune::toolbox;
namespace kv = kinetune::validation;

int main(int argc, char** argv) {
  CLI::App app{"CFA-ABC (paper, kinetune) and DE / PSO / GA at equal evaluations"};
  kv::StudyCommandLine cli;
  double evaluations = 44000;
  app.add_option("--evaluations", evaluations, "objective evaluations per run");
  kv::AddStudyOptions(app, cli, "equal_evaluations.md and .csv");
  CLI11_PARSE(app, argc, argv);

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder out(cli.out_dir, &std::cerr);
    kv::RegisterBaselines();
    using kinetune::solvers::OptionMap;
    auto with_budget = [&](OptionMap m) {
      m["max_evaluations"] = evaluations;
      return m;
    };
    const std::string s = "preset";
    const kt::Grid grid = {{
        {"CFA-ABC kinetune", "cfa_abc", with_budget({{s, std::string("kinetune")}}),
         "the enhanced preset (25% CFA, 75% ABC)"},
        {"CFA-ABC paper", "cfa_abc",
         with_budget({{s, std::string("paper")}, {"cfa_share", 0.827}}),
         "the faithful preset, budget split as in the paper design (19,120 / 4,000 = 83% CFA)"},
        {"DE/rand/1/bin NP=20", "de", with_budget({{"population_size", 20.0}}),
         "F = 0.5, CR = 0.9; the best of NP 20 / 40 tried"},
        {"DE/rand/1/bin NP=40", "de", with_budget({}), "F = 0.5, CR = 0.9 (textbook)"},
        {"PSO (constriction) 40", "pso", with_budget({}),
         "chi = 0.7298, c1 = c2 = 1.49618, velocity clamped to half the box"},
        {"GA (SBX, poly. mutation) 100", "ga", with_budget({{"population_size", 100.0}}),
         "tournament 2, SBX eta 15 (p 0.9), mutation eta 20 (p 1/n), 2 elites; best of 20/40/100"},
    }, kv::PaperCases()};
    const auto& [variants, problems] = grid;
    const auto seeds = kt::SeedRange(cli.seeds);
    const auto records = kv::RunOverSeeds(grid, cli);
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // The quoted medians for established methods at 44,000 evaluations.
    const double issue_target[2] = {0.0018, 0.0025};
    std::ostringstream md;
    md << kt::HeaderMarkdown("Equal-evaluation comparison at " + kv::Fmt(evaluations, 5) +
                                 " evaluations",
                             std::span<char*>(argv, argc), seeds, cli.threads);
    md << "The claim under test: established population methods (DE, PSO, a GA) reach median J "
          "about 0.0018 (circle) and 0.0025 (lemniscate) at 44,000 evaluations, and asks the "
          "enhanced CFA-ABC to beat those medians. The baselines below are textbook "
          "implementations in validation/baselines.cc, run on the same problems and seeds.\n\n";
    kv::Table t({"solver", "circle median J", "q1..q3", "best..worst", "lemniscate median J",
                 "q1..q3", "best..worst", "evaluations (max)", "note"});
    std::vector<std::array<double, 2>> medians;
    for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
      std::vector<std::string> row{variants[v].label};
      std::array<double, 2> med{};
      double max_evals = 0;
      for (int p = 0; p < 2; ++p) {
        const kt::CellStats st = kt::Summarize(kt::Cell(records, v, p));
        med[p] = st.median;
        row.push_back(kv::Fmt(st.median, 4));
        row.push_back(kv::Fmt(st.q1, 4) + ".." + kv::Fmt(st.q3, 4));
        row.push_back(kv::Fmt(st.min, 4) + ".." + kv::Fmt(st.max, 4));
        max_evals = std::max(max_evals, st.max_evaluations);
      }
      row.push_back(kv::Fmt(max_evals, 5));
      row.push_back(variants[v].note);
      t.AddRow(row);
      medians.push_back(med);
    }
    md << t.Markdown() << "\n";

    md << "## The pass rule\n\n";
    kv::Table pass({"case", "issue's quoted median", "best measured baseline median",
                    "CFA-ABC kinetune median", "beats the measured baselines",
                    "below the quoted number"});
    const char* names[2] = {"circle", "lemniscate"};
    for (int p = 0; p < 2; ++p) {
      double best_baseline = std::numeric_limits<double>::infinity();
      std::string which;
      for (int v = 2; v < static_cast<int>(variants.size()); ++v) {
        if (medians[v][p] < best_baseline) {
          best_baseline = medians[v][p];
          which = variants[v].label;
        }
      }
      pass.AddRow({names[p], kv::Fmt(issue_target[p], 2),
                   kv::Fmt(best_baseline, 4) + " (" + which + ")", kv::Fmt(medians[0][p], 4),
                   medians[0][p] < best_baseline ? "yes" : "no",
                   medians[0][p] < issue_target[p] ? "yes" : "no"});
    }
    md << pass.Markdown() << "\n";
    md << "On the circle no controller of this structure reaches J = 0.0018: projected-gradient "
          "descent with the exact gradient, run to convergence from every design and from random "
          "starts, stops at J = 0.001833 (validation/results/floor.md, program `floor`). The "
          "quoted 0.0018 is that floor rounded; the pass rule there is the measured baselines.\n\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s on " << cli.threads
       << " worker threads.\n\n";
    md << kt::SettingsMarkdown(variants);
    out.Write("equal_evaluations.md", md.str());
    out.Write("equal_evaluations.csv", kt::RunsCsv(grid, records));
    std::cout << t.Markdown() << "\n" << pass.Markdown();
  } catch (const std::exception& e) {
    std::cerr << "equal_evaluations: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

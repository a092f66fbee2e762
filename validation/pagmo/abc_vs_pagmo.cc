// abc_vs_pagmo: kinetune's ABC (paper and kinetune presets) against pagmo2's bee_colony, an
// independent implementation of Karaboga's ABC, at equal evaluations: F1-F5 at n = 30 on the
// boxes of validation/table1.cc, and both paper cases. Two further rows isolate why medians
// differ: pagmo_abc with the paper's abandonment limit, and kinetune's ABC configured like
// pagmo's bee_colony (strict selection on the objective, onlooker sweep, limit 20).
//
//   build/validation/pagmo/abc_vs_pagmo [--seeds 15] [--threads 2] [--evaluations 40000]
//                                       [--case-evaluations 44000] [--dimension 30]
//
// Writes pagmo-abc.md and pagmo-abc.csv.

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <sstream>

#include "kinetune/solvers/benchmarks.h"
#include "kinetune/solvers/pagmo_solvers.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"
#include "program.h"

namespace kt = kinetune::toolbox;
namespace kv = kinetune::validation;
using kinetune::solvers::OptionMap;

namespace {

// The rows of the table; the paper's automatic limit is limit_factor * colony * n with
// limit_factor 0.5 and colony = 20 employed + 20 onlookers.
std::vector<kt::SolverVariant> Variants(double evaluations, int dimension) {
  auto budget = [&](OptionMap m) {
    m["max_evaluations"] = evaluations;
    m["max_iterations"] = 0.0;
    return m;
  };
  const std::string P = "preset";
  const double paper_limit = 0.5 * 40.0 * dimension;
  return {
      {"ABC paper", "abc", budget({{P, std::string("paper")}}),
       "kinetune's ABC, paper preset (roulette onlookers, ties accepted, limit 0.5 * 40 * n)"},
      {"ABC kinetune", "abc", budget({{P, std::string("kinetune")}}),
       "kinetune's ABC, kinetune preset (adaptive steps, onlookers on the best)"},
      {"pagmo_abc", "pagmo_abc", budget({}), "pagmo::bee_colony, its default limit 20"},
      {"pagmo_abc paper limit", "pagmo_abc", budget({{"limit", paper_limit}}),
       "pagmo::bee_colony with the paper preset's limit (0.5 * 40 * n)"},
      {"ABC like pagmo", "abc",
       budget({{P, std::string("paper")},
               {"selection", std::string("objective")},
               {"accept_equal", false},
               {"onlooker_rule", std::string("sweep")},
               {"limit", 20.0}}),
       "kinetune's ABC set as close to bee_colony as its options go (strict, objective, sweep, "
       "limit 20)"},
  };
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kinetune's ABC against pagmo's bee_colony at equal evaluations"};
  kv::StudyCommandLine cli;
  int dimension = 30;
  double evaluations = 40000;
  double case_evaluations = 44000;
  app.add_option("--dimension", dimension, "n of F1-F5");
  app.add_option("--evaluations", evaluations, "objective evaluations per run on F1-F5");
  app.add_option("--case-evaluations", case_evaluations,
                 "objective evaluations per run on the paper cases");
  kv::AddStudyOptions(app, cli, "pagmo-abc.md and pagmo-abc.csv");
  CLI11_PARSE(app, argc, argv);
  kinetune::solvers::RegisterPagmoSolvers();

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder folder(cli.out_dir, &std::cerr);
    kt::Grid f_grid;  // F1-F5
    std::vector<kt::NamedProblem>& functions = f_grid.problems;
    for (const std::string f : {"sphere", "rosenbrock", "rastrigin", "griewank", "ackley"}) {
      std::string error;
      auto b = kinetune::solvers::MakeBenchmark(f, dimension, &error);
      if (!b) throw std::runtime_error(error);
      functions.push_back({f + "-" + std::to_string(dimension),
                           std::shared_ptr<const kinetune::solvers::Problem>(std::move(b))});
    }
    f_grid.variants = Variants(evaluations, dimension);
    kt::Grid c_grid;  // the paper cases
    c_grid.problems = kv::PaperCases();
    const int case_dimension = c_grid.problems.front().problem->Dimension();
    c_grid.variants = Variants(case_evaluations, case_dimension);
    const auto seeds = kt::SeedRange(cli.seeds);
    const auto f_records = kv::RunOverSeeds(f_grid, cli, /*quiet=*/true);
    const auto c_records = kv::RunOverSeeds(c_grid, cli);
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream md;
    md << kt::HeaderMarkdown("kinetune's ABC against pagmo's bee_colony",
                             std::span<char*>(argv, argc), seeds, cli.threads);
    md << "Equal evaluations, counted by kinetune for both (pagmo's fitness calls go through the "
          "SolverContext): "
       << kv::Fmt(evaluations, 5) << " per run on F1-F5 (n = " << dimension
       << "; boxes of validation/table1.cc), " << kv::Fmt(case_evaluations, 5)
       << " per run on the paper cases (n = " << case_dimension
       << "). Every run starts from the same kind of initial population (20 eq. 34 samples "
          "from the run's seed). Median, quartiles and best..worst of the best objective over "
          "the seeds; p is the two-sided rank-sum test of each row against pagmo_abc (Holm "
          "over the rows of a problem).\n\n";

    auto section = [&](const kt::Grid& grid, const std::vector<kt::GridRecord>& records) {
      const auto& [variants, problems] = grid;
      kv::Table t({"problem", "variant", "median", "q1..q3", "best..worst", "p vs pagmo_abc",
                   "A12 vs pagmo_abc", "evaluations (max)"});
      for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
        auto values = [&](int v) {
          std::vector<double> out;
          for (const kt::GridRecord* r : kt::Cell(records, v, p)) out.push_back(r->best_f);
          return out;
        };
        const std::vector<double> reference = values(2);
        std::vector<double> pv;
        for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
          pv.push_back(v == 2 ? 1.0 : kt::RankSumTest(values(v), reference).p_value);
        }
        const std::vector<double> holm = kt::HolmAdjust(pv);
        for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
          const kt::CellStats st = kt::Summarize(kt::Cell(records, v, p));
          const bool self = v == 2;
          t.AddRow(
              {problems[p].name, variants[v].label, kv::Fmt(st.median, 4),
               kv::Fmt(st.q1, 3) + ".." + kv::Fmt(st.q3, 3),
               kv::Fmt(st.min, 3) + ".." + kv::Fmt(st.max, 3), self ? "-" : kv::Fmt(holm[v], 2),
               self ? "-" : kv::Fmt(kt::VarghaDelaneyA12(values(v), reference), 2),
               kv::Fmt(st.max_evaluations, 5)});
        }
      }
      return t.Markdown();
    };
    md << "## F1-F5\n\n" << section(f_grid, f_records) << "\n";
    md << "## The paper cases\n\n" << section(c_grid, c_records) << "\n";
    md << "A12 < 0.5: the row tends to reach a lower objective than pagmo_abc.\n\n";
    md << "## Where the two implementations differ\n\n"
          "Read from pagmo 2.18's src/algorithms/bee_colony.cpp and solvers/src/abc.cc. Both "
          "move one coordinate per candidate, v_j = x_ij + phi (x_ij - x_kj), phi ~ U[-1, 1], "
          "clip to the box and keep the better of source and candidate. They differ in:\n\n"
          "- Greedy selection: pagmo compares objectives and accepts strictly better only; the "
          "paper preset compares the fitness 1 / (1 + f) (which saturates at 1 for f < 1e-16) "
          "and accepts ties (the paper's 'better than or equal'), resetting the counter.\n"
          "- Onlookers: pagmo sweeps the sources cyclically, sending an onlooker to source i "
          "when U < p_i = fit_i / sum fit; with 20 sources p_i is about 0.05, so the sweep is "
          "almost uniform. The paper preset draws each onlooker by roulette on the same weights "
          "(also nearly uniform for f << 1); the kinetune preset sends every onlooker to the "
          "best source.\n"
          "- Limit: pagmo's default is 20 failures; the paper preset's is 0.5 * colony * n "
          "(600 at n = 30, 3,780 at n = 189), so pagmo restarts sources about 30 (190) times "
          "more often.\n"
          "- Scouts: both send at most one per cycle (the source with the most failures); pagmo "
          "evaluates the scout instead of that source's employed bee, at the start of the next "
          "cycle, so a generation is exactly 2 * 20 evaluations. The kinetune preset puts "
          "scouts around the best point and never abandons the best source.\n"
          "- Step: the kinetune preset replaces eq. 36's partner step by an adaptive step per "
          "source and coordinate and changes about 1% of the coordinates.\n\n"
          "The rows 'pagmo_abc paper limit' and 'ABC like pagmo' isolate the limit and the "
          "selection/onlooker rules: where 'ABC like pagmo' and 'pagmo_abc' agree (p large), "
          "the two implementations of the same rules agree, and the difference between "
          "'ABC paper' and 'pagmo_abc' is the rules' doing, not a defect of either.\n\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s on " << cli.threads
       << " worker threads.\n\n";
    md << kt::SettingsMarkdown(c_grid.variants);
    folder.Write("pagmo-abc.md", md.str());
    folder.Write("pagmo-abc.csv",
              kt::RunsCsv(f_grid, f_records) + kt::RunsCsv(c_grid, c_records, /*header=*/false));
  } catch (const std::exception& e) {
    std::cerr << "abc_vs_pagmo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

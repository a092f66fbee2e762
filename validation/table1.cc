// table1: the paper's Table 1 (FA, CFA and CFA-ABC on the benchmark functions F1-F5 of its
// Table 2) reproduced. The paper gives no dimension, box or budget; paper-preset section 7
// fixes n = 30 and the classic boxes (Sphere +-100, Rosenbrock +-30, Rastrigin +-5.12,
// Griewank +-600, Ackley +-32). Budgets: the paper preset's own, i.e. Table 3's iteration
// counts (FA and CFA: 100 iterations with every move evaluated, about 19,100 evaluations;
// CFA-ABC: 100 + 100, about 23,100), and the kinetune presets at 23,000 evaluations each.
// 15 seeds: median, best, worst beside the paper's single number per cell.
//
//   build/validation/table1 [--seeds 15] [--threads 2] [--dimension 30]
//
// Writes table1.md and table1.csv.

#include <CLI/CLI.hpp>

#include <chrono>
#include <iostream>
#include <sstream>

#include "kinetune/solvers/benchmarks.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "program.h"

namespace kt = kinetune::toolbox;
namespace kv = kinetune::validation;

int main(int argc, char** argv) {
  CLI::App app{"Table 1: FA, CFA and CFA-ABC on F1-F5"};
  kv::StudyCommandLine cli;
  int dimension = 30;
  app.add_option("--dimension", dimension, "n of every function");
  kv::AddStudyOptions(app, cli, "table1.md and table1.csv");
  CLI11_PARSE(app, argc, argv);

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder out(cli.out_dir, &std::cerr);
    const std::vector<std::string> functions = {"sphere", "rosenbrock", "rastrigin", "griewank",
                                                "ackley"};
    // Table 1 of the paper, as printed (F4's CFA-ABC entry reads "8.7319e007", almost
    // certainly 8.7319e-007: Griewank is below 2 near the optimum).
    const char* paper[5][3] = {{"1.0086e+003", "743.1403", "603.734"},
                               {"1.1321e+006", "3.6879e+005", "936272"},
                               {"1.6745e+003", "1.2057e+003", "2462.28"},
                               {"1.1776", "1.0803", "8.7319e007 (sic)"},
                               {"10.1603", "8.85986", "0.0138406"}};
    kt::Grid grid;
    std::vector<kt::NamedProblem>& problems = grid.problems;
    for (const std::string& f : functions) {
      std::string error;
      auto b = kinetune::solvers::MakeBenchmark(f, dimension, &error);
      if (!b) throw std::runtime_error(error);
      problems.push_back({f + "-" + std::to_string(dimension),
                          std::shared_ptr<const kinetune::solvers::Problem>(std::move(b))});
    }
    const std::string P = "preset";
    grid.variants = {
        {"FA", "firefly", {{P, std::string("paper")}}, "paper preset, 100 iterations"},
        {"CFA", "cfa", {{P, std::string("paper")}}, "paper preset, 100 iterations"},
        {"CFA-ABC", "cfa_abc", {{P, std::string("paper")}}, "paper preset, 100 + 100"},
        {"FA", "firefly",
         {{P, std::string("kinetune")}, {"max_iterations", 0.0}, {"max_evaluations", 23000.0}},
         "kinetune preset, 23,000 evaluations"},
        {"CFA", "cfa",
         {{P, std::string("kinetune")}, {"max_iterations", 0.0}, {"max_evaluations", 23000.0}},
         "kinetune preset, 23,000 evaluations"},
        {"CFA-ABC", "cfa_abc", {{P, std::string("kinetune")}}, "kinetune preset, 23,000"},
    };
    const std::vector<kt::SolverVariant>& variants = grid.variants;
    const auto seeds = kt::SeedRange(cli.seeds);
    const auto records = kv::RunOverSeeds(grid, cli, /*quiet=*/true);
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream md;
    md << kt::HeaderMarkdown("Table 1: FA, CFA and CFA-ABC on F1-F5 (n = " +
                                 std::to_string(dimension) + ")",
                             std::span<char*>(argv, argc), seeds, cli.threads);
    md << "Boxes: Sphere +-100, Rosenbrock +-30, Rastrigin +-5.12, Griewank +-600 (cosine of "
          "x_i / sqrt(i), radians), Ackley +-32; minimum 0 for all. The paper prints one number "
          "per cell with no dimension, box, budget or seed. Its F3 entries (1,674.5 and 2,462.3) "
          "exceed the largest value Rastrigin takes on [-5.12, 5.12]^30 (about 1,210), so the "
          "paper's setting differs from this one at least there.\n\n";
    for (int preset = 0; preset < 2; ++preset) {
      md << "## "
         << (preset == 0 ? "Paper preset (Table 3 iterations)"
                         : "Kinetune preset (23,000 evaluations each)")
         << "\n\n";
      kv::Table t({"function", "solver", "paper's Table 1", "median", "best", "worst",
                   "evaluations (median)"});
      for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
        for (int s = 0; s < 3; ++s) {
          const int v = 3 * preset + s;
          const kt::CellStats st = kt::Summarize(kt::Cell(records, v, p));
          t.AddRow({"F" + std::to_string(p + 1) + " " + functions[p], variants[v].label,
                    paper[p][s], kv::Fmt(st.median, 4), kv::Fmt(st.min, 4),
                    kv::Fmt(st.max, 4), kv::Fmt(st.median_evaluations, 5)});
        }
      }
      md << t.Markdown() << "\n";
      if (preset == 0) std::cout << t.Markdown() << "\n";
    }
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s on " << cli.threads
       << " worker threads.\n\n";
    md << kt::SettingsMarkdown(variants);
    out.Write("table1.md", md.str());
    out.Write("table1.csv", kt::RunsCsv(grid, records));
  } catch (const std::exception& e) {
    std::cerr << "table1: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

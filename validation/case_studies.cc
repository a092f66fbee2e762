// case_studies: the paper's two designs (section 5, Table 3) reproduced. CFA-ABC at the
// paper's settings (20 fireflies, 20 bees, 100 CFA iterations + 100 ABC cycles, every firefly
// move evaluated: about 23,000 evaluations per design) on the circle and the lemniscate, in
// the faithful `paper` preset and the enhanced `kinetune` preset (the same ~23,000
// evaluations), 15 seeds each: median, best and worst J against the paper's 0.0063 and 0.0066,
// evaluations and wall time, and the side metrics of the median design.
//
//   build/validation/case_studies [--seeds 15] [--threads 2] [--out-dir validation/results]
//
// Writes case_studies.md (tables) and case_studies.csv (every run).

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"
#include "program.h"

namespace kt = kinetune::toolbox;
namespace kv = kinetune::validation;

namespace {

struct PaperValues {
  double J;
  const char* mse;  // as printed in the paper (section 5)
  const char* mean_speed;
};

// Section 5 of the paper, for the two cases.
PaperValues Paper(const std::string& name) {
  if (name == "paper-circle") return {0.0063, "(0.027, 0.012, 0.0031)", "0.02"};
  return {0.0066, "(±0.005, 0.0072, -0.02)", "0.055"};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The paper's case studies: CFA-ABC at Table 3 settings, paper and kinetune presets"};
  kv::StudyCommandLine cli;
  kv::AddStudyOptions(app, cli, "case_studies.md and .csv");
  CLI11_PARSE(app, argc, argv);

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder out(cli.out_dir, &std::cerr);
    const kt::Grid grid = {
        {{"paper", "cfa_abc", {{"preset", std::string("paper")}},
          "faithful reading: 100 CFA iterations (every move evaluated) + 100 ABC cycles"},
         {"kinetune", "cfa_abc", {{"preset", std::string("kinetune")}},
          "enhanced preset, 23,000 evaluations (the paper design's count)"}},
        kv::PaperCases()};
    const auto& [variants, problems] = grid;
    const auto seeds = kt::SeedRange(cli.seeds);
    const auto records = kv::RunOverSeeds(grid, cli);
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream md;
    md << kt::HeaderMarkdown("Case studies 1 and 2: CFA-ABC at the paper's settings",
                             std::span<char*>(argv, argc), seeds, cli.threads);
    md << "Each design: CFA-ABC on the 189 weights of the 8-17-2 network, box [-1, 1], "
          "J = 1/(2N) sum (ex^2 + ey^2 + eth^2) (paper-preset section 5). `paper`: 20 "
          "fireflies, 100 CFA iterations with every move evaluated, then 20 food sources, "
          "100 ABC cycles (Table 3). `kinetune`: the enhanced preset at the same ~23,000 "
          "evaluations. The paper reports one J per case (0.0063, 0.0066), seed unknown.\n\n";
    kv::Table t({"preset", "case", "paper J", "median J", "q1..q3", "best", "worst",
                 "runs below paper J", "CFA-stage median J", "evaluations (median / max)",
                 "wall per design, median (s)"});
    for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
      for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
        const auto cell = kt::Cell(records, v, p);
        const kt::CellStats s = kt::Summarize(cell);
        const PaperValues pv = Paper(problems[p].name);
        int below = 0;
        std::vector<double> stage1;
        for (const kt::GridRecord* r : cell) {
          below += r->best_f < pv.J ? 1 : 0;
          if (!r->stage_best_f.empty()) stage1.push_back(r->stage_best_f.front());
        }
        t.AddRow({variants[v].label, problems[p].name, kv::Fmt(pv.J, 2), kv::Fmt(s.median, 4),
                  kv::Fmt(s.q1) + ".." + kv::Fmt(s.q3), kv::Fmt(s.min, 4), kv::Fmt(s.max, 4),
                  std::to_string(below) + " / " + std::to_string(s.count),
                  kv::Fmt(kt::Median(stage1), 4),
                  kv::Fmt(s.median_evaluations, 5) + " / " + kv::Fmt(s.max_evaluations, 5),
                  kv::Fmt(s.median_wall_s, 2)});
      }
    }
    md << t.Markdown() << "\n";

    // The median design of each cell, simulated again for the side metrics the paper reports.
    md << "## Side metrics of the median design (the run with the median J)\n\n"
          "Per-component mean squares over the horizon, max position error, position error at "
          "k = N-1, control effort mean(VR^2 + VL^2), largest wheel speed, mean linear speed. "
          "The paper's values (section 5) are printed beside; its MSE triple and its mean "
          "speeds (0.02 and 0.055 m/s for references moving at 0.1 and ~0.2 m/s) do not match "
          "its own J, so they are shown, not compared.\n\n";
    kv::Table m({"preset", "case", "seed", "J", "mse (ex, ey, eth)", "paper mse",
                 "max pos err (m)", "final pos err (m)", "effort (m^2/s^2)", "max wheel (m/s)",
                 "mean V (m/s)", "paper mean V"});
    for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
      for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
        auto cell = kt::Cell(records, v, p);
        std::sort(cell.begin(), cell.end(), [](const kt::GridRecord* a, const kt::GridRecord* b) {
          return a->best_f < b->best_f;
        });
        const kt::GridRecord* med = cell[cell.size() / 2];
        const auto* tp =
            dynamic_cast<const kt::TrackingProblem*>(problems[p].problem.get());
        const kt::TrackingMetrics x =
            kt::ComputeMetrics(*tp->cases().front().loop, med->best_x);
        m.AddRow({variants[v].label, problems[p].name, std::to_string(med->seed), kv::Fmt(x.J, 4),
                  "(" + kv::Fmt(x.mse_ex) + ", " + kv::Fmt(x.mse_ey) + ", " + kv::Fmt(x.mse_eth) +
                      ")",
                  Paper(problems[p].name).mse, kv::Fmt(x.max_pos_err), kv::Fmt(x.final_err_pos),
                  kv::Fmt(x.effort_mean_sq_wheel), kv::Fmt(x.max_wheel_speed),
                  kv::Fmt(x.mean_linear_speed), Paper(problems[p].name).mean_speed});
      }
    }
    md << m.Markdown() << "\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s on " << cli.threads
       << " worker threads.\n\n";
    md << kt::SettingsMarkdown(variants);
    out.Write("case_studies.md", md.str());
    out.Write("case_studies.csv", kt::RunsCsv(grid, records));
    std::cout << t.Markdown();
  } catch (const std::exception& e) {
    std::cerr << "case_studies: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

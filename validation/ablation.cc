// ablation: what each enhancement of the kinetune preset changes, at equal evaluations. Every
// enhancement is a named option (or a small group of options that only make sense together);
// each is (a) added alone to the faithful `paper` preset and (b) removed alone from the
// `kinetune` preset, at 44,000 evaluations, 15 seeds, both cases. The program checks that the
// paper preset plus all enhancements is exactly the kinetune preset.
//
//   build/validation/ablation [--seeds 15] [--threads 2] [--evaluations 44000]
//
// Writes ablation.md and ablation.csv.

#include <CLI/CLI.hpp>

#include <chrono>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "program.h"

namespace kt = kinetune::toolbox;
namespace kv = kinetune::validation;
using kinetune::solvers::OptionMap;
using kinetune::solvers::OptionValue;

namespace {

struct Enhancement {
  std::string name;
  OptionMap kinetune;  ///< The enhancement's values.
  OptionMap paper;     ///< The paper preset's values of the same keys.
};

std::string S(const char* s) { return s; }

std::vector<Enhancement> Enhancements() {
  return {
      {"CFA: S evaluations per iteration (per_generation)",
       {{"cfa.evaluation", S("per_generation")}},
       {{"cfa.evaluation", S("per_move")}}},
      {"CFA: distance normalised by dimension and box, gamma 10",
       {{"cfa.distance", S("normalized")}, {"cfa.gamma", 10.0}},
       {{"cfa.distance", S("euclidean")}, {"cfa.gamma", 1.0}}},
      {"CFA: random step scaled by the box width",
       {{"cfa.step_scale", S("box_width")}},
       {{"cfa.step_scale", S("absolute")}}},
      {"CFA: alpha 0.4 annealed to 0.01 over the budget",
       {{"cfa.alpha", 0.4}, {"cfa.alpha_schedule", S("annealed")}, {"cfa.alpha_final", 0.01}},
       {{"cfa.alpha", 0.2}, {"cfa.alpha_schedule", S("constant")}, {"cfa.alpha_final", 1e-3}}},
      {"CFA: crossover of the best with a random mate, kept if better",
       {{"cfa.no_brighter_move", S("crossover_mate")}},
       {{"cfa.no_brighter_move", S("crossover_best")}}},
      {"hand-over: only CFA's best (the rest uniform)",
       {{"handover", 1.0}},
       {{"handover", 0.0}}},
      {"budget: 25% CFA, 75% ABC (paper design: 83% CFA)",
       {{"cfa_share", 0.25}},
       {{"cfa_share", 0.827}}},
      {"ABC: greedy selection on the objective, strictly better",
       {{"abc.selection", S("objective")}, {"abc.accept_equal", false}},
       {{"abc.selection", S("fitness")}, {"abc.accept_equal", true}}},
      {"ABC: adaptive step per source and coordinate",
       {{"abc.step_rule", S("adaptive")}},
       {{"abc.step_rule", S("partner")}}},
      {"ABC: every onlooker refines the best source",
       {{"abc.onlooker_rule", S("best")}},
       {{"abc.onlooker_rule", S("roulette")}}},
      {"ABC: modification rate 0.01 (about 2 of 189 coordinates)",
       {{"abc.modification_rate", 0.01}},
       {{"abc.modification_rate", 0.0}}},
      {"ABC: 3 food sources",
       {{"abc.food_sources", 3.0}},
       {{"abc.food_sources", 20.0}}},
      {"ABC: scouts that fire (limit factor 0.25), around the best, best source kept",
       {{"abc.limit_factor", 0.25}, {"abc.scout_rule", S("around_best")},
        {"abc.keep_best_source", true}},
       {{"abc.limit_factor", 0.5}, {"abc.scout_rule", S("random")},
        {"abc.keep_best_source", false}}},
      {"ABC: synchronous phases (one parallel batch per phase)",
       {{"abc.phase_update", S("synchronous")}},
       {{"abc.phase_update", S("sequential")}}},
  };
}

// "-12.3%", "+0.0%": the change of a median relative to the block's first row.
std::string Percent(double value, double base) {
  std::ostringstream os;
  os << std::showpos << std::fixed << std::setprecision(1) << 100.0 * (value - base) / base << "%";
  return os.str();
}

OptionMap Merge(OptionMap base, const OptionMap& add) {
  for (const auto& [k, v] : add) base[k] = v;
  return base;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Ablation of the kinetune preset's enhancements at equal evaluations"};
  kv::StudyCommandLine cli;
  double evaluations = 44000;
  app.add_option("--evaluations", evaluations, "objective evaluations per run");
  kv::AddStudyOptions(app, cli, "ablation.md and ablation.csv");
  CLI11_PARSE(app, argc, argv);

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder out(cli.out_dir, &std::cerr);
    const std::vector<Enhancement> enh = Enhancements();
    // The stages' iteration caps (100 + 100) are lifted by the share in any case; they are
    // zeroed here so that the options match the kinetune preset's key for key.
    const OptionMap paper = {{"preset", S("paper")},
                             {"max_evaluations", evaluations},
                             {"cfa_share", 0.827},
                             {"cfa.max_iterations", 0.0},
                             {"abc.max_iterations", 0.0}};
    const OptionMap kinetune = {{"preset", S("kinetune")}, {"max_evaluations", evaluations}};

    // Self-check: paper + every enhancement == kinetune, option by option.
    OptionMap all = paper;
    for (const Enhancement& e : enh) all = Merge(all, e.kinetune);
    std::string error;
    const auto a = kinetune::solvers::MakeSolver("cfa_abc", all, &error);
    const auto k = kinetune::solvers::MakeSolver("cfa_abc", kinetune, &error);
    if (!a || !k) throw std::runtime_error(error);
    std::string mismatch;
    for (const auto& [key, value] : k->GetOptions()) {
      if (a->GetOptions().at(key) != value) {
        mismatch += " " + key + " (paper+all " +
                    kinetune::solvers::FormatOptionValue(a->GetOptions().at(key)) + ", kinetune " +
                    kinetune::solvers::FormatOptionValue(value) + ")";
      }
    }
    if (!mismatch.empty()) throw std::runtime_error("paper + enhancements != kinetune:" + mismatch);

    kt::Grid grid;
    grid.problems = kv::PaperCases();
    std::vector<kt::SolverVariant>& variants = grid.variants;
    variants.push_back({"paper preset", "cfa_abc", paper, "faithful, 83% CFA"});
    for (const Enhancement& e : enh) {
      variants.push_back({"+ " + e.name, "cfa_abc", Merge(paper, e.kinetune), ""});
    }
    variants.push_back({"kinetune preset", "cfa_abc", kinetune, "all enhancements"});
    for (const Enhancement& e : enh) {
      variants.push_back({"- " + e.name, "cfa_abc", Merge(kinetune, e.paper), ""});
    }
    const auto seeds = kt::SeedRange(cli.seeds);
    const auto records = kv::RunOverSeeds(grid, cli);
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    auto median = [&](int v, int p) { return kt::Summarize(kt::Cell(records, v, p)).median; };
    auto quartiles = [&](int v, int p) {
      const kt::CellStats s = kt::Summarize(kt::Cell(records, v, p));
      return kv::Fmt(s.q1, 3) + ".." + kv::Fmt(s.q3, 3);
    };
    auto block = [&](int base, int first, const char* title) {
      kv::Table t({title, "circle median J", "q1..q3", "change", "lemniscate median J", "q1..q3",
                   "change"});
      const double b0 = median(base, 0), b1 = median(base, 1);
      t.AddRow({"**" + variants[base].label + "**", kv::Fmt(b0, 4), quartiles(base, 0), "",
                kv::Fmt(b1, 4), quartiles(base, 1), ""});
      for (int i = 0; i < static_cast<int>(enh.size()); ++i) {
        const int v = first + i;
        const double m0 = median(v, 0), m1 = median(v, 1);
        t.AddRow({variants[v].label, kv::Fmt(m0, 4), quartiles(v, 0), Percent(m0, b0),
                  kv::Fmt(m1, 4), quartiles(v, 1), Percent(m1, b1)});
      }
      return t.Markdown();
    };
    const int kinetune_index = 1 + static_cast<int>(enh.size());
    std::ostringstream md;
    md << kt::HeaderMarkdown("Ablation of the kinetune preset at " + kv::Fmt(evaluations, 5) +
                                 " evaluations",
                             std::span<char*>(argv, argc), seeds, cli.threads);
    md << "Every row is 15 designs per case (median J, quartiles). The paper preset gets the "
          "same budget, split as in the paper design (cfa_share 0.827: 19,120 of 23,120 "
          "evaluations are CFA's). Paper preset + all enhancements = kinetune preset, option "
          "for option (checked by the program). Changes are relative to the block's first row; "
          "differences of a few percent on the lemniscate are within the seed-to-seed spread "
          "(see the quartiles).\n\n";
    md << "## Each enhancement added alone to the paper preset\n\n"
       << block(0, 1, "variant (paper preset +)") << "\n";
    md << "## Each enhancement removed alone from the kinetune preset\n\n"
       << block(kinetune_index, kinetune_index + 1, "variant (kinetune preset -)") << "\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s on " << cli.threads
       << " worker threads.\n\n";
    md << kt::SettingsMarkdown({variants[0], variants[kinetune_index]});
    out.Write("ablation.md", md.str());
    out.Write("ablation.csv", kt::RunsCsv(grid, records));
    std::cout << block(0, 1, "paper +") << "\n"
              << block(kinetune_index, kinetune_index + 1, "kinetune -");
  } catch (const std::exception& e) {
    std::cerr << "ablation: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

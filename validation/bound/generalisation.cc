// generalisation: does the toolbox's recommended design, `kinetune design general`, track
// paths it never saw better than Kanayama's law tuned on each of those paths itself?
//
// The held-out paths are a suite drawn here from a seed of its own (never a seed of the
// design's training or validation suites), over the ranges the general design is meant for: speeds
// 0.03-0.2 m/s, turning either way, turn rates up to the tips of the paper's figure-eight
// (0.95 rad/s) and curvatures up to theirs (14.2 1/m), starts up to 0.5 m and 1 rad off the
// path, horizons 60-90 s. Each path is written as a CSV file (t,x,y,theta every 0.1 s) and
// tracked as a `csv` case, on the paper's Euler model at dt = 0.5 s with the design's own
// controller structure, robot limits and objective options. On every path:
//   - `design general` with seeds 1..S (J of each; the bar compares their median);
//   - Kanayama's law with gains tuned on that path alone (CFA-ABC then Ceres, on the same
//     objective, the same robot limits);
//   - Kanayama's law tuned once on the general design's training suite;
//   - the paper's network (the paper-circle CFA-ABC design, seed 1) with its own structure;
//   - the path's open-loop bound (the best wheel speeds found for that path alone).
// And, on the paper circle, the general controller's wheel speeds and wheel-speed rate RMS
// beside the paper-preset design's.
//
//   build/validation/bound/generalisation [--seeds 3] [--paths 24] [--path-seed 20261216]
//       [--budget N] [--kanayama-budget 3000] [--out-dir validation/results]
//       [--design general|FILE] [--no-bound]
//
// --design runs another design config (a file with a "suite") in place of the built-in
// recipe, and --path-seed draws other paths: with both, a candidate recipe can be judged on
// paths of a seed of one's own without touching the held-out ones. --no-bound skips the
// paths' open-loop bounds (the table then shows "-").
//
// Writes generalisation-2hz.md and generalisation-2hz.csv (every controller on every path).

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "kinetune/models/sampled_trajectory.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/design/design.h"
#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/io/plots.h"
#include "kinetune/toolbox/io/version.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"
#include "program.h"

namespace kv = kinetune::validation;
namespace kt = kinetune::toolbox;

namespace {

kt::TrackingMetrics MetricsOf(const kt::CaseConfig& c, const std::vector<double>& x) {
  return kt::ComputeMetrics(*kt::BuildClosedLoop<double>(c), x, c.objective_terms);
}

// The bar's paths, as CSV cases in `folder`, with `base`'s structure, limits and objective.
std::vector<kt::CaseConfig> HeldOutPaths(const kt::CaseConfig& base, std::uint64_t seed,
                                         int count, const std::string& folder) {
  kt::SuiteConfig s;
  s.name = "held-out";
  s.seed = seed;
  const int per = std::max(1, count / 6);
  s.counts = {{"circle", per}, {"figure_eight", per}, {"weave", per}, {"lane_change", per},
              {"curve", std::max(1, count - 5 * per - (count >= 6 ? 1 : 0))}};
  if (count >= 6) s.counts["straight"] = 1;
  s.speed_mps = {0.03, 0.2};
  s.max_turn_rate_radps = 0.95;
  s.max_curvature_1pm = 14.2;
  s.horizon_s = {60.0, 90.0};
  s.position_offset_m = 0.5;
  s.heading_offset_rad = 1.0;
  s.base = base;
  std::filesystem::create_directories(folder);
  std::vector<kt::CaseConfig> cases;
  for (kt::CaseConfig c : kt::GenerateSuite(s)) {
    const double duration_s = (c.timing.horizon + c.timing.reference_lead + 1) * c.timing.dt_s;
    const std::string csv = folder + "/" + c.name + ".csv";
    kt::WriteFileAtomically(csv, kinetune::models::SampleAsCsv(*kt::MakeTrajectory(c.trajectory),
                                                                duration_s, 0.1));
    c.trajectory = kt::TrajectoryConfig{};
    c.trajectory.type = "csv";
    c.trajectory.csv_file = csv;
    cases.push_back(std::move(c));
  }
  return cases;
}

// budget 0: the design's own.
kt::DesignResult Design(kt::DesignConfig d, std::uint64_t seed, std::int64_t budget) {
  d.seed = seed;
  if (budget > 0) d.max_evaluations = budget;
  kt::DesignRunOptions options;
  options.open_loop_bound = false;
  return kt::RunDesign(d, options);
}

// Kanayama's law on `c`'s path, limits and objective, gains tuned on `cases`.
std::string Range(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return kv::Fmt(v.front(), 3) + ".." + kv::Fmt(v.back(), 3);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kinetune design general on held-out paths, against Kanayama tuned per path"};
  int num_seeds = 3;
  int num_paths = 24;
  std::uint64_t path_seed = 20261216;
  std::int64_t budget = 0;
  std::int64_t kanayama_budget = 3000;
  std::string out_dir = kv::DefaultResultsDir();
  std::string design_name = "general-2hz";
  bool no_bound = false;
  app.add_option("--seeds", num_seeds, "design general with seeds 1..N")->capture_default_str();
  app.add_option("--paths", num_paths, "held-out paths (>= 6: every family)")
      ->capture_default_str();
  app.add_option("--path-seed", path_seed, "seed of the held-out paths")->capture_default_str();
  app.add_option("--budget", budget, "override the general design's budget (0: its own)")
      ->capture_default_str();
  app.add_option("--kanayama-budget", kanayama_budget, "evaluations of each Kanayama tuning")
      ->capture_default_str();
  app.add_option("--out-dir", out_dir, "where generalisation-2hz.md and .csv are written")
      ->capture_default_str();
  app.add_option("--design", design_name, "the design: a preset name or a design file with a suite")
      ->capture_default_str();
  app.add_flag("--no-bound", no_bound, "skip the held-out paths' open-loop bounds");
  CLI11_PARSE(app, argc, argv);
  if (num_seeds < 1 || num_paths < 1 || budget < 0 || kanayama_budget < 1) {
    std::cerr << "generalisation: --seeds, --paths and --kanayama-budget must be >= 1, --budget "
                 ">= 0\n";
    return 2;
  }

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder out(out_dir, &std::cerr);
    const kt::DesignConfig general = kt::LoadDesignConfig(design_name);
    // The structure, limits and objective of the held-out cases: the suite's base case, or
    // (a design of listed cases) its first case's.
    const kt::CaseConfig base =
        general.suite ? general.suite->base : general.cases.front().config;
    const std::string paths_dir =
        (std::filesystem::temp_directory_path() /
         ("kinetune-held-out-" + std::to_string(path_seed))).string();
    const std::vector<kt::CaseConfig> paths = HeldOutPaths(base, path_seed, num_paths, paths_dir);

    // The general designs, their training and validation J.
    std::vector<kt::DesignResult> designs;
    kv::Table seeds_table({"seed", "training J (mean of " + std::to_string(general.cases.size()) +
                                       ")",
                           "validation J (mean of " +
                               std::to_string(general.validation_cases.size()) + ")",
                           "evaluations", "wall time (s)"});
    for (int seed = 1; seed <= num_seeds; ++seed) {
      std::cerr << "generalisation: design general, seed " << seed << "\n";
      designs.push_back(Design(general, seed, budget));
      const kt::DesignResult& r = designs.back();
      double validation = 0;
      for (const auto& c : general.validation_cases) {
        validation += MetricsOf(c, r.summary.best_x).J / general.validation_cases.size();
      }
      seeds_table.AddRow({std::to_string(seed), kv::Fmt(r.J, 4), kv::Fmt(validation, 4),
                          std::to_string(r.summary.evaluations),
                          kv::Fmt(r.summary.wall_time_s, 3)});
    }

    std::cerr << "generalisation: Kanayama on the training suite, the paper's network\n";
    std::vector<kt::CaseConfig> training;
    for (const auto& c : general.cases) training.push_back(c.config);
    const kt::DesignResult kanayama_suite =
        Design(kt::KanayamaTuningDesign(training, 4 * kanayama_budget), 1, 0);
    const kt::DesignResult paper = Design(kt::PresetDesign("paper-circle-cfa-abc"), 1, 0);

    std::ostringstream csv;
    csv << "path,controller,seed,J,objective,max_wheel_speed,wheel_rate_rms\n";
    const auto record = [&csv](const std::string& path, const std::string& controller, int seed,
                               const kt::TrackingMetrics& m) {
      char line[512];
      std::snprintf(line, sizeof line, "%s,%s,%d,%.17g,%.17g,%.17g,%.17g\n", path.c_str(),
                    controller.c_str(), seed, m.J, m.objective, m.max_wheel_speed,
                    m.wheel_rate_rms);
      csv << line;
    };
    kv::Table table({"held-out path", "general: median J", "seeds", "Kanayama tuned on the path",
                     "general / Kanayama", "Kanayama tuned on the suite", "paper network",
                     "open-loop bound"});
    int wins = 0;
    std::vector<double> ratios;
    std::ostringstream dat;  // the figure's data: path, general (median), Kanayama, bound
    dat << "# path general_median_J kanayama_per_path_J open_loop_bound\n";
    for (const kt::CaseConfig& path : paths) {
      std::cerr << "generalisation: " << path.name << "\n";
      std::vector<double> j;
      for (std::size_t s = 0; s < designs.size(); ++s) {
        const kt::TrackingMetrics m = MetricsOf(path, designs[s].summary.best_x);
        j.push_back(m.J);
        record(path.name, "general", static_cast<int>(s + 1), m);
      }
      kt::DesignConfig tuned = kt::KanayamaTuningDesign({path}, kanayama_budget);
      kt::DesignRunOptions with_bound;
      with_bound.open_loop_bound = !no_bound;
      const kt::DesignResult k = [&] {
        tuned.seed = 1;
        return kt::RunDesign(tuned, with_bound);
      }();
      const kt::CaseConfig kanayama_case = tuned.cases.front().config;
      const kt::TrackingMetrics mk = MetricsOf(kanayama_case, k.summary.best_x);
      record(path.name, "kanayama-per-path", 1, mk);
      const kt::TrackingMetrics ms = MetricsOf(kanayama_case, kanayama_suite.summary.best_x);
      record(path.name, "kanayama-suite", 1, ms);
      kt::CaseConfig paper_case = path;
      paper_case.controller = kt::PresetCase("paper-circle").controller;
      const kt::TrackingMetrics mp = MetricsOf(paper_case, paper.summary.best_x);
      record(path.name, "paper-network", 1, mp);
      const double median = kt::Median(j);
      wins += median < mk.J;
      ratios.push_back(median / mk.J);
      const std::optional<double> bound = k.cases.front().open_loop_bound;
      dat << path.name << " " << kv::Format(median, "%.17g") << " " << kv::Format(mk.J, "%.17g")
          << " " << (bound ? kv::Format(*bound, "%.17g") : "nan") << "\n";
      table.AddRow({path.name, kv::Fmt(median, 4), Range(j), kv::Fmt(mk.J, 4),
                    kv::Fmt(median / mk.J, 3), kv::Fmt(ms.J, 4), kv::Fmt(mp.J, 4),
                    bound ? kv::Fmt(*bound, 4) : "-"});
    }

    // The paper circle under the general design's structure and limits.
    kt::CaseConfig circle = base;
    const kt::CaseConfig paper_circle = kt::PresetCase("paper-circle");
    circle.name = "paper-circle";
    circle.trajectory = paper_circle.trajectory;
    circle.timing = paper_circle.timing;
    circle.initial_pose = paper_circle.initial_pose;
    kv::Table circle_table({"controller", "J", "max wheel speed (m/s)",
                            "wheel-speed rate RMS (m/s)"});
    const kt::TrackingMetrics paper_m = MetricsOf(paper_circle, paper.summary.best_x);
    circle_table.AddRow({"paper preset (CFA-ABC, seed 1)", kv::Fmt(paper_m.J, 4),
                         kv::Fmt(paper_m.max_wheel_speed, 3), kv::Fmt(paper_m.wheel_rate_rms, 3)});
    for (std::size_t s = 0; s < designs.size(); ++s) {
      const kt::TrackingMetrics m = MetricsOf(circle, designs[s].summary.best_x);
      circle_table.AddRow({"general, seed " + std::to_string(s + 1), kv::Fmt(m.J, 4),
                           kv::Fmt(m.max_wheel_speed, 3), kv::Fmt(m.wheel_rate_rms, 3)});
    }
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream md;
    std::string command;
    for (int i = 0; i < argc; ++i) {
      command += (i ? " " : "") + (i ? std::string(argv[i])
                                     : std::filesystem::path(argv[0]).filename().string());
    }
    md << "# Generalisation: `kinetune design general` on held-out paths\n\n"
       << "- kinetune version: " << kinetune::kVersion << "\n- command: `" << command << "`\n"
       << "- designs: `general` with seeds 1.." << num_seeds
       << " (its own solver settings: CFA-ABC then Ceres, parallel evaluation); results do not "
          "depend on the thread count\n"
       << "- wall times are of this machine, shared with other jobs: indicative only\n\n";
    md << "The recommended design (`kinetune show-design general` prints its config) is run "
          "with seeds 1.." << num_seeds << ". Its training suite has " << general.cases.size()
       << " cases and its validation suite " << general.validation_cases.size()
       << "; the " << paths.size() << " held-out paths below come from another seed ("
       << path_seed << "), are tracked as CSV files (t, x, y, theta every 0.1 s) on the "
          "paper's Euler model at dt = 0.5 s, with the design's controller structure, robot "
          "limits and objective options. J is eq. 38 (the tracking error alone, whatever the "
          "objective adds). Kanayama's gains are tuned on each path alone (CFA-ABC then Ceres, "
       << kanayama_budget << " evaluations, the same objective and limits), and once on the "
          "general design's training suite. The paper network is the paper-preset CFA-ABC "
          "design of the paper circle (seed 1), with its own structure. The open-loop bound is "
          "the best wheel-speed sequence found for the path (a local optimum: a controller can "
          "score below it from a hard start).\n\n";
    md << "## The general designs\n\n" << seeds_table.Markdown() << "\n";
    md << "## Held-out paths\n\n" << table.Markdown() << "\n";
    md << "The median over seeds of `design general` scores a lower J than Kanayama tuned on "
          "the path itself on **" << wins << " of " << paths.size()
       << "** held-out paths; the median over paths of the ratio general / Kanayama is "
       << kv::Fmt(kt::Median(ratios), 3) << ".\n\n";
    md << "![J on every held-out path: general against Kanayama tuned on the path]"
          "(generalisation-2hz.png)\n\n";
    md << "## The paper circle: wheel speeds\n\n" << circle_table.Markdown() << "\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s.\n";
    out.Write("generalisation-2hz.md", md.str());
    out.Write("generalisation-2hz.csv", csv.str());
    out.Write("generalisation-paths.dat", dat.str());
    std::string script;
    for (const char* terminal : {"pngcairo size 900,650", "svg size 900,650"}) {
      const std::string file =
          std::string("generalisation-2hz.") + (terminal[0] == 'p' ? "png" : "svg");
      script += std::string("set terminal ") + terminal + "\nset output '" + file +
                "'\nset logscale xy\nset grid\nset key left top noenhanced\n"
                "set title 'Held-out paths: design general (median of seeds) vs Kanayama "
                "tuned on each path' noenhanced\n"
                "set xlabel 'J, Kanayama tuned on the path'\n"
                "set ylabel 'J, design general'\n"
                "plot x title 'equal J' dt 2 lc 'gray', "
                "'generalisation-paths.dat' using 3:2 with points pt 7 ps 1.3 lc 'blue' "
                "title 'one held-out path (below the line: general wins)'\nunset output\n";
    }
    const kt::PlotResult plot =
        kt::RunPlotScript(out.folder(), "generalisation-2hz.gp", script,
                          {"generalisation-2hz.png", "generalisation-2hz.svg"},
                          {"general vs Kanayama", "general vs Kanayama (SVG)"});
    if (!plot.warning.empty()) std::cerr << "generalisation: " << plot.warning << "\n";
    std::cout << table.Markdown() << "\nwins " << wins << " / " << paths.size() << "\n"
              << circle_table.Markdown();
  } catch (const std::exception& e) {
    std::cerr << "generalisation: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

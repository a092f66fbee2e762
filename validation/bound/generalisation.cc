// generalisation: does a controller designed on a set of cases (the paper's two paths, each
// from three initial poses: the weighted multi-case TrackingProblem) track paths and poses that
// no design saw better than one designed on the paper's circle alone? Both are designed by the
// same solver with the same budget and seeds; both are then evaluated (J, eq. 38) on unseen
// cases: the s-curve CSV path, a wider circle, a larger and slower lemniscate, and the paper's
// paths from other initial poses.
//
//   build/validation/bound/generalisation [--seeds 5] [--threads 2] [--evaluations 23000]
//       [--ceres-iterations 300] [--out-dir validation/results]
//
// Writes generalisation.md and generalisation.csv (every design on every case).

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <sstream>

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"
#include "program.h"

namespace kv = kinetune::validation;
namespace kt = kinetune::toolbox;

namespace {

kt::CaseConfig WithPose(kt::CaseConfig c, const std::string& name, double dx, double dy,
                        double dtheta) {
  c.name = name;
  c.initial_pose.x += dx;
  c.initial_pose.y += dy;
  c.initial_pose.theta += dtheta;
  return c;
}

// The training set: each paper path from its own pose and two others.
std::vector<kt::CaseConfig> TrainingSet() {
  std::vector<kt::CaseConfig> set;
  for (const std::string preset : {"paper-circle", "paper-lemniscate"}) {
    const kt::CaseConfig base = kt::PresetCase(preset);
    set.push_back(base);
    set.push_back(WithPose(base, preset + " pose +", 0.2, -0.2, 0.4));
    set.push_back(WithPose(base, preset + " pose -", -0.2, 0.2, -0.4));
  }
  return set;
}

// Cases no design saw. The s-curve is the CSV path of examples/cases (0.1 m/s, like the
// paper's paths), here with the paper's network, the Euler integrator and dt = 0.5 s.
std::vector<kt::CaseConfig> UnseenCases(const std::string& s_curve_csv) {
  std::vector<kt::CaseConfig> cases;
  const kt::CaseConfig circle = kt::PresetCase("paper-circle");
  const kt::CaseConfig lemniscate = kt::PresetCase("paper-lemniscate");
  cases.push_back(WithPose(circle, "circle, pose (-0.3, +0.2, +0.8)", -0.3, 0.2, 0.8));
  cases.push_back(WithPose(circle, "circle, pose (+0.3, -0.3, -0.6)", 0.3, -0.3, -0.6));
  cases.push_back(WithPose(lemniscate, "lemniscate, pose (+0.3, +0.2, -0.7)", 0.3, 0.2, -0.7));
  kt::CaseConfig wide = circle;
  wide.name = "circle r = 1.5 m, 0.08 rad/s";
  wide.trajectory.circle.radius_m = 1.5;
  wide.trajectory.circle.angular_rate_radps = 0.08;
  wide.initial_pose = {1.6, -0.5, std::numbers::pi / 2};
  cases.push_back(wide);
  kt::CaseConfig big = lemniscate;
  big.name = "lemniscate 1.0 x 1.3 m, period 60 s";
  big.trajectory.lemniscate.amplitude_x_m = 1.0;
  big.trajectory.lemniscate.amplitude_y_m = 1.3;
  big.trajectory.lemniscate.center_x_m = 1.0;
  big.trajectory.lemniscate.period_s = 60.0;
  big.timing.horizon = 110;
  big.initial_pose = {0.95, -0.02, std::numbers::pi / 2};
  cases.push_back(big);
  kt::CaseConfig s = circle;
  s.name = "s-curve (CSV)";
  s.trajectory.type = "csv";
  s.trajectory.csv_file = s_curve_csv;
  s.timing.horizon = 110;
  s.initial_pose = {-0.1, 0.1, 0.0};
  cases.push_back(s);
  return cases;
}

std::shared_ptr<const kt::TrackingProblem> ProblemOf(const std::vector<kt::CaseConfig>& configs) {
  std::vector<kt::TrackingCase> cases;
  for (const kt::CaseConfig& c : configs) {
    cases.push_back({c.name, kt::BuildClosedLoop<double>(c), 1.0});
  }
  return std::make_shared<kt::TrackingProblem>(std::move(cases));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A controller designed on a set of cases against one designed on the circle"};
  int num_seeds = 5;
  int threads = 2;
  double evaluations = 23000;
  double ceres_iterations = 300;
  std::string out_dir = kv::DefaultResultsDir();
  std::string s_curve = std::string(KINETUNE_SOURCE_DIR) + "/examples/cases/s-curve.csv";
  app.add_option("--seeds", num_seeds, "seeds 1..N per design")->capture_default_str();
  app.add_option("--threads", threads, "worker threads (designs in parallel)")->capture_default_str();
  app.add_option("--evaluations", evaluations, "CFA-ABC evaluations of each design")
      ->capture_default_str();
  app.add_option("--ceres-iterations", ceres_iterations, "Ceres iterations after CFA-ABC")
      ->capture_default_str();
  app.add_option("--s-curve", s_curve, "the s-curve CSV path")->capture_default_str();
  app.add_option("--out-dir", out_dir, "where generalisation.md and .csv are written")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (num_seeds < 1 || threads < 1 || evaluations < 1 || ceres_iterations < 1) {
    std::cerr << "generalisation: --seeds, --threads, --evaluations and --ceres-iterations must "
                 "be >= 1\n";
    return 2;
  }

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const kt::ResultsFolder out(out_dir, &std::cerr);
    const std::vector<kt::CaseConfig> training = TrainingSet();
    const std::vector<kt::CaseConfig> unseen = UnseenCases(s_curve);
    const kt::Grid grid = {
        {{"cfa_abc_then_ceres", "cfa_abc_then_ceres",
          {{"preset", std::string("kinetune")},
           {"cfa_abc.max_evaluations", evaluations},
           {"ceres.max_iterations", ceres_iterations}},
          "CFA-ABC kinetune, then Ceres from its best"}},
        {{"circle alone", ProblemOf({kt::PresetCase("paper-circle")})},
         {"set of 6 cases", ProblemOf(training)}}};
    const auto& [variants, designs] = grid;
    const auto seeds = kt::SeedRange(num_seeds);
    const auto records =
        kt::RunGrid(grid, kt::GridRuns(grid, seeds), {.threads = threads, .progress = &std::cerr});

    // Every design on every case, training and unseen.
    std::vector<std::pair<kt::CaseConfig, bool>> all;
    for (const auto& c : training) all.push_back({c, true});
    for (const auto& c : unseen) all.push_back({c, false});
    std::ostringstream csv;
    csv << "design,seed,case,seen_by_set,J\n";
    kv::Table t({"case", "seen by", "circle alone: median J", "best..worst",
                 "set: median J", "best..worst", "set / circle (medians)"});
    int set_wins_unseen = 0;
    for (const auto& [config, in_set] : all) {
      const kt::TrackingProblem problem(config);
      std::vector<double> j[2];
      for (int d = 0; d < 2; ++d) {
        for (const kt::GridRecord* r : kt::Cell(records, 0, d)) {
          const double J = r->ok ? problem.Evaluate(r->best_x) : INFINITY;
          j[d].push_back(J);
          char line[256];
          std::snprintf(line, sizeof(line), "%s,%llu,%s,%d,%.17g\n", designs[d].name.c_str(),
                        static_cast<unsigned long long>(r->seed), config.name.c_str(),
                        in_set ? 1 : 0, J);
          csv << line;
        }
      }
      const double m0 = kt::Median(j[0]);
      const double m1 = kt::Median(j[1]);
      if (!in_set && m1 < m0) ++set_wins_unseen;
      auto range = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return kv::Fmt(v.front(), 4) + ".." + kv::Fmt(v.back(), 4);
      };
      const std::string seen = config.name == "paper-circle" ? "both" : (in_set ? "set" : "neither");
      t.AddRow({config.name, seen, kv::Fmt(m0, 4), range(j[0]), kv::Fmt(m1, 4), range(j[1]),
                kv::Fmt(m1 / m0, 3)});
    }
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream md;
    md << kt::HeaderMarkdown("Generalisation: designed on a set of cases vs on the circle alone",
                             std::span<char*>(argv, argc), seeds, threads);
    md << "Two designs of the paper's network (189 weights) by the same solver, budget and "
          "seeds: on `paper-circle` alone, and on a set of 6 cases (the paper's circle and "
          "lemniscate, each from its own initial pose and from poses shifted by (+0.2 m, "
          "-0.2 m, +0.4 rad) and (-0.2 m, +0.2 m, -0.4 rad); J of the set = the mean of the six "
          "J, the toolbox's weighted multi-case TrackingProblem with weights 1). Each design is "
          "then evaluated on every case below; `neither` marks paths and poses no design saw. "
          "J is eq. 38 on each case's own horizon (Euler, dt = 0.5 s).\n\n";
    md << t.Markdown() << "\n";
    md << "On the " << unseen.size() << " unseen cases the set-designed controller has the lower "
       << "median J on " << set_wins_unseen << ".\n\n";
    md << "Program wall time: " << kv::Fmt(total_s, 3) << " s.\n\n";
    md << kt::SettingsMarkdown(variants);
    out.Write("generalisation.md", md.str());
    out.Write("generalisation.csv", csv.str());
    std::cout << t.Markdown();
  } catch (const std::exception& e) {
    std::cerr << "generalisation: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

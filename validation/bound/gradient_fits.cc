// Gradient-based fits of the paper's 189 weights (issue 4), from a few seeds, beside CFA-ABC at
// the paper's budget and the open-loop lower bound: J, gap to the bound, evaluations, wall time.
//
//   build/validation/bound/gradient_fits [--case NAME]... [--seeds 3] [--starts 8]
//       [--start-scale 0.1] [--max-iterations 300] [--bound-starts 8] [--out validation/results]
// Writes gradient-fits.md and gradient-fits.csv (one row per run).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/case_config.h"
#include "kinetune/toolbox/open_loop_bound.h"
#include "kinetune/toolbox/tracking_problem.h"

namespace {

struct Spec {
  std::string label;
  std::string solver;
  kinetune::solvers::OptionMap options;
};

// "converged 1, stalled 0": the local runs' own ends, summed over stages (a multi-start or a
// composite reports its own termination, not each local run's).
std::string LocalEnds(const kinetune::solvers::Summary& s) {
  std::int64_t converged = 0;
  std::int64_t stalled = 0;
  auto ends_with = [](const std::string& a, const std::string& b) {
    return a.size() >= b.size() && a.compare(a.size() - b.size(), b.size(), b) == 0;
  };
  bool local = false;
  for (const auto& [key, count] : s.counters) {
    if (ends_with(key, "converged")) converged += count, local = true;
    if (ends_with(key, "stalled")) stalled += count, local = true;
  }
  if (!local) return "-";
  return "converged " + std::to_string(converged) + ", stalled " + std::to_string(stalled);
}

std::string Format(double v, const char* fmt = "%.6g") {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), fmt, v);
  return buffer;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Ceres and Ipopt fits of the paper's network, against CFA-ABC and the bound"};
  std::vector<std::string> cases = {"paper-circle", "paper-lemniscate"};
  int seeds = 3;
  int starts = 8;
  double start_scale = 0.1;
  int max_iterations = 300;
  int bound_starts = 8;
  std::string out_dir = KINETUNE_VALIDATION_RESULTS_DIR;
  app.add_option("--case", cases, "preset name or case JSON (repeatable)");
  app.add_option("--seeds", seeds, "seeds per single-start solver")->capture_default_str();
  app.add_option("--starts", starts, "starts of the multi-start runs")->capture_default_str();
  app.add_option("--start-scale", start_scale, "sampled weights in [-scale, scale]")
      ->capture_default_str();
  app.add_option("--max-iterations", max_iterations, "per local run")->capture_default_str();
  app.add_option("--bound-starts", bound_starts, "starts of the open-loop bound")
      ->capture_default_str();
  app.add_option("--out", out_dir, "folder for the table and the CSV")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const double iters = max_iterations;
  std::vector<Spec> specs;
  for (int s = 1; s <= seeds; ++s) {
    const double seed = s;
    specs.push_back({"cfa_abc (paper preset)", "cfa_abc", {{"seed", seed}, {"parallel", false}}});
    specs.push_back({"ceres (LM; dense QR)", "ceres",
                     {{"seed", seed}, {"start_scale", start_scale}, {"max_iterations", iters}}});
    specs.push_back({"ipopt (L-BFGS)", "ipopt",
                     {{"seed", seed}, {"start_scale", start_scale}, {"max_iterations", 3 * iters}}});
    specs.push_back({"cfa_abc_then_ceres", "cfa_abc_then_ceres",
                     {{"seed", seed}, {"parallel", false}, {"ceres.max_iterations", iters}}});
  }
  specs.push_back({"ceres multi-start " + std::to_string(starts), "ceres",
                   {{"seed", 1.0},
                    {"start_scale", start_scale},
                    {"max_iterations", iters},
                    {"starts", static_cast<double>(starts)}}});

  std::filesystem::create_directories(out_dir);
  std::ofstream table(std::filesystem::path(out_dir) / "gradient-fits.md");
  std::ofstream csv(std::filesystem::path(out_dir) / "gradient-fits.csv");
  table << "# Gradient-based fits of the paper's network\n\nEuler preset cases, 189 weights in "
           "[-1, 1]. Local runs start from weights uniform in [-"
        << start_scale << ", " << start_scale << "] (seeded), at most " << max_iterations
        << " Ceres iterations (3x for Ipopt); cfa_abc at the paper's budget (100 CFA + 100 ABC "
           "iterations); cfa_abc_then_ceres = that, then Ceres from its best. The bound is the "
           "open-loop lower bound (`bound`, "
        << bound_starts << " starts). Single-threaded runs.\n\nCommand: `";
  for (int i = 0; i < argc; ++i) table << (i ? " " : "") << argv[i];
  table << "`\n\n| case | solver | seed | J | J / bound | evaluations | wall time (s) | "
           "termination | local runs |\n|---|---|---|---|---|---|---|---|---|\n";
  csv << "case,solver,seed,J,bound,evaluations,wall_time_s,termination,message\n";
  for (const std::string& name : cases) {
    const kinetune::toolbox::CaseConfig config = kinetune::toolbox::LoadCaseConfig(name);
    kinetune::toolbox::OpenLoopBoundOptions bo;
    bo.starts = bound_starts;
    const double bound = kinetune::toolbox::ComputeOpenLoopBound(config, bo).J;
    std::cout << config.name << ": open-loop bound " << Format(bound) << "\n";
    table << "| " << config.name << " | open-loop bound | - | " << Format(bound)
          << " | 1 | - | - | - | - |\n";
    const kinetune::toolbox::TrackingProblem problem(config);
    for (const Spec& spec : specs) {
      std::string error;
      auto solver = kinetune::solvers::MakeSolver(spec.solver, spec.options, &error);
      if (!solver) {
        std::cerr << spec.label << ": " << error << "\n";
        return 1;
      }
      const kinetune::solvers::Summary s = solver->Minimize(problem);
      const std::string termination(kinetune::solvers::TerminationReasonName(s.termination));
      table << "| " << config.name << " | " << spec.label << " | " << s.seed << " | "
            << Format(s.best_f) << " | " << Format(s.best_f / bound, "%.3f") << " | "
            << s.evaluations << " | " << Format(s.wall_time_s, "%.2f") << " | " << termination
            << " | " << LocalEnds(s) << " |\n";
      std::string message = s.message;
      std::replace(message.begin(), message.end(), ',', ';');
      csv << config.name << "," << spec.label << "," << s.seed << "," << Format(s.best_f, "%.17g")
          << "," << Format(bound, "%.17g") << "," << s.evaluations << "," << s.wall_time_s << ","
          << termination << "," << message << "\n";
      std::cout << "  " << spec.label << " seed " << s.seed << ": J " << Format(s.best_f) << " ("
                << Format(s.best_f / bound, "%.3f") << " x bound), " << s.evaluations
                << " evaluations, " << Format(s.wall_time_s, "%.2f") << " s\n";
    }
  }
  return 0;
}

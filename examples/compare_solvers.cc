// Swapping solvers over one decision vector: the paper's circle case as a solvers::Problem
// (189 weights in [-1, 1], J of eq. 38), minimised by several registered solvers with the same
// seed and the same evaluation budget. Solvers never see the robot: any Problem would do.
//
//   compare_solvers [BUDGET] [SEED] [CASE]
//
// BUDGET defaults to 5000 objective evaluations (a ceiling for every solver),
// SEED to 1, CASE to paper-circle. Solvers of optional components (Ceres, Ipopt, pagmo) that
// were not built are skipped.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

int main(int argc, char** argv) {
  using namespace kinetune;
  const long long budget = argc > 1 ? std::atoll(argv[1]) : 5000;
  const long long seed = argc > 2 ? std::atoll(argv[2]) : 1;
  const std::string case_name = argc > 3 ? argv[3] : "paper-circle";
  if (budget < 1 || seed < 0) {
    std::cerr << "error: BUDGET must be >= 1 and SEED >= 0\n";
    return 2;
  }
  try {
    const toolbox::TrackingProblem problem(toolbox::PresetCase(case_name));

    // Each entry: a registry name and its options, as a study file would give them.
    const std::vector<std::pair<std::string, solvers::OptionMap>> candidates = {
        {"cfa_abc", {{"preset", std::string("paper")}}},
        {"cfa_abc", {{"preset", std::string("kinetune")}}},
        {"firefly", {}},
        {"abc", {}},
        {"ceres", {}},
        {"ipopt", {}},
        {"cfa_abc_then_ceres", {{"preset", std::string("kinetune")}}},
        {"pagmo_cmaes", {}},
    };
    const std::vector<std::string> registered = solvers::SolverNames();

    std::printf("%s, %d weights, budget %lld evaluations, seed %lld\n\n", case_name.c_str(),
                problem.Dimension(), budget, seed);
    std::printf("%-20s %-9s %12s %11s %9s  %s\n", "solver", "preset", "J", "evaluations",
                "wall (s)", "termination");
    for (auto [name, options] : candidates) {
      if (std::find(registered.begin(), registered.end(), name) == registered.end()) continue;
      options["seed"] = static_cast<double>(seed);
      options["max_evaluations"] = static_cast<double>(budget);
      std::string error;
      const std::unique_ptr<solvers::Solver> solver = solvers::MakeSolver(name, options, &error);
      if (!solver) {
        std::cerr << "error: " << name << ": " << error << "\n";
        return 2;
      }
      const solvers::Summary s = solver->Minimize(problem);
      const auto preset = options.find("preset");
      std::printf("%-20s %-9s %12.6g %11lld %9.3f  %s\n", name.c_str(),
                  preset == options.end() ? "-" : std::get<std::string>(preset->second).c_str(),
                  s.best_f, static_cast<long long>(s.evaluations), s.wall_time_s,
                  std::string(solvers::TerminationReasonName(s.termination)).c_str());
      if (!s.Ok()) return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

// Case study 1 of the paper: design the neural kinematic controller (eq. 23-26) that tracks
// the circle xr = cos(t/10), yr = sin(t/10) from q0 = (1.1, -0.5, pi/2), with the paper's
// CFA-ABC at Table 3 settings (100 CFA + 100 ABC iterations, about 23,000 evaluations).
// The paper reports J = 0.0063 (eq. 38).
//
//   design_paper_circle [OUTPUT_DIR] [BUDGET]
//
// OUTPUT_DIR defaults to out/example-paper-circle (replaced if it is an earlier design);
// BUDGET (objective evaluations, 0 = the solver's own stopping rules) defaults to 0.

#include <cstdlib>
#include <iostream>
#include <string>

#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/design.h"
#include "kinetune/toolbox/design_output.h"

int main(int argc, char** argv) {
  using namespace kinetune;
  const std::string output = argc > 1 ? argv[1] : "out/example-paper-circle";
  const long long budget = argc > 2 ? std::atoll(argv[2]) : 0;

  try {
    // 1. The case: a built-in preset (or toolbox::LoadCaseConfig("my-case.json")).
    toolbox::DesignConfig design;
    design.name = "example-paper-circle";
    design.cases = {{toolbox::PresetCase("paper-circle"), 1.0}};

    // 2. The solver, by registry name, with its options as key/value pairs. Swap "cfa_abc"
    //    for "firefly", "cfa" or "abc", or the preset for "kinetune" (the enhanced CFA-ABC).
    design.solver = "cfa_abc";
    design.solver_options = {{"preset", std::string("paper")}};
    design.seed = 1;
    if (budget > 0) design.max_evaluations = budget;

    // 3. Run, with a progress line on stderr.
    toolbox::DesignRunOptions run;
    run.progress = &std::cerr;
    const toolbox::DesignResult result = toolbox::RunDesign(design, run);
    std::cout << result.summary.FullReport() << "\n";
    if (!result.Ok()) return 1;
    std::cout << "J = " << result.J << " (paper: 0.0063)\n";

    // 4. Write controller.json, the time series, the history, report.md and the figures.
    toolbox::DesignOutputOptions write;
    write.force = true;
    const toolbox::DesignOutputSummary out = toolbox::WriteDesignOutput(result, output, write);
    for (const std::string& w : out.warnings) std::cerr << "warning: " << w << "\n";
    std::cout << "wrote " << out.folder << "/report.md\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

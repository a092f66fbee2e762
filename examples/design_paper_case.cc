// The paper's case studies: design the neural kinematic controller (eq. 23-26) with the
// paper's CFA-ABC at Table 3 settings (100 CFA + 100 ABC iterations, about 23,000
// evaluations), and write the design folder (controller, time series, report, figures).
//   case study 1, circle:     xr = cos(t/10), yr = sin(t/10) from q0 = (1.1, -0.5, pi/2);
//                             the paper reports J = 0.0063 (eq. 38)
//   case study 2, lemniscate: xr = 0.75 + 0.75 sin(2 pi t/50), yr = sin(4 pi t/50) from
//                             q0 = (0.7, -0.02, pi/2); the paper reports J = 0.0066
//
//   design_paper_case [circle|lemniscate] [OUTPUT_DIR] [BUDGET]
//
// The case defaults to circle; OUTPUT_DIR to out/example-paper-<case> (replaced if it is an
// earlier design); BUDGET (objective evaluations, 0 = the solver's own stopping rules) to 0.

#include <cstdlib>
#include <iostream>
#include <string>

#include "kinetune/toolbox/design/design.h"
#include "kinetune/toolbox/design/design_output.h"

int main(int argc, char** argv) {
  using namespace kinetune;
  const std::string which = argc > 1 ? argv[1] : "circle";
  if (which != "circle" && which != "lemniscate") {
    std::cerr << "error: case '" << which << "'; allowed: circle, lemniscate\n";
    return 2;
  }
  const std::string output = argc > 2 ? argv[2] : "out/example-paper-" + which;
  const long long budget = argc > 3 ? std::atoll(argv[3]) : 0;
  const double paper_j = which == "circle" ? 0.0063 : 0.0066;

  try {
    // 1. The case: a built-in preset (or toolbox::LoadCaseConfig("my-case.json")).
    toolbox::DesignConfig design;
    design.name = "example-paper-" + which;
    design.cases = {{toolbox::PresetCase("paper-" + which), 1.0}};

    // 2. The solver, by registry name, with its options as key/value pairs. Swap "cfa_abc"
    //    for "firefly", "cfa" or "abc", or the preset for "kinetune" (the enhanced CFA-ABC).
    design.solver = "cfa_abc";
    design.solver_options = {{"preset", std::string("paper")}};
    design.seed = 1;
    if (budget > 0) design.max_evaluations = budget;

    // 3. Run, with a progress line on stderr. The result also holds the case's open-loop
    //    bound (when Ceres or Ipopt is linked): no controller can score below it.
    toolbox::DesignRunOptions run;
    run.progress = &std::cerr;
    const toolbox::DesignResult result = toolbox::RunDesign(design, run);
    std::cout << result.summary.FullReport() << "\n";
    if (!result.Ok()) return 1;
    std::cout << "J = " << result.J << " (paper: " << paper_j << ")";
    if (result.open_loop_bound) std::cout << ", open-loop bound " << *result.open_loop_bound;
    std::cout << "\n";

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

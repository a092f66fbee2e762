#include <cstdio>
#include <vector>
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "kinetune/toolbox/io/version.h"
int main() {
  kinetune::toolbox::TrackingProblem p(kinetune::toolbox::PresetCase("paper-circle"));
  const double j = p.Evaluate(std::vector<double>(189, 0.0));
  std::printf("kinetune %s: J(0) = %.6f\n", kinetune::kVersion, j);
  return j > 2.86 && j < 2.87 ? 0 : 1;  // the zero controller's closed form, 2.867688
}

// The whole paper design (CFA-ABC, paper preset, Table 3: 20 fireflies, 20 food sources,
// 100 CFA + 100 ABC iterations, every firefly move evaluated: about 23,000 evaluations) for
// each paper case, serial and with the population evaluated on 2 threads. Target: < 0.5 s wall
// per design on one core. Prints the median and the best of R repetitions (timing on shared
// machines is noisy), and checks that the 2-thread run gives the serial run's J bit for bit.
// Then the throughput of independent designs (seeds 1 and 2, as a study or a validation
// program runs them): both one after the other on one core, and both at once on 2 threads.
//
//   design_bench [REPETITIONS=5] [PRESET=paper]

#include <algorithm>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "kinetune/toolbox/design/design.h"

namespace {

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Timing {
  double median_cpu_s = 0;  // CPU time of the process (all threads): contention-free cost
  double median_s = 0;
  double best_s = 0;
  long long evaluations = 0;
  double J = 0;
};

kinetune::toolbox::DesignConfig SerialDesign(const std::string& case_name,
                                             const std::string& preset, int seed) {
  using namespace kinetune;
  toolbox::DesignConfig design;
  design.name = case_name + "-bench";
  design.cases = {{toolbox::PresetCase(case_name), 1.0}};
  design.solver = "cfa_abc";
  design.solver_options = {{"preset", preset}, {"parallel", false}};
  design.seed = seed;
  return design;
}

// Median wall time of two independent serial designs (seeds 1, 2), run one after the other
// (concurrent = false) or on two threads at once.
double MeasurePair(const std::string& case_name, const std::string& preset, bool concurrent,
                   int repetitions) {
  const auto first = SerialDesign(case_name, preset, 1);
  const auto second = SerialDesign(case_name, preset, 2);
  std::vector<double> walls;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = std::chrono::steady_clock::now();
    if (concurrent) {
      std::thread other([&] { kinetune::toolbox::RunDesign(second); });
      kinetune::toolbox::RunDesign(first);
      other.join();
    } else {
      kinetune::toolbox::RunDesign(first);
      kinetune::toolbox::RunDesign(second);
    }
    walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                        .count());
  }
  std::sort(walls.begin(), walls.end());
  return walls[walls.size() / 2];
}

Timing Measure(const std::string& case_name, const std::string& preset, bool parallel,
               int repetitions) {
  using namespace kinetune;
  toolbox::DesignConfig design;
  design.name = case_name + "-bench";
  design.cases = {{toolbox::PresetCase(case_name), 1.0}};
  design.solver = "cfa_abc";
  design.solver_options = {{"preset", preset}, {"parallel", parallel}};
  if (parallel) design.solver_options["threads"] = 2.0;
  design.seed = 1;
  std::vector<double> walls, cpus;
  Timing t;
  for (int r = 0; r < repetitions; ++r) {
    const double cpu_start = ProcessCpuSeconds();
    const auto start = std::chrono::steady_clock::now();
    const toolbox::DesignResult result = toolbox::RunDesign(design);
    walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                        .count());
    cpus.push_back(ProcessCpuSeconds() - cpu_start);
    t.evaluations = result.summary.evaluations;
    t.J = result.J;
  }
  std::sort(walls.begin(), walls.end());
  t.median_s = walls[walls.size() / 2];
  std::sort(cpus.begin(), cpus.end());
  t.median_cpu_s = cpus[cpus.size() / 2];
  t.best_s = walls.front();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const std::string preset = argc > 2 ? argv[2] : "paper";
  std::printf("cfa_abc, preset '%s', seed 1; wall time of RunDesign (solver + final rollout), "
              "median and best of %d; cpu s = median process CPU time\n\n",
              preset.c_str(), repetitions);
  std::printf("%-17s %-10s %11s %9s %9s %9s %12s %s\n", "case", "threads", "evaluations",
              "median s", "best s", "cpu s", "evals/s", "J");
  bool identical = true;
  for (const std::string case_name : {"paper-circle", "paper-lemniscate"}) {
    const Timing serial = Measure(case_name, preset, false, repetitions);
    const Timing two = Measure(case_name, preset, true, repetitions);
    for (const auto& [label, t] : {std::pair{"1 (serial)", serial}, std::pair{"2", two}}) {
      std::printf("%-17s %-10s %11lld %9.3f %9.3f %9.3f %12.0f %.17g\n", case_name.c_str(),
                  label, t.evaluations, t.median_s, t.best_s, t.median_cpu_s,
                  t.evaluations / t.median_s, t.J);
    }
    identical = identical && serial.J == two.J && serial.evaluations == two.evaluations;
  }
  std::printf("\n2 threads reproduce the serial design bit for bit: %s\n",
              identical ? "yes" : "NO");

  std::printf("\nTwo independent designs (seeds 1 and 2), median wall time of %d\n\n",
              repetitions);
  std::printf("%-17s %16s %16s %9s\n", "case", "one after one s", "both at once s", "speed-up");
  for (const std::string case_name : {"paper-circle", "paper-lemniscate"}) {
    const double sequential = MeasurePair(case_name, preset, false, repetitions);
    const double concurrent = MeasurePair(case_name, preset, true, repetitions);
    std::printf("%-17s %16.3f %16.3f %9.2f\n", case_name.c_str(), sequential, concurrent,
                sequential / concurrent);
  }
  return identical ? 0 : 1;
}

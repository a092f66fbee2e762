// cmaes_timing: wall time of one pagmo_cmaes (or any solver) run on a paper case, with and
// without raising glibc's mmap threshold. pagmo's cmaes allocates its 189 x 189 matrices and
// their temporaries every generation; above the default threshold (128 KiB; one such matrix
// is 279 KiB) each allocation is a fresh mmap, and its pages are faulted in again every time.
//
//   build/validation/pagmo/cmaes_timing [--solver pagmo_cmaes] [--case paper-circle]
//                                       [--evaluations 44000] [--mmap-threshold-mib 0]
//
// Prints one line: solver, case, evaluations, best J, wall seconds, objective seconds.

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "kinetune/solvers/pagmo_solvers.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/study/grid.h"

namespace kt = kinetune::toolbox;

namespace {

// Times the objective alone, so that the solver's own overhead is the difference.
class TimedProblem final : public kinetune::solvers::Problem {
 public:
  explicit TimedProblem(const Problem& inner) : inner_(inner) {}
  std::string Name() const override { return inner_.Name(); }
  int Dimension() const override { return inner_.Dimension(); }
  kinetune::solvers::Bounds GetBounds() const override { return inner_.GetBounds(); }
  double Evaluate(std::span<const double> x) const override {
    const auto t0 = std::chrono::steady_clock::now();
    const double f = inner_.Evaluate(x);
    nanoseconds_ +=
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    return f;
  }
  double seconds() const { return static_cast<double>(nanoseconds_.load()) * 1e-9; }

 private:
  const Problem& inner_;
  mutable std::atomic<long long> nanoseconds_{0};
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wall time of a pagmo solver on a paper case, with and without mallopt"};
  std::string solver_name = "pagmo_cmaes";
  std::string case_name = "paper-circle";
  double evaluations = 44000;
  int threshold_mib = 0;
  std::uint64_t seed = 1;
  app.add_option("--solver", solver_name, "registry name");
  app.add_option("--case", case_name, "paper-circle or paper-lemniscate");
  app.add_option("--evaluations", evaluations, "objective evaluations");
  app.add_option("--seed", seed, "seed of the run");
  app.add_option("--mmap-threshold-mib", threshold_mib,
                 "mallopt(M_MMAP_THRESHOLD, this many MiB) and M_TRIM_THRESHOLD 4x that before the "
                 "run; 0 = glibc's defaults");
  CLI11_PARSE(app, argc, argv);
  kinetune::solvers::RegisterPagmoSolvers();
  try {
    // Both thresholds: with the mmap threshold alone the large blocks come from the heap, but
    // freeing them trims the heap top again (M_TRIM_THRESHOLD, 128 KiB), which costs the same
    // page faults (measured: no gain; docs/pagmo.md).
    if (threshold_mib > 0 && (mallopt(M_MMAP_THRESHOLD, threshold_mib * 1024 * 1024) != 1 ||
                              mallopt(M_TRIM_THRESHOLD, 4 * threshold_mib * 1024 * 1024) != 1)) {
      throw std::runtime_error("mallopt(M_MMAP_THRESHOLD / M_TRIM_THRESHOLD) refused the value");
    }
    const kt::NamedProblem problem = kt::CaseProblem(kt::PresetCase(case_name));
    const TimedProblem timed(*problem.problem);
    const auto solver = kt::MakeRunSolver(
        {solver_name, solver_name, {{"max_evaluations", evaluations}, {"max_iterations", 0.0}}, ""},
        seed);
    const auto t0 = std::chrono::steady_clock::now();
    const kinetune::solvers::Summary s = solver->Minimize(timed);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!s.Ok()) throw std::runtime_error(s.message);
    std::printf(
        "%s %s evaluations=%lld J=%.6g wall_s=%.2f objective_s=%.2f mmap_threshold_mib=%d\n",
        solver_name.c_str(), case_name.c_str(), static_cast<long long>(s.evaluations), s.best_f,
        wall, timed.seconds(), threshold_mib);
  } catch (const std::exception& e) {
    std::cerr << "cmaes_timing: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

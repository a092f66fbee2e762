// The "ipopt" adapter: general constraints (and the wheel-speed limits of a paper case), an
// infeasible problem, the derivative checker, the registry.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "kinetune/solvers/ipopt_solver.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "least_squares_problems.h"

namespace kinetune::solvers {
namespace {

using testing::ConstrainedQuadratic;

TEST(IpoptSolver, SolvesAConstrainedQuadratic) {
  const ConstrainedQuadratic problem(5);
  const Summary s = IpoptSolver().Minimize(problem, Start::Point({-1, 2, 0.5, 3, -4}));
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.counters.at("converged"), 1) << s.message;
  EXPECT_EQ(s.counters.at("best_is_feasible"), 1);
  EXPECT_NEAR(s.best_f, problem.Solution(), 1e-6);
  for (double v : s.best_x) EXPECT_NEAR(v, 0.2, 1e-6);
  std::vector<double> c(2);
  problem.EvaluateConstraints(s.best_x, c, {});
  EXPECT_LE(c[0], 1.0 + 1e-6);
  EXPECT_NEAR(c[1], 0.0, 1e-6);
  // The start (infeasible: sum = 0.5 but x_0 != x_1) is not the best point: history[0] is +inf.
  EXPECT_EQ(s.initial_f, std::numeric_limits<double>::infinity());
  EXPECT_GT(s.counters.at("constraint_jacobian_evaluations"), 0);
}

// sum x <= -100 on [-5, 5]^3 cannot be met.
class Infeasible final : public testing::ConstrainedQuadratic {
 public:
  Infeasible() : ConstrainedQuadratic(3) {}
  ConstraintBounds GetConstraintBounds() const override {
    return {{-std::numeric_limits<double>::infinity(), 0.0}, {-100.0, 0.0}};
  }
};

TEST(IpoptSolver, InfeasibleConstraintsGiveAClearFailure) {
  const Infeasible problem;
  const Summary s = IpoptSolver().Minimize(problem, Start::Point({0.0, 0.0, 0.0}));
  EXPECT_EQ(s.termination, TerminationReason::kProblemError) << s.message;
  EXPECT_NE(s.message.find("ipopt"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("no point satisfying the constraints"), std::string::npos) << s.message;
  EXPECT_TRUE(s.best_x.empty());
  std::cout << "[ipopt] infeasible: " << s.message << "\n";
}

TEST(IpoptSolver, WheelSpeedConstraintsHoldAtTheSolution) {
  for (const char* preset : {"paper-circle", "paper-lemniscate"}) {
    const toolbox::CaseConfig c = toolbox::PresetCase(preset);
    const double vmax = 0.25;
    const toolbox::TrackingProblem problem(c, {.wheel_speed_constraint_mps = vmax});
    const toolbox::TrackingProblem free_problem(c);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    std::vector<double> w(189);
    for (double& v : w) v = u(rng);
    IpoptOptions o;
    o.stop.max_iterations = 150;
    const Summary s = IpoptSolver(o).Minimize(problem, Start::Point(w));
    ASSERT_FALSE(s.best_x.empty()) << s.message;
    EXPECT_EQ(s.counters.at("best_is_feasible"), 1) << s.message;
    EXPECT_LT(s.best_f, 0.5 * free_problem.Evaluate(w)) << s.message;
    double max_speed = 0;
    toolbox::BuildClosedLoop<double>(c)->Run(
        std::span<const double>(s.best_x), [&](const models::StepRecord<double>& r) {
          max_speed = std::max({max_speed, std::abs(r.wheels.right), std::abs(r.wheels.left)});
        });
    EXPECT_LE(max_speed, vmax + o.constraint_tolerance) << preset;
    // Unconstrained from the same start the wheels exceed the limit: the constraints bind.
    IpoptOptions free_options = o;
    const Summary f = IpoptSolver(free_options).Minimize(free_problem, Start::Point(w));
    double free_speed = 0;
    toolbox::BuildClosedLoop<double>(c)->Run(
        std::span<const double>(f.best_x), [&](const models::StepRecord<double>& r) {
          free_speed = std::max({free_speed, std::abs(r.wheels.right), std::abs(r.wheels.left)});
        });
    std::cout << "[ipopt] " << preset << ": constrained (vmax " << vmax << ") J " << s.best_f
              << ", max |wheel| " << max_speed << "; unconstrained J " << f.best_f
              << ", max |wheel| " << free_speed << "\n  " << s.message << "\n";
    EXPECT_GT(free_speed, vmax) << preset;
  }
}

TEST(IpoptSolver, DerivativeTestOnRequest) {
  const toolbox::TrackingProblem problem(toolbox::PresetCase("paper-lemniscate"));
  IpoptOptions o;
  o.derivative_test = true;
  o.print_level = 4;
  o.stop.max_iterations = 1;
  // A generic small start (a symmetric one such as all weights equal is degenerate).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<double> w(189);
  for (double& v : w) v = u(rng);
  ::testing::internal::CaptureStdout();
  const Summary s = IpoptSolver(o).Minimize(problem, Start::Point(w));
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("derivative checker"), std::string::npos) << out.substr(0, 2000);
  EXPECT_NE(out.find("No errors detected by derivative checker"), std::string::npos)
      << out.substr(0, 4000);
  EXPECT_TRUE(s.Ok()) << s.message;
}

// The SSE control and status word (rounding, FTZ/DAZ), where there is one.
unsigned FpMode() {
#if defined(__SSE__)
  return _mm_getcsr() & 0xffc0u;  // the mode bits, not the sticky exception flags
#else
  return 0;
#endif
}

// Records the bit pattern of every objective value asked for, in order: two runs that follow the
// same path give the same trace, and the first differing entry shows where they part.
class TracingProblem final : public Problem {
 public:
  explicit TracingProblem(const Problem& inner) : inner_(inner) {}
  std::string Name() const override { return inner_.Name(); }
  int Dimension() const override { return inner_.Dimension(); }
  Bounds GetBounds() const override { return inner_.GetBounds(); }
  double Evaluate(std::span<const double> x) const override {
    return Record(inner_.Evaluate(x));
  }
  bool HasGradient() const override { return true; }
  double EvaluateWithGradient(std::span<const double> x, std::span<double> g) const override {
    return Record(inner_.EvaluateWithGradient(x, g));
  }
  const std::vector<double>& trace() const { return trace_; }

 private:
  double Record(double f) const {
    trace_.push_back(f);
    return f;
  }
  const Problem& inner_;
  mutable std::vector<double> trace_;
};

// ERRATA item 16: Ipopt, its MUMPS interface and the adapter keep no state from one run to the
// next, and leave the FP mode (MXCSR) as they found it: a run, another run, the first run again
// give the same objective values in the same order. Not pinned here (ERRATA 16): with ATLAS the
// run also depends on the 32-byte alignment of the vectors Ipopt hands ddot/dasum/dnrm2, which
// the heap's state decides.
TEST(IpoptSolver, ARunKeepsNoStateForTheNext) {
  const toolbox::TrackingProblem problem(toolbox::PresetCase("paper-lemniscate"));
  IpoptOptions o;
  o.seed = 4;
  o.parallel = false;  // the trace is not synchronised
  o.stop.max_iterations = 150;
  const unsigned fp_mode = FpMode();
  const TracingProblem first_problem(problem);
  const Summary a = IpoptSolver(o).Minimize(first_problem);
  EXPECT_EQ(FpMode(), fp_mode);  // no FP mode (FTZ/DAZ, rounding) left behind by the library
  IpoptOptions other = o;
  other.seed = 1;
  other.stop.max_iterations = 20;
  (void)IpoptSolver(other).Minimize(problem);
  const TracingProblem second_problem(problem);
  const Summary b = IpoptSolver(o).Minimize(second_problem);
  const std::vector<double>& ta = first_problem.trace();
  const std::vector<double>& tb = second_problem.trace();
  std::size_t same = 0;
  while (same < std::min(ta.size(), tb.size()) && ta[same] == tb[same]) ++same;
  EXPECT_EQ(same, std::max(ta.size(), tb.size()))
      << "the objective values asked for part at evaluation " << same << " of " << ta.size()
      << " / " << tb.size();
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best_f, b.best_f);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.counters, b.counters);
  std::cout << "[ipopt] seed 4, " << o.stop.max_iterations << " iterations: J " << a.best_f
            << " / " << b.best_f << ", " << ta.size() << " / " << tb.size() << " evaluations\n";
}

TEST(IpoptSolver, IsRegisteredWithItsOptions) {
  const std::vector<std::string> names = SolverNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "ipopt"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "cfa_abc_then_ipopt"), names.end());
  std::string error;
  auto solver = MakeSolver("ipopt", {{"tolerance", 1e-6}, {"mu_strategy", std::string("adaptive")}},
                           &error);
  ASSERT_NE(solver, nullptr) << error;
  auto again = MakeSolver("ipopt", solver->GetOptions(), &error);
  ASSERT_NE(again, nullptr) << error;
  EXPECT_EQ(again->GetOptions(), solver->GetOptions());
  EXPECT_EQ(MakeSolver("ipopt", {{"print_level", 13.0}}, &error), nullptr);
  EXPECT_NE(error.find("IpoptOptions::print_level"), std::string::npos) << error;
}

}  // namespace
}  // namespace kinetune::solvers

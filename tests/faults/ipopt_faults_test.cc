// Fault injection, Ipopt: a problem that throws inside Ipopt's callbacks, a gradient that is
// NaN everywhere, and options Ipopt refuses. Documented behaviour (docs/errors.md): a Summary
// that says what failed -- problem_error with the exception's text, a failure termination
// naming Ipopt's status, invalid_options naming the field -- never an exception out of
// Minimize, never an Ok() summary, and for the CLI exit 1 (run-time) or 2 (options).

#include <cmath>
#include <limits>
#include <stdexcept>

#include "cli_harness.h"
#include "kinetune/solvers/ipopt_solver.h"
#include "kinetune/solvers/registry.h"

namespace kinetune::faults {
namespace {

using solvers::Bounds;
using solvers::Start;
using solvers::Summary;
using solvers::TerminationReason;

// (x - 1)^2 summed; the fault is switched in by the subclasses.
class Bowl : public solvers::Problem {
 public:
  std::string Name() const override { return "bowl"; }
  int Dimension() const override { return 3; }
  Bounds GetBounds() const override {
    return {std::vector<double>(3, -5), std::vector<double>(3, 5)};
  }
  double Evaluate(std::span<const double> x) const override {
    double f = 0;
    for (double v : x) f += (v - 1) * (v - 1);
    return f;
  }
  bool HasGradient() const override { return true; }
  double EvaluateWithGradient(std::span<const double> x, std::span<double> g) const override {
    for (int i = 0; i < 3; ++i) g[i] = 2 * (x[i] - 1);
    return Evaluate(x);
  }
};

class ThrowsInTheGradient final : public Bowl {
 public:
  double EvaluateWithGradient(std::span<const double>, std::span<double>) const override {
    throw std::runtime_error("injected fault in the gradient");
  }
};

class NaNGradient final : public Bowl {
 public:
  double EvaluateWithGradient(std::span<const double> x, std::span<double> g) const override {
    for (auto& v : g) v = std::numeric_limits<double>::quiet_NaN();
    return Evaluate(x);
  }
};

TEST(IpoptFaults, AThrowingProblemIsAProblemErrorWithItsMessage) {
  const ThrowsInTheGradient problem;
  Summary s;
  ASSERT_NO_THROW(s = solvers::IpoptSolver().Minimize(problem, Start::Point({0, 0, 0})));
  EXPECT_EQ(s.termination, TerminationReason::kProblemError) << s.message;
  EXPECT_NE(s.message.find("injected fault in the gradient"), std::string::npos) << s.message;
  EXPECT_FALSE(s.Ok());
}

TEST(IpoptFaults, ANaNGradientIsAFailureNotAResult) {
  const NaNGradient problem;
  Summary s;
  ASSERT_NO_THROW(s = solvers::IpoptSolver().Minimize(problem, Start::Point({0, 0, 0})));
  EXPECT_NE(s.termination, TerminationReason::kConverged) << s.message;
  EXPECT_NE(s.message.find("ipopt"), std::string::npos) << s.message;
  // Whatever the outcome, it is not passed off as an optimum: the start is not improved.
  if (std::isfinite(s.best_f)) {
    EXPECT_GE(s.best_f, problem.Evaluate(std::vector<double>(3, 0.0)));
  }
}

TEST(IpoptFaults, RefusedOptionsNameTheField) {
  solvers::RegisterIpoptSolvers();
  std::string error;
  EXPECT_EQ(solvers::MakeSolver("ipopt", {{"tolerance", -1.0}}, &error), nullptr);
  EXPECT_NE(error.find("tolerance"), std::string::npos) << error;
}

class IpoptCli : public FaultTest {};

TEST_F(IpoptCli, BadIpoptOptionInADesignIsExitTwoBeforeAnyWork) {
  Write("d.json", R"({"name": "d", "case": "paper-circle",
                      "solver": {"name": "ipopt", "options": {"tolerance": -1}}, "budget": 50})");
  const CliResult r = Kinetune("design " + Path("d.json") + " --quiet --output " + Path("out"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("tolerance"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("out")));
}

}  // namespace
}  // namespace kinetune::faults

// Fault injection, CVODE: impossible options are refused up front naming the field, a NaN
// pose or twist fails the sample (NaN pose, recorded, never an exception), and a design over
// an integrator that fails every sample ends cleanly: J = +infinity for every candidate, so
// non_finite_start, not a crash and not a finite number. Tolerances tighter than what CVODE can
// meet (CV_TOO_MUCH_ACCURACY at run time) cannot be configured at all (rtol >= 1e-15).

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "kinetune/models/closed_loop.h"
#include "kinetune/models/cvode_integrator.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::faults {
namespace {

using models::CvodeIntegrator;
using models::CvodeOptions;

std::string Refusal(const CvodeOptions& options) {
  try {
    CvodeIntegrator integrator(options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CvodeFaults, ImpossibleOptionsAreRefusedNamingTheField) {
  CvodeOptions o;
  o.rtol = 1e-20;  // below double resolution
  EXPECT_NE(Refusal(o).find("CvodeOptions::rtol"), std::string::npos) << Refusal(o);
  o = {};
  o.rtol = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(Refusal(o).find("CvodeOptions::rtol"), std::string::npos) << Refusal(o);
  o = {};
  o.atol = 0;
  EXPECT_NE(Refusal(o).find("CvodeOptions::atol"), std::string::npos) << Refusal(o);
  o = {};
  o.atol = std::numeric_limits<double>::infinity();
  EXPECT_NE(Refusal(o).find("CvodeOptions::atol"), std::string::npos) << Refusal(o);
  o = {};
  o.max_steps = 0;
  EXPECT_NE(Refusal(o).find("CvodeOptions::max_steps"), std::string::npos) << Refusal(o);
  o = {};
  o.method = "rk4";
  EXPECT_NE(Refusal(o).find("CvodeOptions::method"), std::string::npos) << Refusal(o);
}

TEST(CvodeFaults, NaNInputFailsTheSampleWithoutThrowing) {
  CvodeIntegrator cvode;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  models::Pose<double> q{0.0, 0.0, 0.0};
  models::Twist<double> u{0.1, 0.2};
  models::Pose<double> next{};
  EXPECT_NO_THROW(next = cvode.Advance(models::Pose<double>{nan, 0.0, 0.0}, u, 0.5));
  EXPECT_TRUE(std::isnan(next.x));
  EXPECT_NO_THROW(next = cvode.Advance(q, models::Twist<double>{0.1, nan}, 0.5));
  EXPECT_TRUE(std::isnan(next.x) && std::isnan(next.y) && std::isnan(next.theta));
  const models::CvodeStats stats = cvode.Stats();
  EXPECT_EQ(stats.failures, 2);
  EXPECT_NE(stats.first_failure.find("non-finite input"), std::string::npos) << stats.first_failure;
  // The same object still works after failures.
  next = cvode.Advance(q, u, 0.5);
  EXPECT_TRUE(std::isfinite(next.x) && std::isfinite(next.theta));
}

// A huge but finite speed (|V| = 1.8e301 m/s, what weights of 1e300 give): CVODE once reported
// success without moving, a finite wrong pose and a finite J. The exact arc (x += V dt) or a
// failed sample (NaN, J = +infinity) are the only acceptable answers.
TEST(CvodeFaults, HugeSpeedIsTheArcOrAFailureNeverAStandstill) {
  CvodeIntegrator cvode;
  for (double v : {1.8e301, -1.8e301, 1e200, 1e100}) {
    const models::Pose<double> next =
        cvode.Advance(models::Pose<double>{0.0, 0.0, 0.0}, models::Twist<double>{v, 0.0}, 0.5);
    if (std::isnan(next.x)) continue;
    EXPECT_NEAR(next.x / (0.5 * v), 1.0, 1e-6) << "V = " << v << ": x = " << next.x;
    EXPECT_EQ(next.theta, 0.0) << v;
  }
}

TEST(CvodeFaults, ADesignOverAFailingIntegratorEndsCleanly) {
  CvodeOptions starved;
  starved.max_steps = 1;  // every sample needs more: CV_TOO_MUCH_WORK, NaN pose
  const auto cvode = std::make_shared<CvodeIntegrator>(starved);
  const toolbox::CaseConfig c = toolbox::PresetCase("paper-lemniscate");
  const auto loop = toolbox::BuildClosedLoop<double>(c, nullptr, {.integrator = cvode});
  const toolbox::TrackingProblem problem({{"starved", loop, 1.0}});
  std::string error;
  auto solver = solvers::MakeSolver("abc", {{"max_evaluations", 200.0}, {"seed", 3.0}}, &error);
  ASSERT_NE(solver, nullptr) << error;
  const solvers::Summary s = solver->Minimize(problem, solvers::Start::Sample());
  EXPECT_EQ(s.termination, solvers::TerminationReason::kNonFiniteStart) << s.message;
  EXPECT_TRUE(solvers::IsFailure(s.termination));
  EXPECT_NE(cvode->Stats().first_failure.find("CV_TOO_MUCH_WORK"), std::string::npos)
      << cvode->Stats().first_failure;
}

}  // namespace
}  // namespace kinetune::faults

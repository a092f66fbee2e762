#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "kinetune/models/circle_trajectory.h"
#include "kinetune/models/closed_loop.h"
#include "kinetune/models/euler_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/models/kanayama_controller.h"
#include "kinetune/models/mlp_controller.h"
#include "kinetune/models/reference_series.h"

namespace kinetune::models {
namespace {

std::shared_ptr<const std::vector<ReferenceSample>> CircleReference(int count) {
  return std::make_shared<const std::vector<ReferenceSample>>(
      SampleReference(CircleTrajectory(CircleParams{}), 0.5, count));
}

TEST(ClosedLoop, TwoStepsByHand) {
  // A constant-output network: all weights 0 except B2 = (-0.2, -0.1), so VR = 0.2, VL = 0.1.
  MlpStructure s;
  std::vector<double> w(s.NumParameters(), 0.0);
  w[187] = -0.2;
  w[188] = -0.1;
  const DiffDriveParams robot;
  const ClosedLoop<double> loop({.robot = robot,
                                 .controller = std::make_shared<MlpController<double>>(s, robot),
                                 .integrator = std::make_shared<EulerIntegrator<double>>(),
                                 .reference = CircleReference(3),
                                 .initial_pose = {1.1, -0.5, std::numbers::pi / 2},
                                 .timing = {0.5, 2, 1}});
  std::vector<Pose<double>> poses, errors;
  const Pose<double> last = loop.Run(std::span<const double>(w), [&](const StepRecord<double>& r) {
    poses.push_back(r.pose);
    errors.push_back(r.error);
    EXPECT_DOUBLE_EQ(r.twist.v, 0.15);
    EXPECT_DOUBLE_EQ(r.twist.omega, 0.1 / 0.36);
  });
  ASSERT_EQ(poses.size(), 2u);
  const double th1 = std::numbers::pi / 2 + 0.5 * 0.1 / 0.36;
  EXPECT_DOUBLE_EQ(poses[1].x, 1.1 + 0.075 * std::cos(std::numbers::pi / 2));
  EXPECT_DOUBLE_EQ(poses[1].y, -0.5 + 0.075);
  EXPECT_DOUBLE_EQ(poses[1].theta, th1);
  // Step 1 chases r(t = 1.0) (lead 1).
  EXPECT_DOUBLE_EQ(errors[1].x, std::cos(0.1) - poses[1].x);
  EXPECT_DOUBLE_EQ(errors[1].theta, std::numbers::pi / 2 + 0.1 - th1);
  EXPECT_DOUBLE_EQ(last.y, poses[1].y + 0.075 * std::sin(th1));
}

// Records what the loop hands it; commands VR = 0.1 times the step count.
struct Recorder final : Controller<double> {
  explicit Recorder(int preview_steps = 0) : preview(preview_steps) {}
  const int preview;
  mutable std::vector<ControllerInput<double>> seen;
  std::string_view Name() const override { return "recorder"; }
  int NumParameters() const override { return 0; }
  ParameterBox DefaultBox() const override { return {}; }
  int PreviewSteps() const override { return preview; }
  WheelSpeeds<double> Compute(std::span<const double>, std::span<const double>,
                              const ControllerInput<double>& in) const override {
    seen.push_back(in);
    return {0.1 * static_cast<double>(seen.size()), 0.0};
  }
};

TEST(ClosedLoop, PreviousInputsAreTheLastStepsValues) {
  // Kanayama ignores previous inputs; check them through a recording controller instead.
  auto recorder = std::make_shared<Recorder>();
  const ClosedLoop<double> loop({.controller = recorder,
                                 .integrator = std::make_shared<ExactZohIntegrator<double>>(),
                                 .reference = CircleReference(4),
                                 .initial_pose = {1.1, -0.5, 1.0},
                                 .timing = {0.5, 3, 1}});
  loop.Run(std::span<const double>(), [](const auto&) {});
  ASSERT_EQ(recorder->seen.size(), 3u);
  EXPECT_EQ(recorder->seen[0].previous_error.x, recorder->seen[0].error.x);  // k = 0
  EXPECT_EQ(recorder->seen[0].previous_wheels.right, 0.0);
  EXPECT_EQ(recorder->seen[2].previous_error.y, recorder->seen[1].error.y);
  EXPECT_DOUBLE_EQ(recorder->seen[2].previous_wheels.right, 0.2);
  EXPECT_DOUBLE_EQ(recorder->seen[1].reference_twist.v, 0.1);
}

TEST(ClosedLoop, PreviewReadsTheSampleAheadAndHoldsTheLast) {
  // Sample i has the twist (i, -i): the twist ahead names the sample it was read at.
  auto reference = std::make_shared<std::vector<ReferenceSample>>();
  for (int i = 0; i < 6; ++i) {
    ReferenceSample r;
    r.pose = {0.1 * i, 0.0, 0.0};
    r.twist = {static_cast<double>(i), -static_cast<double>(i)};
    reference->push_back(r);
  }
  auto previewer = std::make_shared<Recorder>(2);
  const ClosedLoop<double> loop({.controller = previewer,
                                 .integrator = std::make_shared<EulerIntegrator<double>>(),
                                 .reference = reference,
                                 .initial_pose = {0.0, 0.0, 0.0},
                                 .timing = {0.5, 5, 1}});
  loop.Run(std::span<const double>(), [](const auto&) {});
  ASSERT_EQ(previewer->seen.size(), 5u);
  const double expected[5] = {3, 4, 5, 5, 5};  // k + lead + 2, then the last sample (5)
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(previewer->seen[k].reference_twist.v, k + 1.0) << k;
    EXPECT_EQ(previewer->seen[k].reference_twist_ahead.v, expected[k]) << k;
    EXPECT_EQ(previewer->seen[k].reference_twist_ahead.omega, -expected[k]) << k;
  }
}

TEST(ClosedLoop, KanayamaTracksTheCircle) {
  // A classical stability check: from the paper's offset start, Kanayama's law with moderate
  // gains brings the position error below 1 cm within the revolution.
  const DiffDriveParams robot;
  const ClosedLoop<double> loop(
      {.robot = robot,
       .controller = std::make_shared<KanayamaController<double>>(robot),
       .integrator = std::make_shared<ExactZohIntegrator<double>>(),
       .reference = CircleReference(127),
       .initial_pose = {1.1, -0.5, std::numbers::pi / 2},
       .timing = {0.5, 126, 1}});
  double last_error = 1;
  loop.Run(std::vector<double>{1.0, 4.0, 2.0},
           [&](const StepRecord<double>& r) { last_error = std::hypot(r.error.x, r.error.y); });
  EXPECT_LT(last_error, 0.01);
}

TEST(ClosedLoop, RejectsShortReference) {
  const DiffDriveParams robot;
  EXPECT_THROW(
      ClosedLoop<double>({.robot = robot,
                          .controller = std::make_shared<KanayamaController<double>>(robot),
                          .integrator = std::make_shared<EulerIntegrator<double>>(),
                          .reference = CircleReference(5),
                          .initial_pose = {0, 0, 0},
                          .timing = {0.5, 5, 1}}),
      std::invalid_argument);
}

}  // namespace
}  // namespace kinetune::models

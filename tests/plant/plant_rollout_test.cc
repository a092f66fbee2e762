// The closed loop on the MuJoCo plant: the stiff limit against the exact arc for the paper's
// three controllers, determinism, and no allocation in the toolbox's loop.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/counting_new.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/design/controller_record.h"
#include "kinetune/toolbox/io/weights_io.h"
#include "kinetune/toolbox/plant/case_plant.h"
#include "kinetune/toolbox/plant/plant_rollout.h"

namespace kinetune::toolbox {
namespace {

// The paper circle's three controllers, designed by `kinetune design` (tests/data/plant/README.md
// has the commands): the paper-preset network (seed 1), Kanayama's law tuned on the circle and
// the linear law of examples/designs/paper-circle-linear.json.
const char* const kDesigns[] = {"paper-circle-network", "paper-circle-kanayama",
                                "paper-circle-linear"};

struct Designed {
  CaseConfig config;
  std::vector<double> weights;
};

Designed Load(const std::string& name) {
  const std::string file = std::string(KINETUNE_SOURCE_DIR) + "/tests/data/plant/" + name + ".json";
  const ControllerRecord record = ReadControllerRecord(file);
  return {record.cases.front().config, LoadWeightsFile(file)};
}

double ExactArcJ(Designed d) {
  d.config.integrator = "exact_zoh";
  return ComputeMetrics(*BuildClosedLoop<double>(d.config), d.weights).J;
}

double PlantJ(const Designed& d, const std::string& preset) {
  const auto loop = BuildClosedLoop<double>(d.config);
  const MujocoPlant plant = MakeCasePlant(d.config, PresetPlant(preset));
  const auto session = plant.NewSession();
  const PlantMetrics m = ComputePlantMetrics(*loop, d.weights, *session);
  EXPECT_TRUE(m.ok);
  return m.tracking.J;
}

class StiffLimit : public ::testing::TestWithParam<const char*> {};

// At a 1 ms servo, friction 10 and the centre of mass at floor height, the plant is the exact
// arc: its J within 1% of exact_zoh's (the "done when").
TEST_P(StiffLimit, ThePlantsJIsTheExactArcsWithinOnePercent) {
  const Designed d = Load(GetParam());
  const double arc = ExactArcJ(d);
  const double stiff = PlantJ(d, "mujoco-stiff");
  EXPECT_NEAR(stiff / arc, 1.0, 0.01) << "exact arc " << arc << ", stiff plant " << stiff;
  // The realistic plant, for the record (not a limit: it is the robot, not the model).
  const double realistic = PlantJ(d, "mujoco");
  EXPECT_TRUE(std::isfinite(realistic));
  RecordProperty("J_exact_zoh", std::to_string(arc));
  RecordProperty("J_plant_stiff", std::to_string(stiff));
  RecordProperty("J_plant_realistic", std::to_string(realistic));
}

INSTANTIATE_TEST_SUITE_P(PaperCircle, StiffLimit, ::testing::ValuesIn(kDesigns));

// The pitfall: the stiff limit needs the centre of mass at the floor. At axle height, the
// chassis' pitch under the wheels' torques moves the measured pose, and J leaves the 1% band.
TEST(PlantPitfalls, ACentreOfMassAtAxleHeightMovesTheStiffLimit) {
  for (const char* name : {"paper-circle-kanayama", "paper-circle-linear"}) {
    const Designed d = Load(name);
    PlantConfig high = PresetPlant("mujoco-stiff");
    high.com_height_m = d.config.robot.wheel_radius_m;
    const auto loop = BuildClosedLoop<double>(d.config);
    const auto session = MakeCasePlant(d.config, high).NewSession();
    const double J = ComputePlantMetrics(*loop, d.weights, *session).tracking.J;
    EXPECT_GT(std::abs(J / ExactArcJ(d) - 1.0), 0.01) << name << ": the pitfall did not show";
  }
}

// The model's servo lag (robot.servo_time_constant_s, models/actuator.h) stands in for the
// plant's servo: for a loop fast enough that the servo matters (Kanayama's law at 10 Hz with
// high gains) it predicts the realistic plant's J better than the ideal servo does. On the
// plant the model's lag is dropped, since the plant's servo is the real one: the same bits as
// a case without it.
TEST(PlantRollout, TheServoLagModelStandsInForThePlantsServo) {
  CaseConfig c = PresetCase("paper-circle");
  c.controller.kind = KanayamaKind{.gain_bound = 20};
  c.integrator = "exact_zoh";
  c.timing.dt_s = 0.1;
  c.timing.horizon = 300;
  c.actuators.max_wheel_speed_mps = 0.5;
  const std::vector<double> gains = {10.0, 20.0, 20.0};
  const auto model_j = [&](double tau) {
    CaseConfig m = c;
    m.actuators.servo_time_constant_s = tau;
    return ComputeMetrics(*BuildClosedLoop<double>(m), gains).J;
  };
  const PlantConfig realistic = PresetPlant("mujoco");
  const auto plant_j = [&](double tau) {
    CaseConfig m = c;
    m.actuators.servo_time_constant_s = tau;
    const auto session = MakeCasePlant(m, realistic).NewSession();
    const PlantMetrics metrics = ComputePlantMetrics(*BuildClosedLoop<double>(m), gains, *session);
    EXPECT_TRUE(metrics.ok);
    return metrics.tracking.J;
  };
  const double plant = plant_j(0.0);
  EXPECT_EQ(plant_j(realistic.servo_time_constant_s), plant);
  const double ideal = model_j(0.0);
  const double lagged = model_j(realistic.servo_time_constant_s);
  EXPECT_LT(std::abs(lagged / plant - 1.0), std::abs(ideal / plant - 1.0))
      << "plant " << plant << ", ideal servo " << ideal << ", lagged " << lagged;
  RecordProperty("J_plant", std::to_string(plant));
  RecordProperty("J_model_ideal_servo", std::to_string(ideal));
  RecordProperty("J_model_servo_lag", std::to_string(lagged));
}

TEST(PlantRollout, TheSameRolloutGivesTheSameBits) {
  const Designed d = Load("paper-circle-network");
  const auto loop = BuildClosedLoop<double>(d.config);
  const MujocoPlant plant = MakeCasePlant(d.config, PresetPlant("mujoco"));
  const auto a = plant.NewSession();
  const auto b = plant.NewSession();
  const PlantTimeSeries first = SimulateOnPlant(*loop, d.weights, *a);
  const PlantTimeSeries again = SimulateOnPlant(*loop, d.weights, *a);  // the session reused
  const PlantTimeSeries other = SimulateOnPlant(*loop, d.weights, *b);
  const std::string csv = ToCsv(first, d.config.timing.dt_s);
  EXPECT_EQ(ToCsv(again, d.config.timing.dt_s), csv);
  EXPECT_EQ(ToCsv(other, d.config.timing.dt_s), csv);
  // And the metrics' J is the series' J.
  double sum = 0;
  for (const TimeSeriesRow& r : first.series.rows) {
    sum += r.error.x * r.error.x + r.error.y * r.error.y + r.error.theta * r.error.theta;
  }
  EXPECT_EQ(ComputePlantMetrics(*loop, d.weights, *b).tracking.J,
            sum * (0.5 / d.config.timing.horizon));
}

TEST(PlantRollout, TheSeriesHoldsActualWheelsAndTorques) {
  const Designed d = Load("paper-circle-network");
  const auto loop = BuildClosedLoop<double>(d.config);
  const auto session = MakeCasePlant(d.config, PresetPlant("mujoco")).NewSession();
  const PlantTimeSeries s = SimulateOnPlant(*loop, d.weights, *session);
  ASSERT_EQ(s.series.rows.size(), static_cast<std::size_t>(d.config.timing.horizon));
  ASSERT_EQ(s.steps.size(), s.series.rows.size());
  // The first command from rest is a step no 50 ms servo follows within the period at 1 N m:
  // what the wheels made is short of it, and the motors were at their limit.
  const TimeSeriesRow& first = s.series.rows.front();
  EXPECT_LT(std::abs(first.wheels.right), std::abs(first.commanded.right));
  EXPECT_GT(s.steps.front().torque_saturated_fraction, 0.0);
  EXPECT_LE(std::abs(s.steps.front().mean_torque_nm[0]), 1.0 + 1e-12);
  EXPECT_EQ(first.wheels.right, s.steps.front().wheels.right);
  const std::string csv = ToCsv(s, d.config.timing.dt_s);
  EXPECT_NE(csv.find("vl_cmd_mps,torque_r_nm,torque_l_nm,torque_saturated_fraction,max_slip_mps\n"),
            std::string::npos);
}

TEST(PlantRollout, TheToolboxsLoopAllocatesNothingPerStep) {
  const Designed d = Load("paper-circle-network");
  const auto loop = BuildClosedLoop<double>(d.config);
  const auto session = MakeCasePlant(d.config, PresetPlant("mujoco")).NewSession();
  double sum = 0;
  const auto visit = [&](const models::StepRecord<double>& s) {
    sum += s.error.x * s.error.x + session->Last().max_slip_mps;
  };
  loop->Run(std::span<const double>(d.weights), *session, visit);
  const long before = test_support::Allocations();
  loop->Run(std::span<const double>(d.weights), *session, visit);
  EXPECT_EQ(test_support::Allocations(), before);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace kinetune::toolbox

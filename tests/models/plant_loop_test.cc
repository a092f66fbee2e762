// The closed loop on a plant (plant.h): the same loop, with the plant's step in place of
// "twist + integrator". A plant that is the kinematic model itself must give the model's bits.

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "kinetune/models/circle_trajectory.h"
#include "kinetune/models/closed_loop.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/models/kanayama_controller.h"
#include "kinetune/models/reference_series.h"

namespace kinetune::models {
namespace {

// The exact-arc model as a plant, with a wheel-speed gain so that "actual" differs from
// "commanded" and the test sees which the loop records.
class ArcPlant final : public PlantSession {
 public:
  ArcPlant(DiffDriveParams robot, double gain) : robot_(robot), gain_(gain) {}
  std::vector<WheelSpeeds<double>> commands;
  int resets = 0;

 protected:
  void DoReset(const Pose<double>& start) override {
    q_ = start;
    ++resets;
    commands.clear();
  }
  PlantStep DoStep(const WheelSpeeds<double>& command, double dt_s) override {
    commands.push_back(command);
    PlantStep step;
    step.wheels = {gain_ * command.right, gain_ * command.left};
    q_ = arc_.Advance(q_, ToTwist(step.wheels, robot_), dt_s);
    step.pose = q_;
    step.max_slip_mps = 0.25 * commands.size();  // a marker the visitor reads from Last()
    return step;
  }

 private:
  const DiffDriveParams robot_;
  const double gain_;
  const ExactZohIntegrator<double> arc_;
  Pose<double> q_;
};

ClosedLoop<double> KanayamaLoop(std::shared_ptr<const Integrator<double>> integrator,
                                ActuatorParams actuators = {}) {
  const DiffDriveParams robot;
  return ClosedLoop<double>(
      {.robot = robot,
       .controller = std::make_shared<KanayamaController<double>>(robot, 10.0),
       .integrator = std::move(integrator),
       .reference = std::make_shared<const std::vector<ReferenceSample>>(
           SampleReference(CircleTrajectory(CircleParams{}), 0.5, 40)),
       .initial_pose = {1.1, -0.5, std::numbers::pi / 2},
       .timing = {0.5, 39, 1},
       .actuators = actuators});
}

TEST(PlantLoop, AKinematicPlantGivesTheModelsBits) {
  const ClosedLoop<double> loop = KanayamaLoop(std::make_shared<ExactZohIntegrator<double>>());
  const std::vector<double> gains{1.5, 2.0, 0.8};
  std::vector<Pose<double>> model, plant;
  std::vector<WheelSpeeds<double>> model_wheels, plant_wheels;
  const Pose<double> model_end = loop.Run(std::span<const double>(gains), [&](const auto& s) {
    model.push_back(s.pose);
    model_wheels.push_back(s.wheels);
  });
  ArcPlant arc(loop.robot(), 1.0);
  const Pose<double> plant_end =
      loop.Run(std::span<const double>(gains), arc, [&](const StepRecord<double>& s) {
        plant.push_back(s.pose);
        plant_wheels.push_back(s.wheels);
        EXPECT_EQ(arc.Last().max_slip_mps, 0.25 * (s.k + 1));  // this step's extras
      });
  ASSERT_EQ(plant.size(), model.size());
  for (std::size_t k = 0; k < model.size(); ++k) {
    EXPECT_EQ(plant[k].x, model[k].x) << k;
    EXPECT_EQ(plant[k].y, model[k].y) << k;
    EXPECT_EQ(plant[k].theta, model[k].theta) << k;
    EXPECT_EQ(plant_wheels[k].right, model_wheels[k].right) << k;
  }
  EXPECT_EQ(plant_end.x, model_end.x);
  EXPECT_EQ(plant_end.theta, model_end.theta);
  EXPECT_EQ(arc.resets, 1);
}

TEST(PlantLoop, RecordsTheActualWheelsAndFeedsTheActuatorsOutput) {
  ActuatorParams limits;
  limits.max_wheel_speed_mps = 0.3;
  const ClosedLoop<double> loop =
      KanayamaLoop(std::make_shared<ExactZohIntegrator<double>>(), limits);
  const std::vector<double> gains{1.5, 2.0, 0.8};
  ArcPlant arc(loop.robot(), 0.5);
  std::vector<WheelSpeeds<double>> recorded, commanded;
  loop.Run(std::span<const double>(gains), arc, [&](const StepRecord<double>& s) {
    recorded.push_back(s.wheels);
    commanded.push_back(s.command);
    EXPECT_DOUBLE_EQ(s.twist.v, 0.5 * (s.wheels.right + s.wheels.left));
  });
  ASSERT_EQ(arc.commands.size(), recorded.size());
  bool limited = false;
  for (std::size_t k = 0; k < recorded.size(); ++k) {
    // The plant is given the robot's software limits' output, and the record holds what the
    // wheels made of it.
    EXPECT_LE(std::abs(arc.commands[k].right), 0.3);
    EXPECT_EQ(recorded[k].right, 0.5 * arc.commands[k].right);
    EXPECT_EQ(recorded[k].left, 0.5 * arc.commands[k].left);
    limited = limited || std::abs(commanded[k].right) > 0.3 || std::abs(commanded[k].left) > 0.3;
  }
  EXPECT_TRUE(limited) << "the test needs a command beyond the limit";
}

TEST(PlantLoop, ASessionIsResetForEveryRollout) {
  const ClosedLoop<double> loop = KanayamaLoop(std::make_shared<ExactZohIntegrator<double>>());
  const std::vector<double> gains{1.5, 2.0, 0.8};
  ArcPlant arc(loop.robot(), 1.0);
  const auto none = [](const StepRecord<double>&) {};
  const Pose<double> first = loop.Run(std::span<const double>(gains), arc, none);
  const Pose<double> second = loop.Run(std::span<const double>(gains), arc, none);
  EXPECT_EQ(arc.resets, 2);
  EXPECT_EQ(first.x, second.x);
  EXPECT_EQ(first.theta, second.theta);
}

}  // namespace
}  // namespace kinetune::models

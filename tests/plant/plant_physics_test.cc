// The MuJoCo plant against the exact arc, and the pitfalls measured while building such a plant
//, each tested: sphere wheel contacts, elliptic friction cones, the wheels' rotor
// inertia, casters that do not carry the load.

#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/toolbox/plant/mujoco_plant.h"
#include "kinetune/toolbox/plant/robot_mjcf.h"

namespace kinetune::toolbox {
namespace {

using models::Pose;
using models::WheelSpeeds;

constexpr double kMm = 1e-3;
constexpr double kDegree = std::numbers::pi / 180;

// Drives `session` at constant wheel speeds `w` and measures `seconds` of it. The plant starts at
// rest; the servos first ramp to `w` over 1 s and hold it 1 s, so that the measured part is the
// steady drive: a step command from rest would set the chassis swinging on its axle, and at the
// stiff servo nothing damps that swing (the servo holds the wheels' speed relative to the
// chassis), which moves the axle back and forth by up to a millimetre.
struct Drive {
  Pose<double> from, to;
  double max_slip = 0;
};
Drive DriveConstant(MujocoSession& session, WheelSpeeds<double> w, double seconds,
                    Pose<double> start = {0.3, -0.2, 0.4}) {
  session.Reset(start);
  for (int i = 1; i <= 100; ++i) session.Step({w.right * i / 100, w.left * i / 100}, 0.01);
  session.Step(w, 1.0);
  Drive d;
  d.from = session.Last().pose;
  for (int k = 0; k < std::lround(seconds / 0.5); ++k) {
    const models::PlantStep& s = session.Step(w, 0.5);
    EXPECT_TRUE(s.ok);
    d.max_slip = std::max(d.max_slip, s.max_slip_mps);
  }
  d.to = session.Last().pose;
  return d;
}

// The exact arc (exact_zoh) of wheel speeds `w` over `seconds` from `from`.
Pose<double> ExactArc(Pose<double> from, WheelSpeeds<double> w, double seconds) {
  return models::ExactZohIntegrator<double>().Advance(
      from, models::ToTwist(w, models::DiffDriveParams{}), seconds);
}

void ExpectOnTheArc(const Drive& d, WheelSpeeds<double> w, double seconds) {
  const Pose<double> arc = ExactArc(d.from, w, seconds);
  EXPECT_LT(std::hypot(d.to.x - arc.x, d.to.y - arc.y), 1 * kMm)
      << "plant (" << d.to.x << ", " << d.to.y << ") arc (" << arc.x << ", " << arc.y << ")";
  EXPECT_LT(std::abs(d.to.theta - arc.theta), 0.1 * kDegree)
      << "plant " << d.to.theta << " arc " << arc.theta;
}

class PlantOnTheArc : public ::testing::TestWithParam<const char*> {};

TEST_P(PlantOnTheArc, ConstantWheelSpeedsCoverTheExactArc) {
  const MujocoPlant plant(models::DiffDriveParams{}, PresetPlant(GetParam()));
  const auto session = plant.NewSession();
  for (const WheelSpeeds<double> w : {WheelSpeeds<double>{0.5, 0.5}, {0.5, 0.3}, {0.45, 0.55}}) {
    SCOPED_TRACE(std::to_string(w.right) + ", " + std::to_string(w.left));
    const Drive d = DriveConstant(*session, w, 10.0);
    const double distance = std::hypot(d.to.x - d.from.x, d.to.y - d.from.y);
    EXPECT_GT(distance, 0.5) << "the drive must go somewhere";
    ExpectOnTheArc(d, w, 10.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, PlantOnTheArc, ::testing::Values("mujoco", "mujoco-stiff"));

TEST(PlantPhysics, MeanWheelSpeedsAreWhatTheWheelsMade) {
  // Over a period the servo has settled in, the mean wheel speed is the command; over the first
  // period from rest it is less (a 50 ms servo), and the pose is the arc of what they made.
  const MujocoPlant plant(models::DiffDriveParams{}, PresetPlant("mujoco"));
  const auto session = plant.NewSession();
  session->Reset({0, 0, 0});
  const models::PlantStep first = session->Step({0.4, 0.4}, 0.5);
  EXPECT_LT(first.wheels.right, 0.4 - 0.01);
  EXPECT_GT(first.wheels.right, 0.4 - 0.05);
  const models::PlantStep second = session->Step({0.4, 0.4}, 0.5);
  EXPECT_NEAR(second.wheels.right, 0.4, 1e-4);
  EXPECT_NEAR(second.wheels.left, 0.4, 1e-4);
}

// ---- the pitfalls ---------------------------------------------------------------------------

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  std::size_t count = 0;
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    text.replace(at, from.size(), to);
    at += to.size();
    ++count;
  }
  EXPECT_GT(count, 0u) << "no '" << from << "' in the MJCF";
  return text;
}

// Turning in place: the yaw rate of the kinematics, (VR - VL) / L. With the wheels' contact
// cylinders instead of spheres, the rim edges scrub and the robot turns slower: the pitfall,
// measured here so that the test above would see it.
TEST(PlantPitfalls, SphereWheelsTurnAtTheKinematicYawRate) {
  const models::DiffDriveParams robot;
  const PlantConfig config = PresetPlant("mujoco");
  const WheelSpeeds<double> spin{0.2, -0.2};
  const auto session = MujocoPlant(robot, config).NewSession();
  const Drive d = DriveConstant(*session, spin, 5.0);
  ExpectOnTheArc(d, spin, 5.0);

  const std::string mjcf = RobotMjcf(robot, config);
  const std::string r = "0.050000000000000003";
  std::string cylinders = Replaced(mjcf, "type=\"sphere\" size=\"" + r + "\"",
                                   "type=\"cylinder\" size=\"" + r + " 0.015\" zaxis=\"0 1 0\"");
  const auto scrub = MujocoPlant::FromMjcfText(cylinders, robot, config).NewSession();
  const Drive c = DriveConstant(*scrub, spin, 5.0);
  const double kinematic = (c.to.theta - c.from.theta) / ((spin.right - spin.left) / 0.36 * 5.0);
  EXPECT_LT(kinematic, 0.97) << "cylinder wheels turned at " << kinematic
                             << " of the kinematic yaw rate; the pitfall did not show";
}

// At friction 10 (the stiff preset) the wheels neither sink nor roll short with elliptic cones.
TEST(PlantPitfalls, EllipticConesRollTheFullDistanceAtHighFriction) {
  const models::DiffDriveParams robot;
  const PlantConfig config = PresetPlant("mujoco-stiff");
  const std::string mjcf = RobotMjcf(robot, config);
  ASSERT_NE(mjcf.find("cone=\"elliptic\""), std::string::npos);
  const auto session = MujocoPlant(robot, config).NewSession();
  const Drive d = DriveConstant(*session, {0.6, 0.6}, 10.0);
  ExpectOnTheArc(d, {0.6, 0.6}, 10.0);
  EXPECT_LT(session->WheelPenetration(), 0.01 * kMm);
}

// From rest, a step command (what the paper network asks at k = 0): the robot stays on the
// floor, every physics step of the first period. The wheels' rotor inertia (armature) is what
// keeps them from spinning up in one physics step and kicking the robot up; a plant without it
// is refused (plant_config_test), and one with next to none shows the kick.
double AxleRise(const PlantConfig& config) {
  const auto session = MujocoPlant(models::DiffDriveParams{}, config).NewSession();
  session->Reset({0, 0, 0});
  for (int i = 0; i < 200; ++i) session->Step({0, 0}, 0.001);  // settle on the floor
  const double rest = session->AxleHeight();
  double highest = rest;
  for (int i = 0; i < 500; ++i) {
    session->Step({0.95, 0.7}, 0.001);
    highest = std::max(highest, session->AxleHeight());
  }
  return highest - rest;
}

TEST(PlantPitfalls, AStepCommandFromRestDoesNotKickTheRobotOffTheFloor) {
  EXPECT_LT(AxleRise(PresetPlant("mujoco")), 0.02 * kMm);
  // A stiff servo (1 ms) with motors of 10 N m: the rotor inertia keeps the wheels down; with
  // next to none, the same servo kicks the robot up. (The stiff preset's 100 N m motors, an
  // idealisation for the stiff limit, jump the robot on a step command whatever the rotor.)
  PlantConfig stiff = PresetPlant("mujoco-stiff");
  stiff.torque_limit_nm = 10.0;
  EXPECT_LT(AxleRise(stiff), 0.02 * kMm);
  PlantConfig no_rotor = stiff;
  no_rotor.wheel_armature_kgm2 = 1e-9;
  EXPECT_GT(AxleRise(no_rotor), 0.05 * kMm) << "the pitfall did not show";
}

// The casters catch a pitch; the robot's weight is on the wheels, at rest and driving.
TEST(PlantPitfalls, TheWheelsCarryTheLoadNotTheCasters) {
  const auto session =
      MujocoPlant(models::DiffDriveParams{}, PresetPlant("mujoco")).NewSession();
  session->Reset({0, 0, 0});
  for (int i = 0; i < 500; ++i) session->Step({0, 0}, 0.001);
  std::array<double, 2> loads = session->FloorLoads();
  EXPECT_NEAR(loads[0], session->Weight(), 0.01 * session->Weight());
  EXPECT_EQ(loads[1], 0.0);
  for (int i = 0; i < 4; ++i) session->Step({0.5, 0.45}, 0.5);
  loads = session->FloorLoads();
  EXPECT_NEAR(loads[0], session->Weight(), 0.01 * session->Weight());
  EXPECT_EQ(loads[1], 0.0);
}

// ---- determinism ----------------------------------------------------------------------------

TEST(PlantPhysics, TheSameCommandsGiveTheSameBits) {
  const MujocoPlant plant(models::DiffDriveParams{}, PresetPlant("mujoco"));
  const auto a = plant.NewSession();
  const auto b = plant.NewSession();
  for (int run = 0; run < 2; ++run) {  // the second run reuses session a after a Reset
    a->Reset({1.1, -0.5, 1.5});
    b->Reset({1.1, -0.5, 1.5});
    for (int k = 0; k < 20; ++k) {
      const WheelSpeeds<double> w{0.9 * std::sin(0.3 * k), 0.5 + 0.3 * std::cos(0.7 * k)};
      const models::PlantStep sa = a->Step(w, 0.5);
      const models::PlantStep sb = b->Step(w, 0.5);
      ASSERT_EQ(sa.pose.x, sb.pose.x) << k;
      ASSERT_EQ(sa.pose.y, sb.pose.y) << k;
      ASSERT_EQ(sa.pose.theta, sb.pose.theta) << k;
      ASSERT_EQ(sa.wheels.right, sb.wheels.right) << k;
      ASSERT_EQ(sa.mean_torque_nm[1], sb.mean_torque_nm[1]) << k;
      ASSERT_EQ(sa.max_slip_mps, sb.max_slip_mps) << k;
    }
  }
}

TEST(PlantPhysics, ANonFiniteCommandFailsTheRolloutWithoutACrash) {
  const auto session =
      MujocoPlant(models::DiffDriveParams{}, PresetPlant("mujoco")).NewSession();
  session->Reset({0, 0, 0});
  EXPECT_TRUE(session->Step({0.2, 0.2}, 0.5).ok);
  const models::PlantStep bad = session->Step({std::nan(""), 0.2}, 0.5);
  EXPECT_FALSE(bad.ok);
  EXPECT_TRUE(std::isnan(bad.pose.x));
  EXPECT_FALSE(session->Step({0.2, 0.2}, 0.5).ok) << "failed until the next Reset";
  session->Reset({0, 0, 0});
  EXPECT_TRUE(session->Step({0.2, 0.2}, 0.5).ok);
}

}  // namespace
}  // namespace kinetune::toolbox

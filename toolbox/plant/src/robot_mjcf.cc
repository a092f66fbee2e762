#include "kinetune/toolbox/plant/robot_mjcf.h"

#include <cstdio>
#include <string>

namespace kinetune::toolbox {

namespace {

// %.17g: the MJCF holds the config's numbers exactly, so the same config gives the same bits.
std::string N(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

}  // namespace

double ServoGain(const models::DiffDriveParams& robot, const PlantConfig& c) {
  if (c.servo_time_constant_s <= 0) return c.servo_gain_nms;
  const double r = robot.wheel_radius_m;
  const double total_mass = c.chassis_mass_kg + 2 * c.wheel_mass_kg;
  const double loaded_inertia =
      c.wheel_inertia_kgm2 + c.wheel_armature_kgm2 + 0.5 * total_mass * r * r;
  return loaded_inertia / c.servo_time_constant_s;
}

std::string RobotMjcf(const models::DiffDriveParams& robot, const PlantConfig& c) {
  return RobotMjcf(robot, c, {robot.wheel_radius_m, robot.wheel_radius_m});
}

std::string RobotMjcf(const models::DiffDriveParams& robot, const PlantConfig& c,
                      const std::array<double, 2>& wheel_radius_m) {
  // The chassis frame at the axle's midpoint, at the wheels' mean radius: with equal wheels,
  // the nominal robot's numbers exactly.
  const double r = wheel_radius_m[0] == wheel_radius_m[1]
                       ? wheel_radius_m[0]
                       : 0.5 * (wheel_radius_m[0] + wheel_radius_m[1]);
  const double half_axle = 0.5 * robot.axle_length_m;
  const double caster_radius = 0.5 * r;
  // Wheel inertia: the spin axis (y) as given, the other two those of a disc, half of it.
  const double wheel_side = 0.5 * c.wheel_inertia_kgm2;
  // Appended piecewise: GCC 12 at -O3 warns falsely (-Wrestrict) on "literal" + string.
  std::string solref = "\"";
  solref += N(c.contact_time_constant_s);
  solref += " 1\"";
  const std::string solimp = "\"0.99 0.99 0.001\"";
  const std::string kv = N(ServoGain(robot, c));
  const std::string torque = N(c.torque_limit_nm);
  std::string x;
  x += "<mujoco model=\"kinetune_diff_drive\">\n";
  x += "  <compiler angle=\"radian\"/>\n";
  x += "  <option timestep=\"" + N(c.physics_step_s) +
       "\" integrator=\"implicit\" cone=\"elliptic\"/>\n";
  x += "  <worldbody>\n";
  // No geom collides by type: the contacts are the explicit pairs below, so nothing but the
  // wheels and the casters ever touches the floor.
  x += "    <geom name=\"floor\" type=\"plane\" size=\"0 0 1\" contype=\"0\" conaffinity=\"0\"/>\n";
  x += "    <body name=\"chassis\" pos=\"0 0 " + N(r) + "\">\n";
  x += "      <freejoint name=\"chassis\"/>\n";
  x += "      <inertial pos=\"" + N(c.com_forward_m) + " 0 " + N(c.com_height_m - r) +
       "\" mass=\"" + N(c.chassis_mass_kg) + "\" diaginertia=\"" + N(c.chassis_inertia_kgm2[0]) +
       " " + N(c.chassis_inertia_kgm2[1]) + " " + N(c.chassis_inertia_kgm2[2]) + "\"/>\n";
  x += "      <geom name=\"body\" type=\"box\" size=\"" + N(c.caster_offset_m) + " " +
       N(0.8 * half_axle) + " " + N(0.5 * r) + "\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n";
  const double caster_z = -r + caster_radius + c.caster_gap_m;
  const char* caster_names[2] = {"caster_front", "caster_back"};
  for (int i = 0; i < c.caster_count; ++i) {
    const double cx = i == 0 ? c.caster_offset_m : -c.caster_offset_m;
    x += "      <geom name=\"" + std::string(caster_names[i]) + "\" type=\"sphere\" size=\"" +
         N(caster_radius) + "\" pos=\"" + N(cx) + " 0 " + N(caster_z) +
         "\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n";
  }
  for (const char* side : {"right", "left"}) {
    const bool right = std::string(side) == "right";
    const double y = right ? -half_axle : half_axle;
    const double wheel_r = wheel_radius_m[right ? 0 : 1];
    const std::string name = std::string(side) + "_wheel";
    x += "      <body name=\"" + name + "\" pos=\"0 " + N(y) + " " + N(wheel_r - r) + "\">\n";
    x += "        <joint name=\"" + name + "\" type=\"hinge\" axis=\"0 1 0\" armature=\"" +
         N(c.wheel_armature_kgm2) + "\"/>\n";
    x += "        <inertial pos=\"0 0 0\" mass=\"" + N(c.wheel_mass_kg) + "\" diaginertia=\"" +
         N(wheel_side) + " " + N(c.wheel_inertia_kgm2) + " " + N(wheel_side) + "\"/>\n";
    x += "        <geom name=\"" + name + "\" type=\"sphere\" size=\"" + N(wheel_r) +
         "\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n";
    x += "      </body>\n";
  }
  x += "    </body>\n";
  x += "  </worldbody>\n";
  x += "  <contact>\n";
  for (const char* wheel : {"right_wheel", "left_wheel"}) {
    x += "    <pair geom1=\"floor\" geom2=\"" + std::string(wheel) + "\" condim=\"3\" friction=\"" +
         N(c.tyre_friction) + " " + N(c.tyre_friction) + " 0.005 0.0001 0.0001\" solref=" +
         solref + " solimp=" + solimp + "/>\n";
  }
  for (int i = 0; i < c.caster_count; ++i) {
    // A caster's tyre and swivel are compliant (MuJoCo's default contact, 20 ms): a stiff
    // caster hit by the chassis' pitch under a step torque bounces the wheels off the floor.
    x += "    <pair geom1=\"floor\" geom2=\"" + std::string(caster_names[i]) +
         "\" condim=\"1\" solref=\"0.02 1\"/>\n";
  }
  x += "  </contact>\n";
  x += "  <actuator>\n";
  for (const char* wheel : {"right_wheel", "left_wheel"}) {
    x += "    <velocity name=\"" + std::string(wheel) + "\" joint=\"" + wheel + "\" kv=\"" + kv +
         "\" forcelimited=\"true\" forcerange=\"-" + torque + " " + torque + "\"/>\n";
  }
  x += "  </actuator>\n";
  x += "</mujoco>\n";
  return x;
}

}  // namespace kinetune::toolbox

#include "kinetune/toolbox/plant/plant_config.h"

#include <charconv>
#include <cmath>
#include <filesystem>

#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

namespace {

bool Reject(std::string* error, const std::string& field, const std::string& value,
            const std::string& rule) {
  if (error != nullptr) *error = "PlantConfig::" + field + " = " + value + "; must be " + rule;
  return false;
}

// The shortest text that reads back as `v` (0.05, not 0.050000000000000003).
std::string Shown(double v) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

bool Positive(double v) { return std::isfinite(v) && v > 0; }

const char* const kPresets = "mujoco, mujoco-stiff";

}  // namespace

bool PlantConfig::IsValid(std::string* error) const {
  if (!mjcf_file.empty()) {
    if (right_actuator.empty()) return Reject(error, "right_actuator", "\"\"", "a name");
    if (left_actuator.empty()) return Reject(error, "left_actuator", "\"\"", "a name");
    if (chassis_body.empty()) return Reject(error, "chassis_body", "\"\"", "a name");
    return true;
  }
  struct Rule {
    const char* field;
    double value;
    bool ok;
    const char* rule;
  };
  const Rule rules[] = {
      {"physics_step_s", physics_step_s, Positive(physics_step_s) && physics_step_s <= 0.01,
       "a number in (0, 0.01] (seconds)"},
      {"chassis_mass_kg", chassis_mass_kg, Positive(chassis_mass_kg), "a finite number > 0 (kg)"},
      {"chassis_inertia_kgm2[0]", chassis_inertia_kgm2[0], Positive(chassis_inertia_kgm2[0]),
       "a finite number > 0 (kg m^2)"},
      {"chassis_inertia_kgm2[1]", chassis_inertia_kgm2[1], Positive(chassis_inertia_kgm2[1]),
       "a finite number > 0 (kg m^2)"},
      {"chassis_inertia_kgm2[2]", chassis_inertia_kgm2[2], Positive(chassis_inertia_kgm2[2]),
       "a finite number > 0 (kg m^2)"},
      {"com_height_m", com_height_m, std::isfinite(com_height_m) && com_height_m >= 0,
       "a finite number >= 0 (m above the floor)"},
      {"com_forward_m", com_forward_m, std::isfinite(com_forward_m), "a finite number (m)"},
      {"wheel_mass_kg", wheel_mass_kg, Positive(wheel_mass_kg), "a finite number > 0 (kg)"},
      {"wheel_inertia_kgm2", wheel_inertia_kgm2, Positive(wheel_inertia_kgm2),
       "a finite number > 0 (kg m^2)"},
      {"wheel_armature_kgm2", wheel_armature_kgm2, Positive(wheel_armature_kgm2),
       "a finite number > 0 (kg m^2; a wheel with no rotor inertia spins up in one physics "
       "step)"},
      {"servo_time_constant_s", servo_time_constant_s,
       std::isfinite(servo_time_constant_s) && servo_time_constant_s >= 0,
       "a finite number >= 0 (seconds; 0: servo_gain_nms is the gain)"},
      {"servo_gain_nms", servo_gain_nms, std::isfinite(servo_gain_nms) && servo_gain_nms >= 0,
       "a finite number >= 0 (N m s / rad)"},
      {"torque_limit_nm", torque_limit_nm, Positive(torque_limit_nm),
       "a finite number > 0 (N m)"},
      {"tyre_friction", tyre_friction, Positive(tyre_friction) && tyre_friction <= 100,
       "a number in (0, 100]"},
      {"caster_offset_m", caster_offset_m, Positive(caster_offset_m),
       "a finite number > 0 (m from the axle)"},
      {"caster_gap_m", caster_gap_m, Positive(caster_gap_m) && caster_gap_m < 0.05,
       "a number in (0, 0.05) (m; casters at floor height carry the load)"},
  };
  for (const Rule& r : rules) {
    if (!r.ok) return Reject(error, r.field, Shown(r.value), r.rule);
  }
  if ((servo_time_constant_s > 0) == (servo_gain_nms > 0)) {
    return Reject(error, "servo_time_constant_s", Shown(servo_time_constant_s),
                  "> 0 with servo_gain_nms = 0, or 0 with servo_gain_nms > 0 (one of them)");
  }
  if (caster_count < 0 || caster_count > 2) {
    return Reject(error, "caster_count", std::to_string(caster_count), "0, 1 or 2");
  }
  if (!(contact_time_constant_s >= 2 * physics_step_s) || !std::isfinite(contact_time_constant_s)) {
    return Reject(error, "contact_time_constant_s", Shown(contact_time_constant_s),
                  "a finite number >= 2 physics_step_s = " + Shown(2 * physics_step_s) +
                      " (seconds)");
  }
  return true;
}

nlohmann::json PlantConfig::ToJson() const {
  if (!mjcf_file.empty()) {
    return {{"mjcf_file", mjcf_file},
            {"right_actuator", right_actuator},
            {"left_actuator", left_actuator},
            {"chassis_body", chassis_body}};
  }
  return {{"physics_step_s", physics_step_s},
          {"chassis_mass_kg", chassis_mass_kg},
          {"chassis_inertia_kgm2", chassis_inertia_kgm2},
          {"com_height_m", com_height_m},
          {"com_forward_m", com_forward_m},
          {"wheel_mass_kg", wheel_mass_kg},
          {"wheel_inertia_kgm2", wheel_inertia_kgm2},
          {"wheel_armature_kgm2", wheel_armature_kgm2},
          {"servo_time_constant_s", servo_time_constant_s},
          {"servo_gain_nms", servo_gain_nms},
          {"torque_limit_nm", torque_limit_nm},
          {"tyre_friction", tyre_friction},
          {"caster_count", caster_count},
          {"caster_offset_m", caster_offset_m},
          {"caster_gap_m", caster_gap_m},
          {"contact_time_constant_s", contact_time_constant_s}};
}

PlantConfig PresetPlant(const std::string& name) {
  PlantConfig p;
  p.name = name;
  if (name == "mujoco") return p;
  if (name == "mujoco-stiff") {
    p.servo_time_constant_s = 0.001;
    p.torque_limit_nm = 100.0;
    p.tyre_friction = 10.0;
    p.com_height_m = 0.0;
    return p;
  }
  throw ConfigError("plant '" + name + "': not a preset (" + kPresets +
                    ") nor a .json or .xml file");
}

PlantConfig ParsePlantConfig(const nlohmann::json& json, const std::string& source,
                             const std::string& base_dir) {
  JsonReader in(json, source);
  PlantConfig p;
  if (in.Has("extends")) {
    const std::string preset = in.String("extends");
    if (preset != "mujoco" && preset != "mujoco-stiff") {
      in.Fail("extends", std::string("one of: ") + kPresets);
    }
    p = PresetPlant(preset);
  }
  p.name = source;
  if (in.Has("mjcf_file")) {
    p.mjcf_file = in.String("mjcf_file");
    if (p.mjcf_file.empty()) in.Fail("mjcf_file", "the path of an MJCF file");
    const std::filesystem::path file(p.mjcf_file);
    if (file.is_relative()) p.mjcf_file = (std::filesystem::path(base_dir) / file).string();
    p.right_actuator = in.String("right_actuator", p.right_actuator);
    p.left_actuator = in.String("left_actuator", p.left_actuator);
    p.chassis_body = in.String("chassis_body", p.chassis_body);
    // The file holds the dynamics: a dynamic key beside it would be silently ignored.
    for (const auto& [key, value] : json.items()) {
      if (key != "mjcf_file" && key != "right_actuator" && key != "left_actuator" &&
          key != "chassis_body" && key != "extends") {
        in.Fail(key, "absent with mjcf_file (the MJCF file holds the dynamics; allowed: "
                     "mjcf_file, right_actuator, left_actuator, chassis_body)");
      }
    }
  } else {
    p.physics_step_s = in.Number("physics_step_s", p.physics_step_s);
    p.chassis_mass_kg = in.Number("chassis_mass_kg", p.chassis_mass_kg);
    if (in.Has("chassis_inertia_kgm2")) {
      const nlohmann::json& v =
          in.Raw("chassis_inertia_kgm2", "an array of 3 numbers (roll, pitch, yaw; kg m^2)");
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
          !v[2].is_number()) {
        in.Fail("chassis_inertia_kgm2", "an array of 3 numbers (roll, pitch, yaw; kg m^2)");
      }
      for (int i = 0; i < 3; ++i) p.chassis_inertia_kgm2[i] = v[i].get<double>();
    }
    p.com_height_m = in.Number("com_height_m", p.com_height_m);
    p.com_forward_m = in.Number("com_forward_m", p.com_forward_m);
    p.wheel_mass_kg = in.Number("wheel_mass_kg", p.wheel_mass_kg);
    p.wheel_inertia_kgm2 = in.Number("wheel_inertia_kgm2", p.wheel_inertia_kgm2);
    p.wheel_armature_kgm2 = in.Number("wheel_armature_kgm2", p.wheel_armature_kgm2);
    p.servo_time_constant_s = in.Number("servo_time_constant_s", p.servo_time_constant_s);
    p.servo_gain_nms = in.Number("servo_gain_nms", p.servo_gain_nms);
    // Giving the gain means the gain: the time constant of the preset steps aside.
    if (in.Has("servo_gain_nms") && !in.Has("servo_time_constant_s")) {
      p.servo_time_constant_s = 0.0;
    }
    p.torque_limit_nm = in.Number("torque_limit_nm", p.torque_limit_nm);
    p.tyre_friction = in.Number("tyre_friction", p.tyre_friction);
    p.caster_count = in.Integer("caster_count", p.caster_count);
    p.caster_offset_m = in.Number("caster_offset_m", p.caster_offset_m);
    p.caster_gap_m = in.Number("caster_gap_m", p.caster_gap_m);
    p.contact_time_constant_s = in.Number("contact_time_constant_s", p.contact_time_constant_s);
  }
  in.RejectUnknownKeys();
  std::string error;
  if (!p.IsValid(&error)) {
    // "PlantConfig::field = v; must be ..." -> "source: field = v; must be ..."
    throw ConfigError(source + ": " + error.substr(std::string("PlantConfig::").size()));
  }
  return p;
}

PlantConfig LoadPlantConfig(const std::string& preset_or_path) {
  const std::filesystem::path path(preset_or_path);
  if (path.extension() == ".xml") {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw ConfigError("--plant " + preset_or_path + ": no such MJCF file");
    }
    PlantConfig p;
    p.mjcf_file = preset_or_path;
    p.name = preset_or_path;
    return p;
  }
  if (path.extension() == ".json") {
    const std::optional<nlohmann::json> json = ReadJsonFile(preset_or_path);
    if (!json) throw ConfigError("--plant " + preset_or_path + ": cannot open the file");
    return ParsePlantConfig(*json, preset_or_path, BaseDirOf(preset_or_path));
  }
  return PresetPlant(preset_or_path);
}

}  // namespace kinetune::toolbox

#include "kinetune/toolbox/config/design_overrides.h"

#include <cmath>
#include <functional>
#include <sstream>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

namespace {

// Applies `edit` to every case object of a design's JSON form and parses the result again,
// so that the edited design is checked exactly as a design file is.
DesignConfig EditCases(const DesignConfig& design,
                       const std::function<void(nlohmann::json&)>& edit,
                       const std::string& source) {
  nlohmann::json j = design.ToJson();
  if (j.contains("case")) edit(j["case"]);
  if (j.contains("cases")) {
    for (nlohmann::json& c : j["cases"]) edit(c["case"]);
  }
  for (const char* suite : {"suite", "validation_suite"}) {
    if (j.contains(suite) && j[suite].contains("case")) edit(j[suite]["case"]);
  }
  return ParseDesignConfig(j, source);
}

// The controller objects of a case that carry their own fields (a residual's network too).
void ForEachController(nlohmann::json& c, const std::function<void(nlohmann::json&)>& edit) {
  if (!c.contains("controller")) return;
  edit(c["controller"]);
  if (c["controller"].contains("network")) edit(c["controller"]["network"]);
}

int StepsFor(double steps, double ratio) {
  return std::max(1, static_cast<int>(std::lround(steps * ratio)));
}

}  // namespace

DesignConfig WithRobot(const DesignConfig& design, const nlohmann::json& robot,
                       const std::string& source) {
  if (!robot.is_object()) throw ConfigError(source + ": must be a JSON object of robot fields");
  for (const auto& [key, value] : robot.items()) {
    if (key != "axle_length_m" && key != "wheel_radius_m" && key != "max_wheel_speed_mps" &&
        key != "max_wheel_acceleration_mps2" && key != "actuation_delay_steps" &&
        key != "servo_time_constant_s") {
      throw ConfigError(source + ": unknown key \"" + key +
                        "\"; allowed: axle_length_m, wheel_radius_m, max_wheel_speed_mps, "
                        "max_wheel_acceleration_mps2, actuation_delay_steps, "
                        "servo_time_constant_s");
    }
  }
  const auto edit = [&robot](nlohmann::json& c) {
    for (const auto& [key, value] : robot.items()) c["robot"][key] = value;
    if (!robot.contains("max_wheel_speed_mps")) return;
    ForEachController(c, [&robot](nlohmann::json& controller) {
      if (controller.contains("wheel_speed_limit_mps") &&
          controller["wheel_speed_limit_mps"].get<double>() > 0) {
        controller["wheel_speed_limit_mps"] = robot["max_wheel_speed_mps"];
      }
    });
  };
  return EditCases(design, edit, "design '" + design.name + "' on the robot " + source);
}

DesignConfig WithControlRate(const DesignConfig& design, double hz) {
  if (!(hz > 0 && hz <= 1000) || !std::isfinite(hz)) {
    std::ostringstream os;
    os.precision(17);
    os << "--rate = " << hz << "; must be a control rate in (0, 1000] Hz";
    throw ConfigError(os.str());
  }
  const double dt = 1.0 / hz;
  const auto edit = [dt](nlohmann::json& c) {
    const double ratio = c.at("dt_s").get<double>() / dt;
    c["dt_s"] = dt;
    c["horizon"] = StepsFor(c.at("horizon").get<double>(), ratio);
    ForEachController(c, [ratio](nlohmann::json& controller) {
      if (controller.contains("preview_steps")) {
        controller["preview_steps"] = StepsFor(controller["preview_steps"].get<double>(), ratio);
      }
      if (controller.contains("receding_horizon")) {
        nlohmann::json& h = controller["receding_horizon"];
        h["steps"] = StepsFor(h.at("steps").get<double>(), ratio);
      }
    });
  };
  std::ostringstream source;
  source << "design '" << design.name << "' at " << hz << " Hz";
  return EditCases(design, edit, source.str());
}

}  // namespace kinetune::toolbox

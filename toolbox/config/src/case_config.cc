#include "kinetune/toolbox/config/case_config.h"

#include <cmath>
#include <filesystem>
#include <numbers>

#include "kinetune/models/integrator_registry.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

namespace {

constexpr int kMaxHorizon = 10'000'000;  // 10^7 steps: a bound on memory, not on physics

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const auto& n : names) joined += (joined.empty() ? "" : ", ") + n;
  return joined;
}

// Runs a models-level validator and reports its message against the source.
template <typename Params>
void Validate(const Params& params, const std::string& source) {
  std::string error;
  if (!params.IsValid(&error)) throw ConfigError(source + ": " + error);
}

void ReadController(JsonReader in, ControllerConfig& c, const std::string& source) {
  const std::string type = in.String("type", std::string(c.type()));
  if (type != c.type()) {
    // Another kind starts from its own defaults.
    std::optional<ControllerKind> kind = FindControllerKind(type);
    if (!kind) in.Fail("type", "one of: " + ControllerKindList());
    c.kind = *std::move(kind);
  }
  std::visit([&](auto& k) { k.Read(in, source); }, c.kind);
  if (in.Has("receding_horizon")) {
    JsonReader rh = in.Object("receding_horizon");
    models::RecedingHorizonParams& p = c.receding_horizon;
    p.steps = rh.Integer("steps");
    if (p.steps < 1 || p.steps > models::RecedingHorizonParams::kMaxSteps) {
      rh.Fail("steps", "an integer in 1.." +
                           std::to_string(models::RecedingHorizonParams::kMaxSteps));
    }
    p.rate_weight = rh.Number("rate_weight", 0.0);
    if (!(p.rate_weight >= 0) || !std::isfinite(p.rate_weight)) {
      rh.Fail("rate_weight", "a finite number >= 0");
    }
    p.terminal_weight = rh.Number("terminal_weight", 1.0);
    if (!(p.terminal_weight >= 1) || !std::isfinite(p.terminal_weight)) {
      rh.Fail("terminal_weight", "a finite number >= 1 (1: the last pose counts as the others)");
    }
    p.max_iterations = rh.Integer("max_iterations", p.max_iterations);
    if (p.max_iterations < 1 || p.max_iterations > 1000) {
      rh.Fail("max_iterations", "an integer in 1..1000");
    }
    rh.RejectUnknownKeys();
  }
  in.RejectUnknownKeys();
}

CaseConfig PaperCircle() {
  CaseConfig c;
  c.name = "paper-circle";
  c.timing = {.dt_s = 0.5, .horizon = 126, .reference_lead = 1};
  c.trajectory.type = "circle";
  c.initial_pose = {1.1, -0.5, std::numbers::pi / 2};
  return c;
}

CaseConfig PaperLemniscate() {
  CaseConfig c;
  c.name = "paper-lemniscate";
  c.timing = {.dt_s = 0.5, .horizon = 100, .reference_lead = 1};
  c.trajectory.type = "lemniscate";
  c.initial_pose = {0.7, -0.02, std::numbers::pi / 2};
  return c;
}

}  // namespace

std::vector<std::string> PresetCaseNames() { return {"paper-circle", "paper-lemniscate"}; }

CaseConfig PresetCase(const std::string& name) {
  if (name == "paper-circle") return PaperCircle();
  if (name == "paper-lemniscate") return PaperLemniscate();
  throw ConfigError("case \"" + name + "\" is not a preset; presets: " +
                    JoinNames(PresetCaseNames()) + " (or give the path of a JSON case file)");
}

CaseConfig ParseCaseConfig(const nlohmann::json& json, const std::string& source,
                           const std::string& base_dir) {
  JsonReader in(json, source);
  const std::string extends = in.String("extends", "");
  CaseConfig c = extends.empty() ? CaseConfig{} : PresetCase(extends);
  c.name = in.String("name", extends.empty() ? std::optional<std::string>() : c.name);

  JsonReader robot = in.Object("robot");
  c.robot.axle_length_m = robot.Number("axle_length_m", c.robot.axle_length_m);
  c.robot.wheel_radius_m = robot.Number("wheel_radius_m", c.robot.wheel_radius_m);
  c.actuators.max_wheel_speed_mps =
      robot.Number("max_wheel_speed_mps", c.actuators.max_wheel_speed_mps);
  c.actuators.max_wheel_acceleration_mps2 =
      robot.Number("max_wheel_acceleration_mps2", c.actuators.max_wheel_acceleration_mps2);
  c.actuators.delay_steps = robot.Integer("actuation_delay_steps", c.actuators.delay_steps);
  c.actuators.servo_time_constant_s =
      robot.Number("servo_time_constant_s", c.actuators.servo_time_constant_s);
  robot.RejectUnknownKeys();
  Validate(c.robot, source);
  Validate(c.actuators, source);

  c.timing.dt_s = in.Number("dt_s", c.timing.dt_s);
  if (!(c.timing.dt_s > 0) || !std::isfinite(c.timing.dt_s)) {
    in.Fail("dt_s", "a finite number > 0 (seconds)");
  }
  c.timing.horizon = in.Integer("horizon", c.timing.horizon);
  if (c.timing.horizon < 1 || c.timing.horizon > kMaxHorizon) {
    in.Fail("horizon", "an integer between 1 and " + std::to_string(kMaxHorizon) + " (steps)");
  }

  c.integrator = in.String("integrator", c.integrator);
  const auto integrators = models::IntegratorNames();
  if (std::find(integrators.begin(), integrators.end(), c.integrator) == integrators.end()) {
    in.Fail("integrator", "one of: " + JoinNames(integrators));
  }

  if (in.Has("trajectory")) {
    ReadTrajectoryConfig(in.Object("trajectory"), c.trajectory, source, base_dir);
  }

  JsonReader pose = in.Object("initial_pose");
  c.initial_pose.x = pose.Number("x_m", c.initial_pose.x);
  c.initial_pose.y = pose.Number("y_m", c.initial_pose.y);
  c.initial_pose.theta = pose.Number("theta_rad", c.initial_pose.theta);
  if (!std::isfinite(c.initial_pose.x)) pose.Fail("x_m", "a finite number (m)");
  if (!std::isfinite(c.initial_pose.y)) pose.Fail("y_m", "a finite number (m)");
  if (!std::isfinite(c.initial_pose.theta)) pose.Fail("theta_rad", "a finite number (rad)");
  pose.RejectUnknownKeys();

  if (in.Has("controller")) ReadController(in.Object("controller"), c.controller, source);

  JsonReader objective = in.Object("objective");
  c.timing.reference_lead = objective.Integer("reference_lead", c.timing.reference_lead);
  if (c.timing.reference_lead < 0 || c.timing.reference_lead > 1000) {
    objective.Fail("reference_lead", "an integer between 0 and 1000 (samples)");
  }
  try {
    c.heading =
        models::HeadingModeFromString(objective.String("heading", models::ToString(c.heading)));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(source + ": objective." + e.what());
  }
  ObjectiveTerms& terms = c.objective_terms;
  terms.control_effort_weight =
      objective.Number("control_effort_weight", terms.control_effort_weight);
  if (!(terms.control_effort_weight >= 0) || !std::isfinite(terms.control_effort_weight)) {
    objective.Fail("control_effort_weight", "a finite number >= 0 (0: no effort term)");
  }
  terms.wheel_rate_weight = objective.Number("wheel_rate_weight", terms.wheel_rate_weight);
  if (!(terms.wheel_rate_weight >= 0) || !std::isfinite(terms.wheel_rate_weight)) {
    objective.Fail("wheel_rate_weight", "a finite number >= 0 (0: no wheel-rate term)");
  }
  objective.RejectUnknownKeys();
  if (c.controller.receding_horizon.Enabled() &&
      (c.actuators.delay_steps != 0 || c.actuators.max_wheel_acceleration_mps2 != 0)) {
    // Its model of the robot has neither (receding_horizon.h); it predicts a servo lag.
    throw ConfigError(source + ": controller.receding_horizon needs robot.actuation_delay_steps "
                      "= 0 and robot.max_wheel_acceleration_mps2 = 0");
  }
  in.RejectUnknownKeys();
  return c;
}

CaseConfig LoadCaseConfig(const std::string& name_or_path) {
  const auto presets = PresetCaseNames();
  if (std::find(presets.begin(), presets.end(), name_or_path) != presets.end()) {
    return PresetCase(name_or_path);
  }
  const std::optional<nlohmann::json> json = ReadJsonFile(name_or_path);
  if (!json) {
    throw ConfigError("case \"" + name_or_path + "\" is neither a preset (" +
                      JoinNames(presets) + ") nor a readable JSON file");
  }
  return ParseCaseConfig(*json, name_or_path, BaseDirOf(name_or_path));
}

nlohmann::json CaseConfig::ToJson() const {
  nlohmann::json j;
  j["name"] = name;
  j["robot"] = {{"axle_length_m", robot.axle_length_m},
                {"wheel_radius_m", robot.wheel_radius_m},
                {"max_wheel_speed_mps", actuators.max_wheel_speed_mps},
                {"max_wheel_acceleration_mps2", actuators.max_wheel_acceleration_mps2},
                {"actuation_delay_steps", actuators.delay_steps}};
  // Written only when set, so that the cases without it read and print as they always did.
  if (actuators.HasServoLag()) {
    j["robot"]["servo_time_constant_s"] = actuators.servo_time_constant_s;
  }
  j["dt_s"] = timing.dt_s;
  j["horizon"] = timing.horizon;
  j["integrator"] = integrator;
  j["trajectory"] = trajectory.ToJson();
  j["initial_pose"] = {{"x_m", initial_pose.x}, {"y_m", initial_pose.y},
                       {"theta_rad", initial_pose.theta}};
  nlohmann::json ctl = {{"type", controller.type()}};
  std::visit([&ctl](const auto& k) { k.Write(ctl); }, controller.kind);
  if (controller.receding_horizon.Enabled()) {
    ctl["receding_horizon"] = {{"steps", controller.receding_horizon.steps},
                               {"rate_weight", controller.receding_horizon.rate_weight},
                               {"max_iterations", controller.receding_horizon.max_iterations}};
    // Written only when set, so that the horizons without it read and print as they did.
    if (controller.receding_horizon.terminal_weight != 1.0) {
      ctl["receding_horizon"]["terminal_weight"] = controller.receding_horizon.terminal_weight;
    }
  }
  j["controller"] = ctl;
  j["objective"] = {{"reference_lead", timing.reference_lead},
                    {"heading", models::ToString(heading)},
                    {"control_effort_weight", objective_terms.control_effort_weight},
                    {"wheel_rate_weight", objective_terms.wheel_rate_weight}};
  return j;
}

CaseConfig ResolveCaseValue(const nlohmann::json& value, const std::string& source,
                            const std::string& field, const std::string& base_dir) {
  if (value.is_object()) return ParseCaseConfig(value, source + " (" + field + ")", base_dir);
  if (!value.is_string()) {
    throw ConfigError(source + ": " + field + " = " + value.dump() +
                      "; must be a case preset name (" + JoinNames(PresetCaseNames()) +
                      "), the path of a case file, or a case object {...}");
  }
  const std::string name = value.get<std::string>();
  const auto presets = PresetCaseNames();
  if (std::find(presets.begin(), presets.end(), name) != presets.end()) return PresetCase(name);
  std::filesystem::path path(name);
  if (path.is_relative()) path = std::filesystem::path(base_dir) / path;
  std::error_code error;  // a name the system refuses (e.g. too long) is no case file either
  if (!std::filesystem::is_regular_file(path, error)) {
    throw ConfigError(source + ": " + field + " = " + value.dump() +
                      "; must be a case preset name (" + JoinNames(presets) +
                      ") or the path of a readable case file (relative paths are relative to "
                      "the config file)");
  }
  return LoadCaseConfig(path.string());
}


}  // namespace kinetune::toolbox

#include "kinetune/toolbox/robustness/robustness_options.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

namespace {

void Require(bool ok, const char* option, double value, const char* rule) {
  if (ok) return;
  std::ostringstream os;
  os.precision(17);
  os << option << " = " << value << "; must be " << rule;
  throw ConfigError(os.str());
}

void RequireRange(const char* option, double value, double hi, const char* rule) {
  Require(std::isfinite(value) && value >= 0 && value <= hi, option, value, rule);
}

std::string Shortest(double v) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

}  // namespace

std::string Spread::Text() const {
  return relative ? Shortest(100 * size) + "%" : Shortest(size);
}

nlohmann::json Spread::ToJson() const {
  return {{"size", size}, {"relative", relative}, {"text", Text()}};
}

Spread ParseSpread(const std::string& option, const std::string& text) {
  Spread s;
  std::string number = text;
  s.relative = !number.empty() && number.back() == '%';
  if (s.relative) number.pop_back();
  double v = 0;
  const char* end = number.data() + number.size();
  const auto parsed = std::from_chars(number.data(), end, v);
  constexpr double kMaxRelative = PerturbationSizes::kMaxModelError;
  const bool ok = !number.empty() && parsed.ec == std::errc() && parsed.ptr == end &&
                  std::isfinite(v) && v >= 0 && (!s.relative || v <= 100 * kMaxRelative);
  if (!ok) {
    throw ConfigError(option + " = " + text + "; must be a relative spread in [0%, 90%] (as " +
                      "10%) or an absolute one >= 0 in the parameter's unit (as 0.5)");
  }
  s.size = s.relative ? v / 100 : v;
  return s;
}

PlantSpreads PlantSpreads::None() {
  PlantSpreads none;
  none.chassis_mass = {};
  none.tyre_friction = {};
  none.servo_time_constant = {};
  none.torque_limit = {};
  return none;
}

bool PlantSpreads::IsNone() const {
  return chassis_mass.size == 0 && tyre_friction.size == 0 && servo_time_constant.size == 0 &&
         torque_limit.size == 0;
}

nlohmann::json PlantSpreads::ToJson() const {
  return {{"chassis_mass_kg", chassis_mass.ToJson()},
          {"tyre_friction", tyre_friction.ToJson()},
          {"servo_time_constant_s", servo_time_constant.ToJson()},
          {"torque_limit_nm", torque_limit.ToJson()}};
}

namespace {

void RequireSpread(const char* option, const Spread& s) {
  constexpr double kMaxRelative = PerturbationSizes::kMaxModelError;
  Require(std::isfinite(s.size) && s.size >= 0 && (!s.relative || s.size <= kMaxRelative),
          option, s.size, s.relative ? "a relative spread in [0, 0.9]" : "a spread >= 0");
}

}  // namespace

void RobustnessOptions::Validate() const {
  Require(samples >= 1, "--samples", samples, "an integer >= 1");
  Require(jobs >= 0, "--jobs", jobs, "an integer >= 0 (0: all cores)");
  constexpr double kHuge = kMaxSize;
  RequireRange("--position-offset", position_offset_m, kHuge, "a finite number >= 0 (m)");
  RequireRange("--heading-offset", heading_offset_rad, 3.141592653589793,
               "a number in [0, pi] (rad)");
  // A real length of zero or below is no robot.
  RequireRange("--axle-error", axle_length_error, kMaxModelError, "a fraction in [0, 0.9]");
  RequireRange("--wheel-radius-error", wheel_radius_error, kMaxModelError,
               "a fraction in [0, 0.9]");
  RequireRange("--pose-noise-position", pose_noise_position_m, kHuge,
               "a finite number >= 0 (m, standard deviation)");
  RequireRange("--pose-noise-heading", pose_noise_heading_rad, kHuge,
               "a finite number >= 0 (rad, standard deviation)");
  RequireRange("--wheel-noise", wheel_speed_noise_mps, kHuge,
               "a finite number >= 0 (m/s, standard deviation)");
  Require(std::isfinite(tube_radius_m) && tube_radius_m > 0, "--tube", tube_radius_m,
          "a finite number > 0 (m)");
  RequireSpread("--chassis-mass-spread", plant.chassis_mass);
  RequireSpread("--friction-spread", plant.tyre_friction);
  RequireSpread("--servo-time-constant-spread", plant.servo_time_constant);
  RequireSpread("--torque-limit-spread", plant.torque_limit);
}

void RobustnessOptions::ValidateFor(std::size_t paths) const {
  Validate();
  const std::int64_t runs = static_cast<std::int64_t>(samples) * static_cast<std::int64_t>(paths);
  if (runs > kMaxRuns) {
    throw ConfigError("--samples = " + std::to_string(samples) + "; must be at most " +
                      std::to_string(kMaxRuns / std::max<std::int64_t>(1, paths)) + " on " +
                      std::to_string(paths) + " path(s): at most " + std::to_string(kMaxRuns) +
                      " runs (samples x paths), each run's J is kept for exact quantiles");
  }
}

nlohmann::json RobustnessOptions::ToJson(bool on_plant) const {
  nlohmann::json j = {{"samples", samples}, {"seed", seed}, {"tube_radius_m", tube_radius_m}};
  WriteJson(&j);
  if (on_plant) j["plant_spreads"] = plant.ToJson();
  return j;
}

}  // namespace kinetune::toolbox

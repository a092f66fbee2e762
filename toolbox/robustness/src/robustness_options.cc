#include "kinetune/toolbox/robustness/robustness_options.h"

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
}

nlohmann::json RobustnessOptions::ToJson() const {
  nlohmann::json j = {{"samples", samples}, {"seed", seed}, {"tube_radius_m", tube_radius_m}};
  WriteJson(&j);
  return j;
}

}  // namespace kinetune::toolbox

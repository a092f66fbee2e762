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

bool RobustnessOptions::IsNominal() const {
  return position_offset_m == 0 && heading_offset_rad == 0 && axle_length_error == 0 &&
         wheel_radius_error == 0 && pose_noise_position_m == 0 && pose_noise_heading_rad == 0 &&
         wheel_speed_noise_mps == 0;
}

void RobustnessOptions::Validate() const {
  Require(samples >= 1, "--samples", samples, "an integer >= 1");
  Require(jobs >= 0, "--jobs", jobs, "an integer >= 0 (0: all cores)");
  constexpr double kHuge = 1e6;
  RequireRange("--position-offset", position_offset_m, kHuge, "a finite number >= 0 (m)");
  RequireRange("--heading-offset", heading_offset_rad, 3.141592653589793,
               "a number in [0, pi] (rad)");
  // A real length of zero or below is no robot.
  RequireRange("--axle-error", axle_length_error, 0.9, "a fraction in [0, 0.9]");
  RequireRange("--wheel-radius-error", wheel_radius_error, 0.9, "a fraction in [0, 0.9]");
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
  return {{"samples", samples},
          {"seed", seed},
          {"position_offset_m", position_offset_m},
          {"heading_offset_rad", heading_offset_rad},
          {"axle_length_error", axle_length_error},
          {"wheel_radius_error", wheel_radius_error},
          {"pose_noise_position_m", pose_noise_position_m},
          {"pose_noise_heading_rad", pose_noise_heading_rad},
          {"wheel_speed_noise_mps", wheel_speed_noise_mps},
          {"tube_radius_m", tube_radius_m}};
}

}  // namespace kinetune::toolbox

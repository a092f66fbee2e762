#include "kinetune/toolbox/config/perturbation_sizes.h"

#include <cmath>
#include <numbers>

namespace kinetune::toolbox {

PerturbationSizes PerturbationSizes::Nominal() {
  PerturbationSizes none;
  none.position_offset_m = 0;
  none.heading_offset_rad = 0;
  none.axle_length_error = 0;
  none.wheel_radius_error = 0;
  none.pose_noise_position_m = 0;
  none.pose_noise_heading_rad = 0;
  none.wheel_speed_noise_mps = 0;
  return none;
}

void PerturbationSizes::WriteJson(nlohmann::json* json) const {
  (*json)["position_offset_m"] = position_offset_m;
  (*json)["heading_offset_rad"] = heading_offset_rad;
  (*json)["axle_length_error"] = axle_length_error;
  (*json)["wheel_radius_error"] = wheel_radius_error;
  (*json)["pose_noise_position_m"] = pose_noise_position_m;
  (*json)["pose_noise_heading_rad"] = pose_noise_heading_rad;
  (*json)["wheel_speed_noise_mps"] = wheel_speed_noise_mps;
}

PerturbationSizes ReadPerturbationSizes(JsonReader& in, const PerturbationSizes& fallback) {
  PerturbationSizes s = fallback;
  const auto read = [&in](const char* key, double value, double hi, const char* rule) {
    const double v = in.Number(key, value);
    if (!std::isfinite(v) || !(v >= 0) || !(v <= hi)) in.Fail(key, rule);
    return v;
  };
  constexpr double kHuge = PerturbationSizes::kMaxSize;
  constexpr double kModel = PerturbationSizes::kMaxModelError;
  s.position_offset_m =
      read("position_offset_m", s.position_offset_m, kHuge, "a finite number >= 0 (m)");
  s.heading_offset_rad = read("heading_offset_rad", s.heading_offset_rad, std::numbers::pi,
                              "a number in [0, pi] (rad)");
  s.axle_length_error =
      read("axle_length_error", s.axle_length_error, kModel, "a fraction in [0, 0.9]");
  s.wheel_radius_error =
      read("wheel_radius_error", s.wheel_radius_error, kModel, "a fraction in [0, 0.9]");
  s.pose_noise_position_m = read("pose_noise_position_m", s.pose_noise_position_m, kHuge,
                                 "a finite number >= 0 (m, standard deviation)");
  s.pose_noise_heading_rad = read("pose_noise_heading_rad", s.pose_noise_heading_rad, kHuge,
                                  "a finite number >= 0 (rad, standard deviation)");
  s.wheel_speed_noise_mps = read("wheel_speed_noise_mps", s.wheel_speed_noise_mps, kHuge,
                                 "a finite number >= 0 (m/s, standard deviation)");
  return s;
}

}  // namespace kinetune::toolbox

#include "kinetune/models/circle_trajectory.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "checks.h"

namespace kinetune::models {

bool CircleParams::IsValid(std::string* error) const {
  return internal::CheckPositive(error, "trajectory.radius_m", radius_m) &&
         internal::CheckFinite(error, "trajectory.angular_rate_radps", angular_rate_radps) &&
         internal::CheckFinite(error, "trajectory.center_x_m", center_x_m) &&
         internal::CheckFinite(error, "trajectory.center_y_m", center_y_m);
}

CircleTrajectory::CircleTrajectory(const CircleParams& params)
    : params_(internal::ValidatedOrThrow(params)) {}

ReferenceSample CircleTrajectory::At(double t_s) const {
  const double w = params_.angular_rate_radps;
  const double phase = w * t_s;
  ReferenceSample r;
  // The heading is the direction of motion: the tangent pi/2 ahead of the phase when the
  // circle runs counter-clockwise (w > 0), pi/2 behind it when it runs clockwise; the speed is
  // |R w|, never negative, and the turn rate w carries the direction.
  const double heading = w < 0 ? phase - std::numbers::pi / 2 : std::numbers::pi / 2 + phase;
  r.pose = {params_.center_x_m + params_.radius_m * std::cos(phase),
            params_.center_y_m + params_.radius_m * std::sin(phase), heading};
  r.twist = {params_.radius_m * std::abs(w), w};
  return r;
}

}  // namespace kinetune::models

#include "kinetune/models/lemniscate_trajectory.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "checks.h"

namespace kinetune::models {

bool LemniscateParams::IsValid(std::string* error) const {
  return internal::CheckFinite(error, "trajectory.center_x_m", center_x_m) &&
         internal::CheckFinite(error, "trajectory.center_y_m", center_y_m) &&
         internal::CheckPositive(error, "trajectory.amplitude_x_m", amplitude_x_m) &&
         internal::CheckPositive(error, "trajectory.amplitude_y_m", amplitude_y_m) &&
         internal::CheckPositive(error, "trajectory.period_s", period_s);
}

LemniscateTrajectory::LemniscateTrajectory(const LemniscateParams& params)
    : params_(internal::ValidatedOrThrow(params)) {}

ReferenceSample LemniscateTrajectory::At(double t_s) const {
  const double w = 2 * std::numbers::pi / params_.period_s;
  const double ax = params_.amplitude_x_m;
  const double ay = params_.amplitude_y_m;
  const double dx = ax * w * std::cos(w * t_s);
  const double dy = ay * 2 * w * std::cos(2 * w * t_s);
  const double ddx = -ax * w * w * std::sin(w * t_s);
  const double ddy = -ay * 4 * w * w * std::sin(2 * w * t_s);
  const double speed_sq = dx * dx + dy * dy;
  ReferenceSample r;
  r.pose = {params_.center_x_m + ax * std::sin(w * t_s),
            params_.center_y_m + ay * std::sin(2 * w * t_s), std::atan2(dy, dx)};
  r.twist = {std::sqrt(speed_sq), (dx * ddy - dy * ddx) / speed_sq};
  return r;
}

}  // namespace kinetune::models

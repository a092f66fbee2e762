#include "kinetune/models/diff_drive.h"

#include "checks.h"

namespace kinetune::models {

bool DiffDriveParams::IsValid(std::string* error) const {
  return internal::CheckPositive(error, "robot.axle_length_m", axle_length_m) &&
         internal::CheckPositive(error, "robot.wheel_radius_m", wheel_radius_m);
}

}  // namespace kinetune::models

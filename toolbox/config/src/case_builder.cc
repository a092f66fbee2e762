#include "kinetune/toolbox/config/case_builder.h"

#include "kinetune/models/sampled_trajectory.h"
#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

std::unique_ptr<models::Trajectory> MakeTrajectory(const TrajectoryConfig& config) {
  try {
    if (config.type == "circle") return std::make_unique<models::CircleTrajectory>(config.circle);
    if (config.type == "lemniscate") {
      return std::make_unique<models::LemniscateTrajectory>(config.lemniscate);
    }
    if (config.type == "twist_profile") {
      return std::make_unique<models::TwistProfileTrajectory>(config.twist_profile);
    }
    if (config.type == "csv") {
      return std::make_unique<models::SampledTrajectory>(
          models::SampledTrajectory::FromCsvFile(config.csv_file));
    }
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  throw ConfigError("trajectory.type = \"" + config.type +
                    "\"; must be one of: circle, lemniscate, twist_profile, csv");
}

std::shared_ptr<const std::vector<models::ReferenceSample>> SampleCaseReference(
    const CaseConfig& config) {
  const auto trajectory = MakeTrajectory(config.trajectory);
  try {
    return std::make_shared<const std::vector<models::ReferenceSample>>(models::SampleReference(
        *trajectory, config.timing.dt_s, config.timing.horizon + config.timing.reference_lead,
        config.heading));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(config.name + ": " + e.what());
  }
}

}  // namespace kinetune::toolbox

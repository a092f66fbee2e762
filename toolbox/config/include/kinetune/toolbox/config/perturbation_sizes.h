#pragma once
// How far a real robot may differ from a case's model: its start, its axle length and wheel
// radii, the noise of its pose estimate and of its wheels. Robustness evaluation (kinetune
// robustness) draws its Monte Carlo samples within these sizes; robust design draws the
// perturbed copies of a suite's cases within them (suite_config.h, "perturbations"), so that
// both speak of the same real robots. The defaults are sizes a real small robot shows: a
// start 0.2 m / 0.3 rad off the case's, an axle length and wheel radii 5 % off, a pose
// estimate with 1 cm / 0.01 rad of noise, wheels with 1 cm/s of noise.

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

struct PerturbationSizes {
  double position_offset_m = 0.2;         ///< initial x and y each off by U[-this, this]
  double heading_offset_rad = 0.3;        ///< initial heading off by U[-this, this]
  double axle_length_error = 0.05;        ///< real L = nominal (1 + U[-this, this]) (fraction)
  double wheel_radius_error = 0.05;       ///< per wheel, real Ra = nominal (1 + U[-this, this])
  double pose_noise_position_m = 0.01;    ///< sigma of the measured x and y (m)
  double pose_noise_heading_rad = 0.01;   ///< sigma of the measured heading (rad)
  double wheel_speed_noise_mps = 0.01;    ///< sigma of each wheel's speed (m/s)

  /// The largest model error (axle, wheel radius): a real length of zero or below is no robot.
  static constexpr double kMaxModelError = 0.9;
  /// The largest position offset and noise size accepted (m, rad, m/s).
  static constexpr double kMaxSize = 1e6;

  /// Every size zero: a sample drawn within them is the nominal robot (the case's own start,
  /// model and noiseless sensing and wheels).
  static PerturbationSizes Nominal();
  /// Writes the sizes into `json` under their field names (those ReadPerturbationSizes reads).
  void WriteJson(nlohmann::json* json) const;
};

/// Reads the sizes' fields of `in` (absent ones keep `fallback`'s), each checked against its
/// range: ConfigError naming the field otherwise. Does not reject other keys.
PerturbationSizes ReadPerturbationSizes(JsonReader& in, const PerturbationSizes& fallback = {});

}  // namespace kinetune::toolbox

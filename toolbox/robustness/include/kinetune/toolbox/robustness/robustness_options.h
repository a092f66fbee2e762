#pragma once
// The perturbations of a robustness evaluation (kinetune robustness): how far the real robot
// and its start may differ from the design's model, how noisy its sensing and wheels are, and
// the tube around the path that a run must stay in. Defaults are sizes a real small robot
// shows: a start 0.2 m / 0.3 rad off the case's, an axle length and wheel radii 5 % off,
// a pose estimate with 1 cm / 0.01 rad of noise, wheels with 1 cm/s of noise.

#include <cstdint>

#include <nlohmann/json.hpp>

namespace kinetune::toolbox {

struct RobustnessOptions {
  int samples = 100;              ///< Monte Carlo samples per path (>= 1)
  std::uint64_t seed = 1;         ///< sample i is drawn from the seed and i alone
  int jobs = 0;                   ///< threads; 0: all cores (never changes the numbers)
  double position_offset_m = 0.2;     ///< initial x and y each off by U[-this, this]
  double heading_offset_rad = 0.3;    ///< initial heading off by U[-this, this]
  double axle_length_error = 0.05;    ///< real L = nominal (1 + U[-this, this]) (fraction)
  double wheel_radius_error = 0.05;   ///< per wheel, real Ra = nominal (1 + U[-this, this])
  double pose_noise_position_m = 0.01;    ///< sigma of the measured x and y (m)
  double pose_noise_heading_rad = 0.01;   ///< sigma of the measured heading (rad)
  double wheel_speed_noise_mps = 0.01;    ///< sigma of each wheel's speed (m/s)
  double tube_radius_m = 0.3;  ///< a run leaves the tube around the path when its position
                               ///< error, once within this, exceeds it again (or never
                               ///< comes within it)

  /// True when every perturbation is zero: each sample is the nominal rollout.
  bool IsNominal() const;
  /// ConfigError naming the command-line option, its value and the rule.
  void Validate() const;
  nlohmann::json ToJson() const;
};

}  // namespace kinetune::toolbox

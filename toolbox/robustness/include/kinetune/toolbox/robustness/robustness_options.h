#pragma once
// The options of a robustness evaluation (kinetune robustness): how many samples, their seed,
// the threads, how far the real robot and its start may differ from the design's model and
// how noisy its sensing and wheels are (PerturbationSizes, the sizes robust design draws
// within too), the tube around the path that a run must stay in, and, on a physics plant, how
// far the plant's own dynamics may differ from its config (PlantSpreads).

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/perturbation_sizes.h"

namespace kinetune::toolbox {

/// A parameter off its nominal value by U[-size, size]: relative (real = nominal (1 + u)) or
/// absolute (real = nominal + u, in the parameter's unit).
struct Spread {
  double size = 0;
  bool relative = true;

  /// The real value for the unit draw `unit` in [-1, 1].
  double Apply(double nominal, double unit) const {
    return relative ? nominal * (1.0 + size * unit) : nominal + size * unit;
  }
  /// "10%" (relative) or "0.5" (absolute), as ParseSpread reads it.
  std::string Text() const;
  nlohmann::json ToJson() const;
};

/// A spread as the command line writes it: "10%" is relative (at most 90%), "0.5" absolute
/// (finite, >= 0). ConfigError naming `option` otherwise.
Spread ParseSpread(const std::string& option, const std::string& text);

/// The plant's own parameters a robustness run on a physics plant perturbs, sample by sample
/// (on the model they mean nothing and are not drawn). Defaults: a payload of 10 % of the
/// chassis, floors from 30 % less to 30 % more grip, servos 20 % slower or quicker, motors
/// 10 % weaker or stronger.
struct PlantSpreads {
  Spread chassis_mass{0.1, true};         ///< PlantConfig::chassis_mass_kg
  Spread tyre_friction{0.3, true};        ///< PlantConfig::tyre_friction
  Spread servo_time_constant{0.2, true};  ///< PlantConfig::servo_time_constant_s
  Spread torque_limit{0.1, true};         ///< PlantConfig::torque_limit_nm

  static PlantSpreads None();
  bool IsNone() const;
  nlohmann::json ToJson() const;
};

struct RobustnessOptions : PerturbationSizes {
  int samples = 100;              ///< Monte Carlo samples per path (>= 1)
  std::uint64_t seed = 1;         ///< sample i is drawn from the seed and i alone
  int jobs = 0;                   ///< threads; 0: all cores (never changes the numbers)
  double tube_radius_m = 0.3;  ///< a run leaves the tube around the path when its position
                               ///< error, once within this, exceeds it again (or never
                               ///< comes within it)
  PlantSpreads plant;          ///< drawn on a physics plant only

  /// At most this many runs (samples x paths): each run's J is kept (8 bytes) until the
  /// quantiles are computed, so a larger evaluation is refused before it starts.
  static constexpr std::int64_t kMaxRuns = 10'000'000;

  /// ConfigError naming the command-line option, its value and the rule.
  void Validate() const;
  /// The same, and that samples x `paths` runs fit kMaxRuns (naming --samples).
  void ValidateFor(std::size_t paths) const;
  /// The options; with `on_plant`, the plant's spreads too.
  nlohmann::json ToJson(bool on_plant = false) const;
};

}  // namespace kinetune::toolbox

#pragma once
// The options of a robustness evaluation (kinetune robustness): how many samples, their seed,
// the threads, how far the real robot and its start may differ from the design's model and
// how noisy its sensing and wheels are (PerturbationSizes, the sizes robust design draws
// within too), and the tube around the path that a run must stay in.

#include <cstdint>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/config/perturbation_sizes.h"

namespace kinetune::toolbox {

struct RobustnessOptions : PerturbationSizes {
  int samples = 100;              ///< Monte Carlo samples per path (>= 1)
  std::uint64_t seed = 1;         ///< sample i is drawn from the seed and i alone
  int jobs = 0;                   ///< threads; 0: all cores (never changes the numbers)
  double tube_radius_m = 0.3;  ///< a run leaves the tube around the path when its position
                               ///< error, once within this, exceeds it again (or never
                               ///< comes within it)

  /// ConfigError naming the command-line option, its value and the rule.
  void Validate() const;
  nlohmann::json ToJson() const;
};

}  // namespace kinetune::toolbox

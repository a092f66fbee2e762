#pragma once
// What to do with a coordinate a move pushed outside the box.

#include <span>
#include <string_view>

#include "kinetune/solvers/problem.h"
#include "kinetune/solvers/random.h"

namespace kinetune::solvers {

enum class BoundHandling {
  kClip,          ///< x = min(max(x, lower), upper) (Yang's and Karaboga's reference codes).
  kReflect,       ///< Mirror at the violated bound (folded until inside the box).
  kRandomReinit,  ///< Redraw the offending coordinate uniformly in [lower, upper].
};

/// Brings x into `bounds` coordinate by coordinate. Draws from `rng` only for kRandomReinit and
/// only for coordinates outside the box, so it must be called outside parallel sections.
void ApplyBoundHandling(BoundHandling rule, const Bounds& bounds, std::span<double> x, Rng& rng);

}  // namespace kinetune::solvers

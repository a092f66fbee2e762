#include "kinetune/solvers/bound_handling.h"

#include <algorithm>
#include <cmath>

namespace kinetune::solvers {

namespace {
// Mirrors v into [lo, hi]: the motion is folded back and forth, period 2 (hi - lo).
double Reflect(double v, double lo, double hi) {
  const double width = hi - lo;
  if (width <= 0.0) return lo;
  double t = std::fmod(v - lo, 2.0 * width);
  if (t < 0.0) t += 2.0 * width;
  const double r = t <= width ? lo + t : hi - (t - width);
  return std::clamp(r, lo, hi);  // guards the rounding of fmod at the ends
}
}  // namespace

void ApplyBoundHandling(BoundHandling rule, const Bounds& bounds, std::span<double> x,
                        Rng& rng) {
  for (std::size_t m = 0; m < x.size(); ++m) {
    const double lo = bounds.lower[m];
    const double hi = bounds.upper[m];
    if (x[m] >= lo && x[m] <= hi) continue;
    if (std::isnan(x[m])) {
      // A NaN coordinate (e.g. from inf - inf) has no side to clip to: redraw it.
      x[m] = Uniform(rng, lo, hi);
      continue;
    }
    switch (rule) {
      case BoundHandling::kClip: x[m] = std::clamp(x[m], lo, hi); break;
      case BoundHandling::kReflect: x[m] = Reflect(x[m], lo, hi); break;
      case BoundHandling::kRandomReinit: x[m] = Uniform(rng, lo, hi); break;
    }
  }
}

}  // namespace kinetune::solvers

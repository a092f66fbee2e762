#pragma once
// Where a solver starts: nothing (sample the box), one point, or a whole population.

#include <vector>

namespace kinetune::solvers {

/// Empty: the solver samples its population uniformly in the box (eq. 34) from its seed.
/// One point: it becomes the first individual, the rest are sampled. Several points: they are
/// the first individuals (extra ones are ignored, missing ones are sampled). Points must have
/// the problem's dimension, be finite and lie inside the box.
///
/// `values`, when not empty, holds the already known objective values of `points` (same size);
/// they are trusted and not re-evaluated, which is how a composite hands a population on
/// without paying for it twice.
struct Start {
  std::vector<std::vector<double>> points;
  std::vector<double> values;

  static Start Sample() { return {}; }
  static Start Point(std::vector<double> x) { return Start{{std::move(x)}, {}}; }
  static Start Population(std::vector<std::vector<double>> xs, std::vector<double> fs = {}) {
    return Start{std::move(xs), std::move(fs)};
  }
  bool empty() const { return points.empty(); }
};

}  // namespace kinetune::solvers

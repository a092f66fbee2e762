#pragma once
// Controller parameter vectors of every kind, for the tests that compare a batched or replayed
// path with its one-by-one oracle.

#include <random>
#include <vector>

#include "toolbox/test_vectors.h"

namespace kinetune::toolbox::testing {

/// Uniform in the box, far outside it (saturated nodes), the reference test vector (a smooth,
/// tracking controller; for the paper's 189 weights only), zero, tiny, and weights that make
/// the rollout overflow.
inline std::vector<std::vector<double>> Candidates(int dimension, int random_count,
                                                   unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<std::vector<double>> out;
  for (int c = 0; c < random_count; ++c) {
    std::vector<double> w(dimension);
    const double scale = c % 3 == 0 ? 1.0 : c % 3 == 1 ? 0.2 : 6.0;
    for (double& v : w) v = scale * unit(rng);
    out.push_back(w);
  }
  if (dimension == 189) out.push_back(TestVector());
  out.push_back(std::vector<double>(dimension, 0.0));
  out.push_back(std::vector<double>(dimension, 1e-300));
  std::vector<double> overflow(dimension, 0.0);
  overflow[dimension - 2] = 1e300;
  overflow[dimension - 1] = -1e300;
  out.push_back(overflow);
  out.push_back(std::vector<double>(dimension, 1e200));
  return out;
}

}  // namespace kinetune::toolbox::testing

#pragma once
// Portable random draws on a solver-owned engine. std::uniform_real_distribution is not specified
// bit for bit by the standard, so a seed would give different runs on different standard
// libraries; these helpers fix the mapping from engine output to numbers.

#include <cstdint>
#include <random>

namespace kinetune::solvers {

/// The engine every stochastic solver owns (never a global one): seeded from the `seed` option.
using Rng = std::mt19937_64;

/// U[0, 1) from the top 53 bits of one engine output.
inline double Uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// U[lo, hi] (hi is reached only through rounding).
inline double Uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * Uniform01(rng); }

/// Uniform integer in [0, n), n >= 1. The modulo bias is below n / 2^64, far under any test.
inline int UniformIndex(Rng& rng, int n) {
  return static_cast<int>(rng() % static_cast<std::uint64_t>(n));
}

/// SplitMix64 finaliser: derives independent seeds for the stages of a composite solver.
inline std::uint64_t MixSeed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace kinetune::solvers

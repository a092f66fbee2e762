#pragma once
// sin and cos of many arguments at once with the bits of libm's std::sin and std::cos: the
// batched rollout's heading trigonometry (models/src/libm_sincos-inl.h, where the method and
// its error bound are), callable on arrays so that it can be checked against libm directly.

#include <cstddef>
#include <span>

namespace kinetune::models {

/// sin[i] = std::sin(x[i]) and cos[i] = std::cos(x[i]), bit for bit, for every i (the three
/// spans have the same size). Returns how many of the 2 x.size() values the SIMD path vouched
/// for; libm computed the others. Thread-safe.
std::size_t SinCosAsLibm(std::span<const double> x, std::span<double> sin, std::span<double> cos);

}  // namespace kinetune::models

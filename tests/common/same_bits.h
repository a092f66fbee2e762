#pragma once
// Bit-for-bit equality of doubles, for the tests that compare a fast path with its oracle.

#include <bit>
#include <cmath>
#include <cstdint>

namespace kinetune::toolbox::testing {

/// Equal bits; any two NaNs count as equal (the problems map both to +inf).
inline bool SameBits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace kinetune::toolbox::testing

#pragma once
// The exp kernel shared by the vectorised loops of the models (not installed). Plain IEEE
// arithmetic in a fixed order: the compiler may vectorise it but not change its bits.

#include <bit>
#include <cstdint>

// On x86-64 with GCC a loop marked with this is compiled twice, for the baseline (SSE2) and
// for x86-64-v3 (AVX2), and the loader picks one per machine. FMA contraction is off for the
// whole build, so both clones compute the same bits. Not under ThreadSanitizer: GCC
// instruments the clones' ifunc resolver, which the loader runs before the TSan runtime is
// set up, so every program linking the models crashed at load (scripts/sanitize tsan).
// Highway did not replace these clones: the single rollout's forward pass written with it (the
// hidden nodes four to a vector, with the batch kernel's Exp and Activate, mlp_kernel-inl.h)
// gave the same bits but 134 ns per step against the clone's 125 (`kinetune bench`, the two
// builds in turn, three rounds each).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_THREAD__)
#define KINETUNE_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define KINETUNE_VECTOR_CLONES
#endif

namespace kinetune::models::internal {


// exp(x) = 2^k exp(r), k = round(x / ln 2), r = x - k ln 2 in [-ln2/2, ln2/2]; exp(r) by its
// Taylor series to degree 13 (first omitted term below 1e-17 relative). ln 2 is split in a
// high part with trailing zero bits, so that k * kLn2Hi is exact (Cody and Waite).
constexpr double kLog2e = 1.4426950408889634;
constexpr double kLn2Hi = 6.93145751953125e-1;
constexpr double kLn2Lo = 1.42860682030941723212e-6;
constexpr double kRoundToInteger = 0x1.8p52;  // adding it rounds to the nearest integer
constexpr double kMaxArgument = 700.0;

[[gnu::always_inline]] inline double ClampedExp(double x) {
  // Comparisons that are false for NaN, so NaN passes through.
  x = x < -kMaxArgument ? -kMaxArgument : x;
  x = x > kMaxArgument ? kMaxArgument : x;
  const double shifted = x * kLog2e + kRoundToInteger;
  const double k = shifted - kRoundToInteger;
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  // Estrin's scheme: the same polynomial as Horner's rule in a depth of 5 multiply-adds
  // instead of 13, which is what bounds the loop's speed.
  const double r2 = r * r;
  const double r4 = r2 * r2;
  const double r8 = r4 * r4;
  const double q0 = 1.0 + r;
  const double q1 = 1.0 / 2 + r * (1.0 / 6);
  const double q2 = 1.0 / 24 + r * (1.0 / 120);
  const double q3 = 1.0 / 720 + r * (1.0 / 5040);
  const double q4 = 1.0 / 40320 + r * (1.0 / 362880);
  const double q5 = 1.0 / 3628800 + r * (1.0 / 39916800);
  const double q6 = 1.0 / 479001600 + r * (1.0 / 6227020800);
  const double s0 = q0 + r2 * q1;
  const double s1 = q2 + r2 * q3;
  const double s2 = q4 + r2 * q5;
  const double p = (s0 + r4 * s1) + r8 * (s2 + r4 * q6);
  // The integer k sits in the low mantissa bits of `shifted`; build 2^k's exponent field from it
  // with unsigned (wrapping, never undefined) arithmetic.
  const std::uint64_t k_bits =
      std::bit_cast<std::uint64_t>(shifted) - std::bit_cast<std::uint64_t>(kRoundToInteger);
  const double two_to_k = std::bit_cast<double>((k_bits + 1023) << 52);
  return p * two_to_k;
}


/// 2 / (1 + exp(-d)) - 1.
[[gnu::always_inline]] inline double BipolarSigmoid(double d) {
  return 2.0 / (1.0 + ClampedExp(-d)) - 1.0;
}

}  // namespace kinetune::models::internal

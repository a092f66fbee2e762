#pragma once
// sin and cos of j / 64 for j in [-51, 51], each as a double-double (hi + lo, |lo| <= ulp(hi)/2,
// about 100 bits): the table that libm_sincos-inl.h's vector sin and cos reduce their
// argument with. Built once, on first use, by Taylor series in double-double arithmetic.

namespace kinetune::models::internal {

struct SinCosTable {
  static constexpr int kSteps = 64;  // the table's step is 1 / kSteps
  static constexpr int kHalf = 51;   // j in [-kHalf, kHalf]; pi / 4 * 64 = 50.3
  static constexpr int kEntries = 2 * kHalf + 1;
  // Entry j + kHalf.
  double sin_hi[kEntries], sin_lo[kEntries], cos_hi[kEntries], cos_lo[kEntries];
};

/// The table (thread-safe; built on the first call).
const SinCosTable& TheSinCosTable();

}  // namespace kinetune::models::internal

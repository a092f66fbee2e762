#pragma once
// Sigmoids over a short array of doubles: the 17 hidden nodes of a control step are most of a
// rollout's cost, and libm's exp cannot be vectorised. The kernel below is plain IEEE
// arithmetic (no -ffast-math, no FMA contraction), so every element gets the same bits in the
// SSE2 build and in the AVX2 clone chosen at run time on machines that have it.

namespace kinetune::models {

/// x[i] = exp(x[i]) for x in [-700, 700] (clamped outside; NaN stays NaN). Within 2 ulp of a
/// correctly rounded exp (tested against std::exp).
void ExpInPlace(double* x, int n);

/// d[i] = 2 / (1 + exp(-d[i])) - 1 (eq. 24 with the sign typo fixed).
void BipolarSigmoidInPlace(double* d, int n);

/// d[i] = 1 / (1 + exp(-d[i])).
void LogisticInPlace(double* d, int n);

}  // namespace kinetune::models

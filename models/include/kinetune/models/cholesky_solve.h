#pragma once
// A x = b for a small symmetric positive definite A, by Cholesky A = L L^T: the
// receding horizon's linear solve (receding_horizon.cc), written once with an explicit loop
// order so that the exported horizon (toolbox/export/src/horizon_code.cc emits the same loops
// in C) rounds as the toolbox does. Eigen's LLT blocks and vectorises its loops, whose order C
// code cannot follow; these loops are plain sums in index order, which a compiler may not
// reorder (no -ffast-math, no FMA contraction).

#include <cmath>

namespace kinetune::models {

/// Solves A x = b in place: A is n x n, row-major with row stride `stride` (>= n), of which
/// only the lower triangle is read; it is overwritten by L (lower triangle), b by x. Returns
/// false, and leaves A and b partly overwritten, when a pivot is not > 0 (A is not positive
/// definite, or holds a NaN).
///   L_jj = sqrt(A_jj - sum_{k<j} L_jk^2),  L_ij = (A_ij - sum_{k<j} L_ik L_jk) / L_jj  (i > j)
///   L y = b forward, then L^T x = y backward.
inline bool CholeskySolve(double* a, int n, int stride, double* b) {
  for (int j = 0; j < n; ++j) {
    double* const row_j = a + j * stride;
    double d = row_j[j];
    for (int k = 0; k < j; ++k) d -= row_j[k] * row_j[k];
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    row_j[j] = d;
    for (int i = j + 1; i < n; ++i) {
      double* const row_i = a + i * stride;
      double s = row_i[j];
      for (int k = 0; k < j; ++k) s -= row_i[k] * row_j[k];
      row_i[j] = s / d;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double* const row_i = a + i * stride;
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= row_i[k] * b[k];
    b[i] = s / row_i[i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < n; ++k) s -= a[k * stride + i] * b[k];
    b[i] = s / a[i * stride + i];
  }
  return true;
}

}  // namespace kinetune::models

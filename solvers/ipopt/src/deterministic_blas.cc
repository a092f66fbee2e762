// The three BLAS level-1 reductions Ipopt (and MUMPS) call, defined here so that an Ipopt run
// does not depend on where malloc happened to put its vectors.
//
// Why: Debian's ATLAS (the default libblas.so.3 alternative, pulled in by libceres) sums
// ddot/dasum/dnrm2 in an order that depends on the arrays' address modulo 32 bytes; glibc's
// malloc guarantees 16. The closed loop amplifies the last-bit differences, so the same Ipopt
// run gave J 0.148501 or 0.858835 depending on what the process had allocated before
// (validation/ERRATA.md, section 3, item 16). Defined in the executable that links
// kinetune::solvers_ipopt, these symbols precede every shared library's in the dynamic
// linker's lookup, so Ipopt, MUMPS and ATLAS's own LAPACK all call these: plain left-to-right
// loops, the summation order of the reference BLAS, the same bits at any alignment. The cost
// is nil here (Ipopt's vectors have 189 entries; its time goes to MUMPS' call overhead).
//
// Fortran calling convention (gfortran): every argument by pointer, 32-bit INTEGER (Debian's
// Ipopt and MUMPS use 32-bit indices), the DOUBLE PRECISION result returned in a register.

#include "deterministic_blas.h"

#include <dlfcn.h>

#include <cmath>

namespace {

// Index of element i of a vector with stride inc as the reference BLAS walks it: a negative
// stride starts from the far end.
inline long Element(int n, int inc, int i) {
  return inc >= 0 ? static_cast<long>(i) * inc : static_cast<long>(i - n + 1) * inc;
}

}  // namespace

extern "C" {

double ddot_(const int* n, const double* x, const int* incx, const double* y, const int* incy) {
  double sum = 0.0;
  for (int i = 0; i < *n; ++i) sum += x[Element(*n, *incx, i)] * y[Element(*n, *incy, i)];
  return sum;
}

double dasum_(const int* n, const double* x, const int* incx) {
  if (*incx <= 0) return 0.0;  // the reference BLAS' rule
  double sum = 0.0;
  for (int i = 0; i < *n; ++i) sum += std::fabs(x[static_cast<long>(i) * *incx]);
  return sum;
}

// Scaled sum of squares (Hammarling's scheme, LAPACK's dlassq before 3.10): no overflow or
// underflow for any finite input, unlike sqrt(sum x^2).
double dnrm2_(const int* n, const double* x, const int* incx) {
  if (*n < 1) return 0.0;
  double scale = 0.0;
  double ssq = 1.0;
  for (int i = 0; i < *n; ++i) {
    const double v = x[Element(*n, *incx, i)];
    if (v == 0.0) continue;
    const double a = std::fabs(v);
    if (scale < a) {
      ssq = 1.0 + ssq * (scale / a) * (scale / a);
      scale = a;
    } else {
      ssq += (a / scale) * (a / scale);
    }
  }
  return scale * std::sqrt(ssq);
}

}  // extern "C"

namespace kinetune::solvers {

bool DeterministicBlasInUse() {
  static const bool in_use = [] {
    return dlsym(RTLD_DEFAULT, "ddot_") == reinterpret_cast<void*>(&ddot_) &&
           dlsym(RTLD_DEFAULT, "dasum_") == reinterpret_cast<void*>(&dasum_) &&
           dlsym(RTLD_DEFAULT, "dnrm2_") == reinterpret_cast<void*>(&dnrm2_);
  }();
  return in_use;
}

}  // namespace kinetune::solvers

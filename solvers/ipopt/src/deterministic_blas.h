#pragma once
// kinetune's own ddot_/dasum_/dnrm2_ (deterministic_blas.cc: why they exist).

extern "C" {
double ddot_(const int* n, const double* x, const int* incx, const double* y, const int* incy);
double dasum_(const int* n, const double* x, const int* incx);
double dnrm2_(const int* n, const double* x, const int* incx);
}

namespace kinetune::solvers {

/// True when the process resolves all three routines to the definitions above, so that Ipopt
/// calls them (false, e.g., if another library loaded first defines them, or under an
/// RTLD_DEEPBIND load): IpoptSolver then warns in its Summary that the run may depend on the
/// memory layout.
bool DeterministicBlasInUse();

}  // namespace kinetune::solvers

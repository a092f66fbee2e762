#include "kinetune/models/vector_sigmoid.h"

#include "exp_kernel.h"

namespace kinetune::models {

using internal::ClampedExp;

KINETUNE_VECTOR_CLONES void ExpInPlace(double* x, int n) {
  for (int i = 0; i < n; ++i) x[i] = ClampedExp(x[i]);
}

KINETUNE_VECTOR_CLONES void BipolarSigmoidInPlace(double* d, int n) {
  for (int i = 0; i < n; ++i) d[i] = internal::BipolarSigmoid(d[i]);
}

KINETUNE_VECTOR_CLONES void LogisticInPlace(double* d, int n) {
  for (int i = 0; i < n; ++i) d[i] = 1.0 / (1.0 + ClampedExp(-d[i]));
}

}  // namespace kinetune::models

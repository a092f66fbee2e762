// The network's activations in SIMD lanes, for the batched rollout (batch_rollout.cc):
// exp_kernel.h's ClampedExp and the activations of mlp_forward.cc, operation for operation,
// so that every lane computes the scalar code's bits (the build has no FMA contraction).
//
// Highway's per-target header convention: included once per target by foreach_target.h.

#if defined(KINETUNE_MODELS_MLP_KERNEL_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef KINETUNE_MODELS_MLP_KERNEL_INL_H_
#undef KINETUNE_MODELS_MLP_KERNEL_INL_H_
#else
#define KINETUNE_MODELS_MLP_KERNEL_INL_H_
#endif

#include <cmath>
#include <cstddef>

#include <hwy/highway.h>

#include "exp_kernel.h"
#include "kinetune/models/mlp_structure.h"

HWY_BEFORE_NAMESPACE();
namespace kinetune::models::HWY_NAMESPACE {

namespace hn = hwy::HWY_NAMESPACE;

// The widest vector any target here has, in doubles.
inline constexpr size_t kMlpKernelMaxLanes = HWY_MAX_BYTES / sizeof(double);

// internal::ClampedExp, lane by lane.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V Exp(D d, V x) {
  using namespace internal;  // the kernel's constants
  const hn::RebindToUnsigned<D> du;
#if HWY_ARCH_X86 && HWY_TARGET != HWY_EMU128 && HWY_TARGET != HWY_SCALAR
  // maxpd(a, x) is (a > x ? a : x), NaN x included: the clamps below, in one instruction each.
  x = hn::Max(hn::Set(d, -kMaxArgument), x);
  x = hn::Min(hn::Set(d, kMaxArgument), x);
#else
  x = hn::IfThenElse(hn::Lt(x, hn::Set(d, -kMaxArgument)), hn::Set(d, -kMaxArgument), x);
  x = hn::IfThenElse(hn::Gt(x, hn::Set(d, kMaxArgument)), hn::Set(d, kMaxArgument), x);
#endif
  const V round = hn::Set(d, kRoundToInteger);
  const V shifted = hn::Add(hn::Mul(x, hn::Set(d, kLog2e)), round);
  const V k = hn::Sub(shifted, round);
  const V r = hn::Sub(hn::Sub(x, hn::Mul(k, hn::Set(d, kLn2Hi))), hn::Mul(k, hn::Set(d, kLn2Lo)));
  const V r2 = hn::Mul(r, r);
  const V r4 = hn::Mul(r2, r2);
  const V r8 = hn::Mul(r4, r4);
  const auto term = [&](double a, double b) {
    return hn::Add(hn::Set(d, a), hn::Mul(r, hn::Set(d, b)));
  };
  const V q0 = hn::Add(hn::Set(d, 1.0), r);
  const V q1 = term(1.0 / 2, 1.0 / 6);
  const V q2 = term(1.0 / 24, 1.0 / 120);
  const V q3 = term(1.0 / 720, 1.0 / 5040);
  const V q4 = term(1.0 / 40320, 1.0 / 362880);
  const V q5 = term(1.0 / 3628800, 1.0 / 39916800);
  const V q6 = term(1.0 / 479001600, 1.0 / 6227020800);
  const V s0 = hn::Add(q0, hn::Mul(r2, q1));
  const V s1 = hn::Add(q2, hn::Mul(r2, q3));
  const V s2 = hn::Add(q4, hn::Mul(r2, q5));
  const V p = hn::Add(hn::Add(s0, hn::Mul(r4, s1)), hn::Mul(r8, hn::Add(s2, hn::Mul(r4, q6))));
  const auto k_bits = hn::Sub(hn::BitCast(du, shifted), hn::BitCast(du, round));
  const V two_to_k = hn::BitCast(d, hn::ShiftLeft<52>(hn::Add(k_bits, hn::Set(du, 1023))));
  return hn::Mul(p, two_to_k);
}

template <class D, class V = hn::Vec<D>>
HWY_INLINE V Activate(D d, Activation activation, V z /* d - b1 */) {
  const V one = hn::Set(d, 1.0);
  switch (activation) {
    case Activation::kBipolarSigmoid:
      return hn::Sub(hn::Div(hn::Set(d, 2.0), hn::Add(one, Exp(d, hn::Neg(z)))), one);
    case Activation::kLogistic:
      // mlp_forward.cc computes exp(b1 - d); b1 - d == -(d - b1) exactly in IEEE arithmetic.
      return hn::Div(one, hn::Add(one, Exp(d, hn::Neg(z))));
    case Activation::kTanh: {
      alignas(HWY_MAX_BYTES) double lanes[kMlpKernelMaxLanes];
      hn::Store(z, d, lanes);
      for (size_t l = 0; l < hn::Lanes(d); ++l) lanes[l] = std::tanh(lanes[l]);
      return hn::Load(d, lanes);
    }
  }
  return z;
}

}  // namespace kinetune::models::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // KINETUNE_MODELS_MLP_KERNEL_INL_H_

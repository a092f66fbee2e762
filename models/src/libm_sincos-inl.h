// sin and cos of a vector of doubles, lane by lane the bits libm's std::sin and std::cos
// return, for the batched rollout (batch_rollout.cc): per lane, libm costs about 20 ns a
// heading, as much as the rest of a lane's step.
//
// No vector routine reproduces libm's last bit, but libm's result is known to be within
// 0.548 ulp of the true value (glibc's dbl-64 sin and cos; the most measured here over 27
// million arguments was 0.515). So the true value is computed to about 2^-64 relative (1/2000
// of an ulp) as a double-double hi + lo, hi the nearest double: when |lo| <= 0.44 ulp(hi),
// every other double lies more than 0.5595 ulp from the true value, so libm must return hi.
// Lanes that miss that test (about 12%), arguments beyond 2^19, near a multiple of pi/2 or
// non-finite, and results that are 0, subnormal or a power of two (where the ulp changes)
// are left to libm by the caller (SinCosAsLibm below).
//
// The true value: x = k pi/2 + r (Cody-Waite with pi/2 in three parts; the products exact
// through fused multiply-adds), r = j/64 + t with |t| <= 1/128, and
//   sin r = sin(j/64) cos t + cos(j/64) sin t,  cos r = cos(j/64) cos t - sin(j/64) sin t,
// the sin and cos of j/64 from a double-double table (sincos_table.h), those of t from short
// Taylor polynomials. Targets without a fused multiply-add leave every lane to libm.
//
// Highway's per-target header convention: included once per target by foreach_target.h.

#if defined(KINETUNE_MODELS_LIBM_SINCOS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef KINETUNE_MODELS_LIBM_SINCOS_INL_H_
#undef KINETUNE_MODELS_LIBM_SINCOS_INL_H_
#else
#define KINETUNE_MODELS_LIBM_SINCOS_INL_H_
#endif

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <hwy/highway.h>

#include "sincos_table.h"

HWY_BEFORE_NAMESPACE();
namespace kinetune::models::HWY_NAMESPACE {

namespace hn = hwy::HWY_NAMESPACE;

namespace libm_sincos {

// A double-double: hi + lo.
template <class V>
struct Pair {
  V hi, lo;
};

template <class V>
HWY_INLINE Pair<V> TwoSum(V a, V b) {
  const V s = hn::Add(a, b);
  const V v = hn::Sub(s, a);
  return {s, hn::Add(hn::Sub(a, hn::Sub(s, v)), hn::Sub(b, v))};
}

template <class V>
HWY_INLINE Pair<V> FastTwoSum(V a, V b) {  // |a| >= |b|
  const V s = hn::Add(a, b);
  return {s, hn::Sub(b, hn::Sub(s, a))};
}

template <class V>
HWY_INLINE Pair<V> TwoProduct(V a, V b) {  // exact with a fused multiply-add
  const V p = hn::Mul(a, b);
  return {p, hn::MulSub(a, b, p)};
}

// lo is small enough against hi that libm's result is hi (see the top of the file).
template <class D, class V = hn::Vec<D>>
HWY_INLINE hn::Mask<D> Vouched(D d, Pair<V> v) {
  const hn::RebindToUnsigned<D> du;
  const auto bits = hn::BitCast(du, v.hi);
  const auto exponent = hn::And(bits, hn::Set(du, 0x7FF0000000000000ULL));
  const auto mantissa = hn::And(bits, hn::Set(du, 0x000FFFFFFFFFFFFFULL));
  const V binade = hn::BitCast(d, exponent);  // 2^e for hi in [2^e, 2^(e+1))
  const V limit = hn::Mul(binade, hn::Set(d, 0.44 * 0x1p-52));  // 0.44 ulp(hi)
  const auto normal = hn::And(hn::Ne(exponent, hn::Zero(du)), hn::Ne(mantissa, hn::Zero(du)));
  return hn::And(hn::RebindMask(d, normal), hn::Le(hn::Abs(v.lo), limit));
}

// *sin, *cos = libm's bits in the lanes of *sin_vouched, *cos_vouched; the other lanes hold
// approximations that the caller replaces.
template <class D, class V = hn::Vec<D>>
HWY_INLINE void Compute(D d, V x, const internal::SinCosTable& table, V* sin, V* cos,
                        hn::Mask<D>* sin_vouched, hn::Mask<D>* cos_vouched) {
#if HWY_NATIVE_FMA
  const hn::RebindToSigned<D> di;
  // x = k pi/2 + r, r = rh + rl.
  const V k = hn::Round(hn::Mul(x, hn::Set(d, 0x1.45f306dc9c883p-1)));  // 2/pi
  const Pair<V> p1 = TwoProduct(k, hn::Set(d, 0x1.921fb54442d18p+0));
  const V t = hn::Sub(x, p1.hi);  // exact (Sterbenz: p1 is within a factor 2 of x, or 0)
  const Pair<V> a0 = TwoSum(t, hn::Neg(p1.lo));
  const Pair<V> p2 = TwoProduct(k, hn::Set(d, 0x1.1a62633145c07p-54));
  const Pair<V> a1 = TwoSum(a0.hi, hn::Neg(p2.hi));
  const V rest = hn::Sub(hn::Sub(hn::Add(a0.lo, a1.lo), p2.lo),
                         hn::Mul(k, hn::Set(d, -0x1.f1976b7ed8fbcp-110)));
  const Pair<V> r = FastTwoSum(a1.hi, rest);
  // The reduction's error is about 2^-105 |x|: r must not be too small against x.
  const auto reduced =
      hn::And(hn::Le(hn::Abs(x), hn::Set(d, 0x1p19)),
              hn::Or(hn::Eq(k, hn::Zero(d)),
                     hn::Ge(hn::Abs(r.hi), hn::Mul(hn::Abs(x), hn::Set(d, 0x1p-30)))));
  // r = j/64 + (th + tl); th = rh - j/64 is exact (Sterbenz again).
  const V j = hn::Round(hn::Mul(r.hi, hn::Set(d, internal::SinCosTable::kSteps)));
  const V th = hn::Sub(r.hi, hn::Mul(j, hn::Set(d, 1.0 / internal::SinCosTable::kSteps)));
  const V tl = r.lo;
  // sin t = th + tl + ts, cos t = 1 + tc; |t| <= 2^-7, so the terms left out are below 2^-70.
  const V s = hn::Mul(th, th);
  const auto poly = [&](double c0, double c1, double c2, double c3) HWY_ATTR {
    return hn::MulAdd(s,
                      hn::MulAdd(s, hn::MulAdd(s, hn::Set(d, c3), hn::Set(d, c2)), hn::Set(d, c1)),
                      hn::Set(d, c0));
  };
  const V ts = hn::Mul(hn::Mul(th, s), poly(-1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880));
  const V tc =
      hn::Sub(hn::Mul(s, poly(-1.0 / 2, 1.0 / 24, -1.0 / 720, 1.0 / 40320)), hn::Mul(th, tl));
  const V sin_t_rest = hn::Add(tl, ts);
  // The table's sin and cos of j/64; lanes outside the reduced range read entry 0.
  auto index = hn::ConvertTo(di, j);
  index = hn::IfThenElseZero(hn::RebindMask(di, reduced),
                             hn::Add(index, hn::Set(di, internal::SinCosTable::kHalf)));
  const V sh = hn::GatherIndex(d, table.sin_hi, index);
  const V sl = hn::GatherIndex(d, table.sin_lo, index);
  const V ch = hn::GatherIndex(d, table.cos_hi, index);
  const V cl = hn::GatherIndex(d, table.cos_lo, index);
  // sin r = sh + sl + sh tc + ch (th + sin_t_rest) + cl th (products below 2^-70 dropped).
  const Pair<V> ps = TwoProduct(ch, th);
  const Pair<V> hs = TwoSum(sh, ps.hi);
  const V ls = hn::Add(hs.lo, hn::Add(hn::Add(hn::Add(sl, ps.lo), hn::Mul(sh, tc)),
                                      hn::Add(hn::Mul(ch, sin_t_rest), hn::Mul(cl, th))));
  const Pair<V> sin_r = FastTwoSum(hs.hi, ls);
  // cos r = ch + cl + ch tc - sh (th + sin_t_rest) - sl th.
  const Pair<V> pc = TwoProduct(sh, th);
  const Pair<V> hc = TwoSum(ch, hn::Neg(pc.hi));
  const V lc = hn::Add(hc.lo, hn::Sub(hn::Add(hn::Sub(cl, pc.lo), hn::Mul(ch, tc)),
                                      hn::Add(hn::Mul(sh, sin_t_rest), hn::Mul(sl, th))));
  const Pair<V> cos_r = FastTwoSum(hc.hi, lc);
  // The quadrant k mod 4: (sin, cos) x = (sin r, cos r), (cos r, -sin r), (-sin r, -cos r),
  // (-cos r, sin r).
  const auto quadrant = hn::And(hn::ConvertTo(di, k), hn::Set(di, 3));
  const auto odd = hn::RebindMask(d, hn::Eq(hn::And(quadrant, hn::Set(di, 1)), hn::Set(di, 1)));
  const auto sin_negative = hn::RebindMask(d, hn::Gt(quadrant, hn::Set(di, 1)));
  const auto cos_negative = hn::RebindMask(
      d, hn::Or(hn::Eq(quadrant, hn::Set(di, 1)), hn::Eq(quadrant, hn::Set(di, 2))));
  const auto flip = [&](Pair<V> v, hn::Mask<D> negative) HWY_ATTR {
    return Pair<V>{hn::IfThenElse(negative, hn::Neg(v.hi), v.hi),
                   hn::IfThenElse(negative, hn::Neg(v.lo), v.lo)};
  };
  const Pair<V> sin_x = flip({hn::IfThenElse(odd, cos_r.hi, sin_r.hi),
                              hn::IfThenElse(odd, cos_r.lo, sin_r.lo)}, sin_negative);
  const Pair<V> cos_x = flip({hn::IfThenElse(odd, sin_r.hi, cos_r.hi),
                              hn::IfThenElse(odd, sin_r.lo, cos_r.lo)}, cos_negative);
  *sin = sin_x.hi;
  *cos = cos_x.hi;
  *sin_vouched = hn::And(reduced, Vouched(d, sin_x));
  *cos_vouched = hn::And(reduced, Vouched(d, cos_x));
#else
  (void)table;
  *sin = *cos = x;
  *sin_vouched = *cos_vouched = hn::FirstN(d, 0);
#endif
}

// Replaces *sin and *cos by libm's own values in lanes [0, live) that Compute did not vouch
// for; the lanes from `live` on (a batch's padding) are left as they are.
template <class D, class V = hn::Vec<D>>
HWY_INLINE void CallLibmWhereNotVouched(D d, V x, hn::Mask<D> sin_vouched,
                                        hn::Mask<D> cos_vouched, size_t live, V* sin, V* cos) {
  const auto padding = hn::Not(hn::FirstN(d, live));
  if (hn::AllTrue(d, hn::Or(hn::And(sin_vouched, cos_vouched), padding))) return;
  constexpr size_t kMax = HWY_MAX_BYTES / sizeof(double);
  alignas(HWY_MAX_BYTES) double xs[kMax], ss[kMax], cs[kMax];
  hn::Store(x, d, xs);
  hn::Store(*sin, d, ss);
  hn::Store(*cos, d, cs);
  // The live lanes left to libm, as bit sets (at most 16 lanes), visited lowest first.
  const auto left = [&](hn::Mask<D> vouched) HWY_ATTR {
    uint8_t bytes[8] = {};
    hn::StoreMaskBits(d, hn::AndNot(padding, hn::Not(vouched)), bytes);
    uint64_t bits = 0;
    std::memcpy(&bits, bytes, sizeof bits);
    return bits;
  };
  for (uint64_t bits = left(sin_vouched); bits != 0; bits &= bits - 1) {
    const int l = __builtin_ctzll(bits);
    ss[l] = std::sin(xs[l]);
  }
  for (uint64_t bits = left(cos_vouched); bits != 0; bits &= bits - 1) {
    const int l = __builtin_ctzll(bits);
    cs[l] = std::cos(xs[l]);
  }
  *sin = hn::Load(d, ss);
  *cos = hn::Load(d, cs);
}

}  // namespace libm_sincos

// *sin, *cos = std::sin(x), std::cos(x), lane by lane to the bit in lanes [0, live): the
// vector computation where it vouches for libm's result, libm itself in the other live lanes.
// Lanes from `live` on (padding) get the vector approximation and never cost a libm call.
template <class D, class V = hn::Vec<D>>
HWY_INLINE void SinCosAsLibm(D d, V x, const internal::SinCosTable& table, V* sin, V* cos,
                             size_t live) {
  hn::Mask<D> sin_vouched, cos_vouched;
  libm_sincos::Compute(d, x, table, sin, cos, &sin_vouched, &cos_vouched);
  libm_sincos::CallLibmWhereNotVouched(d, x, sin_vouched, cos_vouched, live, sin, cos);
}

}  // namespace kinetune::models::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // KINETUNE_MODELS_LIBM_SINCOS_INL_H_

// SinCosAsLibm over arrays (libm_sincos.h), per instruction set through Highway's dynamic
// dispatch, as the batched rollout uses it.

#include "kinetune/models/libm_sincos.h"

#include <stdexcept>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "libm_sincos.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "libm_sincos-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kinetune::models::HWY_NAMESPACE {

std::size_t SinCosArraysImpl(const double* x, std::size_t n, double* sin, double* cos) {
  const hn::ScalableTag<double> d;
  const std::size_t lanes = hn::Lanes(d);
  const internal::SinCosTable& table = internal::TheSinCosTable();
  std::size_t vouched = 0;
  for (std::size_t i = 0; i < n; i += lanes) {
    // The tail is padded with zeros, whose lanes are dropped.
    HWY_ALIGN double in[HWY_MAX_BYTES / sizeof(double)] = {};
    HWY_ALIGN double s_out[HWY_MAX_BYTES / sizeof(double)], c_out[HWY_MAX_BYTES / sizeof(double)];
    const std::size_t count = std::min(lanes, n - i);
    for (std::size_t l = 0; l < count; ++l) in[l] = x[i + l];
    const auto v = hn::Load(d, in);
    hn::Vec<decltype(d)> s, c;
    hn::Mask<decltype(d)> s_vouched, c_vouched;
    libm_sincos::Compute(d, v, table, &s, &c, &s_vouched, &c_vouched);
    const auto live = hn::FirstN(d, count);
    vouched +=
        hn::CountTrue(d, hn::And(live, s_vouched)) + hn::CountTrue(d, hn::And(live, c_vouched));
    libm_sincos::CallLibmWhereNotVouched(d, v, s_vouched, c_vouched, count, &s, &c);
    hn::Store(s, d, s_out);
    hn::Store(c, d, c_out);
    for (std::size_t l = 0; l < count; ++l) {
      sin[i + l] = s_out[l];
      cos[i + l] = c_out[l];
    }
  }
  return vouched;
}

}  // namespace kinetune::models::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace kinetune::models {

HWY_EXPORT(SinCosArraysImpl);

std::size_t SinCosAsLibm(std::span<const double> x, std::span<double> sin, std::span<double> cos) {
  if (sin.size() != x.size() || cos.size() != x.size()) {
    throw std::invalid_argument("SinCosAsLibm: x, sin and cos differ in size");
  }
  return HWY_DYNAMIC_DISPATCH(SinCosArraysImpl)(x.data(), x.size(), sin.data(), cos.data());
}

}  // namespace kinetune::models
#endif  // HWY_ONCE

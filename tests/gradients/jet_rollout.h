#pragma once
// Derivatives of a closed-loop rollout by forward-mode automatic differentiation: ceres::Jet
// scalars flowing through the scalar-templated rollout (ClosedLoop<Jet>::Run), kChunk
// parameters per pass. An implementation independent of the hand-written passes (each model's
// step derivatives, chained by toolbox/problem/rollout_derivatives.cc), used to cross-check
// them (tests) and to compare costs (bench).

#include <cmath>
#include <span>
#include <vector>

#include <ceres/jet.h>

#include "kinetune/models/closed_loop.h"

namespace kinetune::testing {

struct JetResult {
  double cost = 0.0;
  std::vector<double> gradient;  ///< dJ/dw
  std::vector<double> jacobian;  ///< d r / dw, (3N x P) row-major, r = e / sqrt(2N) (if asked)
};

/// J, its gradient and (when `with_jacobian`) the residual Jacobian, in ceil(P / kChunk) passes.
template <int kChunk>
JetResult JetDerivatives(const models::ClosedLoop<ceres::Jet<double, kChunk>>& loop,
                         std::span<const double> w, bool with_jacobian) {
  using Jet = ceres::Jet<double, kChunk>;
  const int p = static_cast<int>(w.size());
  const int n = loop.timing().horizon;
  const double factor = 1.0 / std::sqrt(2.0 * n);
  JetResult result;
  result.gradient.assign(p, 0.0);
  if (with_jacobian) result.jacobian.assign(static_cast<std::size_t>(3) * n * p, 0.0);
  std::vector<Jet> params(p);
  for (int start = 0; start < p; start += kChunk) {
    for (int i = 0; i < p; ++i) {
      params[i] = Jet(w[i]);
      if (i >= start && i < start + kChunk) params[i].v[i - start] = 1.0;
    }
    Jet sum(0.0);
    loop.Run(std::span<const Jet>(params), [&](const models::StepRecord<Jet>& s) {
      sum += s.error.x * s.error.x + s.error.y * s.error.y + s.error.theta * s.error.theta;
      if (!with_jacobian) return;
      const Jet* e[3] = {&s.error.x, &s.error.y, &s.error.theta};
      for (int a = 0; a < 3; ++a) {
        double* row = result.jacobian.data() + static_cast<std::size_t>(3 * s.k + a) * p;
        for (int c = 0; c < kChunk && start + c < p; ++c) row[start + c] = factor * e[a]->v[c];
      }
    });
    const Jet cost = sum * (0.5 / n);
    result.cost = cost.a;
    for (int c = 0; c < kChunk && start + c < p; ++c) result.gradient[start + c] = cost.v[c];
  }
  return result;
}

}  // namespace kinetune::testing

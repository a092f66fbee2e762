#pragma once
// CVODE for derivative-carrying scalars (ceres::Jet): the value of q[k+1] comes from CVODE, its
// derivative part from the chain rule through the sample's Jacobian, which CVODES computes by
// forward sensitivities (CvodeIntegrator::AdvanceWithJacobian):
//   dq[k+1] = (d q[k+1] / d q[k]) dq[k] + (d q[k+1] / d (V, Omega)) d(V, Omega)[k].
// With it, ClosedLoop<ceres::Jet<double, N>> rolls out the continuous-time robot and carries
// the exact derivatives of the continuous-time objective with respect to the controller's
// parameters: the sensitivities restart at every sample with the jump the controller's
// Jacobian implies (the Jet parts of the twist): the sensitivity problem of a continuous plant
// under a sampled controller, solved piece by piece between samples.
//
// Header-only, opt-in: include it where Ceres' headers are available. The registry's
// MakeIntegrator<T>("cvode") stays double-only.

#include <ceres/jet.h>

#include <memory>
#include <stdexcept>
#include <string_view>

#include "kinetune/models/cvode_integrator.h"

namespace kinetune::models {

template <int N>
class CvodeJetIntegrator final : public Integrator<ceres::Jet<double, N>> {
 public:
  using Jet = ceres::Jet<double, N>;

  explicit CvodeJetIntegrator(std::shared_ptr<const CvodeIntegrator> cvode)
      : cvode_(std::move(cvode)) {
    if (!cvode_) throw std::invalid_argument("CvodeJetIntegrator: needs a CvodeIntegrator");
  }

  std::string_view Name() const override { return CvodeIntegrator::kName; }
  const CvodeIntegrator& cvode() const { return *cvode_; }

  using Integrator<Jet>::Advance;
  /// Thread-safe (CvodeIntegrator's workspace pool); a failed sample gives NaN value and
  /// derivatives.
  Pose<Jet> Advance(const Pose<Jet>& q, const HeadingTrig<Jet>& /*trig*/, const Twist<Jet>& u,
                    double dt_s) const override {
    StepJacobian j;
    const Pose<double> next =
        cvode_->AdvanceWithJacobian({q.x.a, q.y.a, q.theta.a}, {u.v.a, u.omega.a}, dt_s, &j);
    const Jet* in[5] = {&q.x, &q.y, &q.theta, &u.v, &u.omega};
    const double values[3] = {next.x, next.y, next.theta};
    Jet out[3];
    for (int r = 0; r < 3; ++r) {
      out[r] = Jet(values[r]);
      const double row[5] = {j.d_pose[r][0], j.d_pose[r][1], j.d_pose[r][2], j.d_twist[r][0],
                             j.d_twist[r][1]};
      for (int c = 0; c < 5; ++c) out[r].v += row[c] * in[c]->v;
    }
    return {out[0], out[1], out[2]};
  }

 private:
  std::shared_ptr<const CvodeIntegrator> cvode_;
};

}  // namespace kinetune::models

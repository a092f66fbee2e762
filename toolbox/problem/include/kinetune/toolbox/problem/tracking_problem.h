#pragma once
// A closed-loop rollout seen as a decision-vector problem: x is the controller's parameter
// vector, Evaluate(x) the case's objective: the tracking error J (eq. 38) plus the case's
// optional terms (ObjectiveTerms: control effort, wheel-speed rate; none in the paper). With
// several cases (paths, initial poses) sharing one controller, it is their weighted mean:
// designing over a set is how a controller that generalises beyond the paper's single circle
// is obtained.
//
// Optional capabilities (solvers::Problem): the exact gradient of the objective (reverse
// pass), the residuals r (3N per case, plus 2N per objective term; sum r^2 = the objective)
// with their Jacobian (forward sensitivities) and, on request, constraints on the commanded
// wheel speeds c[k] (the controller's outputs, before the robot's actuators),
// -vmax <= c[k] <= vmax and -amax <= (c[k] - c[k-1]) / dt <= amax (c[-1] = 0), with their
// Jacobian; see rollout_derivatives.h for the derivatives and their conventions at the kinks.

#include <memory>
#include <string>
#include <vector>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/models/closed_loop.h"
#include "kinetune/solvers/problem.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/suite_config.h"
#include "kinetune/toolbox/problem/case_perturbation.h"
#include "kinetune/toolbox/problem/rollout_derivatives.h"

namespace kinetune::toolbox {

struct TrackingCase {
  TrackingCase(std::string case_name, std::shared_ptr<const models::ClosedLoop<double>> case_loop,
               double case_weight = 1.0, ObjectiveTerms case_terms = {},
               std::shared_ptr<const CasePerturbation> case_perturbation = nullptr)
      : name(std::move(case_name)),
        loop(std::move(case_loop)),
        weight(case_weight),
        terms(case_terms),
        perturbation(std::move(case_perturbation)) {}

  std::string name;
  std::shared_ptr<const models::ClosedLoop<double>> loop;
  double weight = 1.0;
  ObjectiveTerms terms;  ///< what this case's objective adds to its J
  /// Null: the nominal loop. Otherwise the case runs on a perturbed real robot
  /// (case_perturbation.h): its objective is that of loop->Run(x, perturbation->loop, ...).
  std::shared_ptr<const CasePerturbation> perturbation;
};

/// The case of `config` (its loop and objective terms) with weight `weight`.
TrackingCase MakeTrackingCase(const CaseConfig& config, double weight = 1.0);

/// Robust design's copies of the suite's case `case_index` (perturbations.Any()):
/// perturbations.samples perturbed copies (MakePerturbedLoop), each of weight `weight`, named
/// "<case>/<sample>". Without perturbations, the case itself.
std::vector<TrackingCase> MakePerturbedTrackingCases(const CaseConfig& config, double weight,
                                                     const SuitePerturbations& perturbations,
                                                     int case_index);

struct TrackingProblemOptions {
  /// > 0: the problem carries the constraints |VR[k]|, |VL[k]| <= this (m/s) on the commanded
  /// wheel speeds of every sample of every case (2N per case), for the solvers that enforce
  /// constraints (ipopt). 0: none.
  double wheel_speed_constraint_mps = 0.0;
  /// > 0: the constraints |c[k] - c[k-1]| / dt <= this (m/s^2) on the commanded wheel speeds
  /// (c[-1] = 0: the robot starts at rest), 2N per case after the speed ones. 0: none.
  double wheel_acceleration_constraint_mps2 = 0.0;
};

class TrackingProblem final : public solvers::Problem {
 public:
  /// All cases must share one controller dimension; weights finite and > 0; the constraint
  /// limit finite and >= 0; a perturbation sized for its case's horizon. Throws
  /// std::invalid_argument otherwise.
  /// `name` is what Name() says (progress lines, Summary::problem, messages); empty: the cases'
  /// names joined by '+'. A problem of many cases says what they are (SuiteLabel).
  explicit TrackingProblem(std::vector<TrackingCase> cases, TrackingProblemOptions options = {},
                           std::string name = {});
  /// One case, built from its config.
  explicit TrackingProblem(const CaseConfig& config, TrackingProblemOptions options = {});

  std::string Name() const override;
  int Dimension() const override { return dimension_; }
  solvers::Bounds GetBounds() const override;

  /// Weighted mean of the cases' objectives (each J, eq. 38, when the case has no objective
  /// terms). Thread-safe, allocation-free. A non-finite x, or a
  /// rollout that overflows, gives +infinity, never NaN. Throws std::invalid_argument when
  /// x.size() != Dimension().
  double Evaluate(std::span<const double> x) const override;

  /// True when every case's controller and integrator have exact derivatives (the MLP and
  /// Kanayama; euler, exact_zoh and, built with SUNDIALS, cvode: CVODES sensitivities per
  /// sample). GradientUnsupportedReason() says why not otherwise.
  /// Evaluate(x) for every candidate, bit for bit, with the rollouts of all candidates and
  /// cases in SIMD lanes (models/batch_rollout.h; loops it does not cover run one by one).
  /// Thread-safe; allocation-free once the calling thread's scratch has grown.
  void EvaluateBatch(std::span<const double* const> candidates,
                     std::span<double> values) const override;
  /// The SIMD width in doubles when some case runs in lanes, else 1.
  int PreferredBatchSize() const override { return batch_width_; }

  bool HasGradient() const override { return derivatives_supported_; }
  const std::string& GradientUnsupportedReason() const { return unsupported_reason_; }
  /// The objective, bit-identical to Evaluate(x), and its exact gradient (reverse pass, about 2-3
  /// rollouts per case; with cvode one sensitivity solve per sample, see bench/cvode_bench).
  /// Cases that share a structure run their forward sweeps side by side in SIMD lanes, blocks
  /// of 2 x lanes at a time, and each reverse pass replays its case's trace: the same bits
  /// (so do the residuals' and the constraints' passes).
  /// Thread-safe; allocation-free once the calling thread's workspace (and, with cvode, the
  /// integrator's sensitivity workspace for that thread) has grown. Where Evaluate gives +infinity
  /// (non-finite x, overflowing rollout) or the gradient is not finite, returns +infinity with the
  /// gradient zeroed. Throws std::invalid_argument on wrong sizes and std::logic_error when
  /// !HasGradient().
  double EvaluateWithGradient(std::span<const double> x,
                              std::span<double> gradient) const override;

  bool HasResiduals() const override { return derivatives_supported_; }
  /// Sum over the cases of 3N: (ex, ey, eth)[k] * sqrt(w_i / sum w) / sqrt(2N), then 2N per
  /// objective term of the case (RolloutDerivatives::NumResiduals), case by case.
  int NumResiduals() const override { return num_residuals_; }
  /// Residuals (sum r^2 = Evaluate(x) up to rounding) and, when `jacobian` is non-empty, their
  /// Jacobian (NumResiduals() x Dimension(), row-major; forward sensitivities). Returns false,
  /// with residuals +infinity and the Jacobian zeroed, where anything is not finite.
  bool EvaluateResiduals(std::span<const double> x, std::span<double> residuals,
                         std::span<double> jacobian) const override;

  /// Per case: 2N when options.wheel_speed_constraint_mps > 0 (commanded VR[0], VL[0], VR[1],
  /// ...), then 2N when options.wheel_acceleration_constraint_mps2 > 0 ((VR[k] - VR[k-1]) / dt,
  /// (VL[k] - VL[k-1]) / dt, ...); 0 without options.
  int NumConstraints() const override { return num_constraints_; }
  solvers::ConstraintBounds GetConstraintBounds() const override;
  /// The constrained values and (when `jacobian` is non-empty) their Jacobian. False where not
  /// finite.
  bool EvaluateConstraints(std::span<const double> x, std::span<double> values,
                           std::span<double> jacobian) const override;

  const std::vector<TrackingCase>& cases() const { return cases_; }
  const TrackingProblemOptions& options() const { return options_; }

 private:
  void CheckSize(std::span<const double> x, const char* method) const;
  // The weighted mean of the cases' objectives from their rollouts' sums (case-major:
  // sums[i * stride + c] is case i of candidate c), in Evaluate's order.
  double CombineCases(const models::RolloutSums* sums, std::size_t stride) const;
  // visit(i, trace) for every case i in order while it returns true; false if one did not.
  // With cases in lanes, a block of 2 x lanes cases first runs at x side by side in SIMD
  // lanes, each keeping the trace its derivative passes replay (null where a case ran alone).
  template <class Visit>
  bool ForEachCase(std::span<const double> x, Visit visit) const;
  // Cases [begin, end) at x side by side in SIMD lanes: traces[i - begin] is case i's trace,
  // in the calling thread's buffer until its next call, or null where the case ran alone.
  void TraceBlock(std::span<const double> x, std::size_t begin, std::size_t end,
                  const double** traces) const;

  std::vector<TrackingCase> cases_;
  std::string name_;
  TrackingProblemOptions options_;
  int dimension_ = 0;
  double total_weight_ = 0;
  // One derivative engine per case (empty when some case is unsupported).
  std::vector<std::shared_ptr<const RolloutDerivatives>> derivatives_;
  bool derivatives_supported_ = false;
  std::string unsupported_reason_;
  int num_residuals_ = 0;
  int num_constraints_ = 0;
  int batch_width_ = 1;
  bool cases_in_lanes_ = false;  // Evaluate runs the cases side by side
};

}  // namespace kinetune::toolbox

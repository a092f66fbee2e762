#pragma once
// The decision-vector problem every kinetune solver works on (pagmo's user-defined problem):
// a dimension, a box and an objective to minimise. Nothing here knows about robots.

#include <span>
#include <string>
#include <vector>

namespace kinetune::solvers {

/// Axis-aligned box lower[i] <= x[i] <= upper[i].
struct Bounds {
  std::vector<double> lower;
  std::vector<double> upper;

  int Dimension() const { return static_cast<int>(lower.size()); }
  /// True when both vectors have the same size, every entry is finite and lower <= upper.
  /// Otherwise fills `error` (if given) with the first offending index and values.
  bool IsValid(std::string* error) const;
};

/// Bounds of general constraints lower[i] <= c_i(x) <= upper[i]; +-infinity for a side that is
/// not bounded.
struct ConstraintBounds {
  std::vector<double> lower;
  std::vector<double> upper;
};

/// A black-box minimisation problem over a flat decision vector.
///
/// Evaluate must be safe to call concurrently from several threads (solvers evaluate
/// populations in parallel). A point at which the objective is undefined (NaN weights, a
/// diverging simulation) evaluates to +infinity, never NaN.
///
/// Batch evaluation, gradient, residuals and constraints are optional capabilities: a solver asks
/// HasGradient() / HasResiduals() / HasConstraints() before it relies on them.
class Problem {
 public:
  virtual ~Problem() = default;

  virtual std::string Name() const = 0;
  virtual int Dimension() const = 0;
  virtual Bounds GetBounds() const = 0;

  /// Objective at x; x.size() == Dimension() is the caller's contract.
  virtual double Evaluate(std::span<const double> x) const = 0;

  /// values[i] = Evaluate(candidates[i]) for every candidate (each Dimension() entries;
  /// values.size() == candidates.size() is the caller's contract), bit for bit whatever the
  /// batch's size or order. The default loops over Evaluate; a problem that can evaluate
  /// several points at once faster (SIMD lanes across candidates) overrides it. Thread-safe.
  virtual void EvaluateBatch(std::span<const double* const> candidates,
                             std::span<double> values) const;
  /// How many candidates one EvaluateBatch call should get to run at full speed (a multiple
  /// of the SIMD width); 1 when batching brings nothing. Callers that split a population
  /// between threads hand each thread blocks of this size. A problem above 1 also lets ABC
  /// evaluate ahead (SolverContext::EvaluateAhead): it may be asked for points that the run
  /// then drops, which are neither counted nor used, so it sees more calls than the run's
  /// evaluations; at 1 it sees exactly those.
  virtual int PreferredBatchSize() const { return 1; }

  virtual bool HasGradient() const { return false; }
  /// Objective at x and its gradient in `gradient` (size Dimension()).
  /// Only called when HasGradient(); the default throws std::logic_error.
  virtual double EvaluateWithGradient(std::span<const double> x,
                                      std::span<double> gradient) const;

  virtual bool HasResiduals() const { return false; }
  /// Number of residuals r such that Evaluate(x) == sum r_i^2 (only when HasResiduals()).
  virtual int NumResiduals() const { return 0; }
  /// Residuals at x, and their Jacobian (row-major, NumResiduals() x Dimension()) when
  /// `jacobian` is non-empty. Returns false where the residuals are not finite.
  /// Only called when HasResiduals(); the default throws std::logic_error.
  virtual bool EvaluateResiduals(std::span<const double> x, std::span<double> residuals,
                                 std::span<double> jacobian) const;

  /// Optional general constraints lower_i <= c_i(x) <= upper_i (bounds may be infinite; equal
  /// bounds make an equality). Only ipopt enforces them; ceres refuses a constrained problem
  /// unless told to ignore the constraints; the metaheuristics see Evaluate only (a penalty in
  /// the objective is the way to bring constraints to them).
  virtual bool HasConstraints() const { return NumConstraints() > 0; }
  virtual int NumConstraints() const { return 0; }
  /// The constraints' bounds, NumConstraints() entries each (only when HasConstraints()).
  virtual ConstraintBounds GetConstraintBounds() const { return {}; }
  /// c(x) in `values`, and its Jacobian (row-major, NumConstraints() x Dimension()) when
  /// `jacobian` is non-empty. Returns false where the constraints are not finite.
  /// Only called when HasConstraints(); the default throws std::logic_error.
  virtual bool EvaluateConstraints(std::span<const double> x, std::span<double> values,
                                   std::span<double> jacobian) const;
};

}  // namespace kinetune::solvers

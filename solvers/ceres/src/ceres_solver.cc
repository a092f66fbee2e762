// The only translation unit of kinetune that includes Ceres' headers.

#include "kinetune/solvers/ceres_solver.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <vector>

#include <ceres/ceres.h>

#include "kinetune/solvers/cfa_abc_then.h"
#include "kinetune/solvers/local_solver.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/solvers/registry_helpers.h"

namespace kinetune::solvers {

namespace {

// One residual block: all of the problem's residuals, one parameter block: all of x.
class ResidualBlock final : public ceres::CostFunction {
 public:
  ResidualBlock(const Problem& problem, int num_residuals, int dimension, LocalSolverRun* run)
      : problem_(problem), m_(num_residuals), n_(dimension), run_(run) {
    set_num_residuals(num_residuals);
    mutable_parameter_block_sizes()->push_back(dimension);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::span<const double> x(parameters[0], static_cast<std::size_t>(n_));
    const std::span<double> r(residuals, static_cast<std::size_t>(m_));
    const bool with_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    const std::span<double> jac =
        with_jacobian ? std::span<double>(jacobians[0], static_cast<std::size_t>(m_) * n_)
                      : std::span<double>();
    // Past the budget the evaluation fails: a trial point Ceres takes as a step of infinite
    // cost, a Jacobian as the end of the run; the callback ends it at the next iteration.
    if (!run_->Admit(with_jacobian ? &LocalEvaluationCounts::jacobian
                                   : &LocalEvaluationCounts::residual)) {
      return false;
    }
    try {
      if (!problem_.EvaluateResiduals(x, r, jac)) {
        ++non_finite_;
        return false;
      }
    } catch (...) {
      // Exceptions must not cross Ceres: kept, the run is aborted at the next iteration
      // callback and the exception rethrown after Solve.
      if (!error_) error_ = std::current_exception();
      return false;
    }
    // Ceres must never see a NaN it would take for a value.
    for (double v : r) {
      if (!std::isfinite(v)) {
        ++non_finite_;
        return false;
      }
    }
    return true;
  }

  std::exception_ptr error() const { return error_; }
  std::int64_t non_finite() const { return non_finite_; }

 private:
  const Problem& problem_;
  const int m_;
  const int n_;
  LocalSolverRun* run_;
  mutable std::exception_ptr error_;
  mutable std::int64_t non_finite_ = 0;
};

class Callback final : public ceres::IterationCallback {
 public:
  Callback(LocalSolverRun& run, const ResidualBlock& block, const std::vector<double>& x,
           double f0)
      : run_(run), block_(block), x_(x), iterate_f_(f0) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (block_.error()) return ceres::SOLVER_ABORT;
    if (s.iteration == 0) return ceres::SOLVER_CONTINUE;  // the start is already recorded
    if (!s.step_is_valid) ++invalid_steps_;
    // update_state_every_iteration: x_ holds the accepted iterate. Its exact objective is
    // evaluated once per accepted step, so that the best point's value is Evaluate's.
    if (s.step_is_successful) iterate_f_ = run_.EvaluateAndOffer(x_);
    if (!run_.EndIteration(iterate_f_)) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    return ceres::SOLVER_CONTINUE;
  }

  std::int64_t invalid_steps() const { return invalid_steps_; }

 private:
  LocalSolverRun& run_;
  const ResidualBlock& block_;
  const std::vector<double>& x_;
  double iterate_f_;
  std::int64_t invalid_steps_ = 0;
};

}  // namespace

const OptionTable<CeresOptions>& CeresOptions::Table() {
  using O = CeresOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendSolverOptionFields(&t);
    t.push_back(EnumField<O, CeresTrustRegion>(
        "trust_region", [](auto& o) -> auto& { return o.trust_region; },
        {{"levenberg_marquardt", CeresTrustRegion::kLevenbergMarquardt},
         {"dogleg", CeresTrustRegion::kDogleg}},
        "trust-region strategy"));
    t.push_back(EnumField<O, CeresDoglegType>(
        "dogleg_type", [](auto& o) -> auto& { return o.dogleg_type; },
        {{"traditional", CeresDoglegType::kTraditional},
         {"subspace", CeresDoglegType::kSubspace}},
        "dogleg variant (trust_region = dogleg)"));
    t.push_back(EnumField<O, CeresLinearSolver>(
        "linear_solver", [](auto& o) -> auto& { return o.linear_solver; },
        {{"dense_qr", CeresLinearSolver::kDenseQr},
         {"dense_normal_cholesky", CeresLinearSolver::kDenseNormalCholesky},
         {"cgnr", CeresLinearSolver::kCgnr}},
        "linear solver of the trust-region subproblem"));
    t.push_back(RealField<O>("function_tolerance",
                             [](auto& o) -> auto& { return o.function_tolerance; },
                             Rule::AtLeast(0), "stop when |cost change| / cost < this"));
    t.push_back(RealField<O>("gradient_tolerance",
                             [](auto& o) -> auto& { return o.gradient_tolerance; },
                             Rule::AtLeast(0), "stop when max |projected gradient| < this"));
    t.push_back(RealField<O>("parameter_tolerance",
                             [](auto& o) -> auto& { return o.parameter_tolerance; },
                             Rule::AtLeast(0), "stop when |step| < this (|x| + this)"));
    t.push_back(RealField<O>("initial_trust_region_radius",
                             [](auto& o) -> auto& { return o.initial_trust_region_radius; },
                             Rule::GreaterThan(0), "initial trust-region radius"));
    t.push_back(IntegerField<O>("max_consecutive_invalid_steps",
                                [](auto& o) -> auto& { return o.max_consecutive_invalid_steps; },
                                Rule::AtLeast(0),
                                "non-finite trial steps in a row that end the run"));
    t.push_back(IntegerField<O>("starts", [](auto& o) -> auto& { return o.starts; },
                                Rule::AtLeast(1), "local runs (multi-start), best kept"));
    t.push_back(RealField<O>("start_scale", [](auto& o) -> auto& { return o.start_scale; },
                             Rule::OpenClosed(0, 1),
                             "sampled starts shrunk towards the box centre by this factor"));
    t.push_back(EnumField<O, LocalRestarts>(
        "restarts", [](auto& o) -> auto& { return o.restarts; },
        {{"none", LocalRestarts::kNone}, {"fill_budget", LocalRestarts::kFillBudget}},
        "fill_budget: restart from new points until the budget is spent, best kept"));
    t.push_back(BoolField<O>("ignore_constraints",
                             [](auto& o) -> auto& { return o.ignore_constraints; },
                             "run on a problem with general constraints, ignoring them"));
    t.push_back(BoolField<O>("progress_to_stdout",
                             [](auto& o) -> auto& { return o.progress_to_stdout; },
                             "print Ceres' per-iteration log"));
    return t;
  }();
  return table;
}

bool CeresOptions::IsValid(std::string* why) const {
  if (!CheckOptionFields(*this, Table(), "CeresOptions", why)) return false;
  if (!CheckLocalRestarts("CeresOptions", restarts, stop, why)) return false;
  if (trust_region == CeresTrustRegion::kDogleg && linear_solver == CeresLinearSolver::kCgnr) {
    if (why != nullptr) {
      *why = "CeresOptions::linear_solver = cgnr; trust_region = dogleg needs an exact solver "
             "(dense_qr or dense_normal_cholesky)";
    }
    return false;
  }
  if (function_tolerance == 0 && gradient_tolerance == 0 && parameter_tolerance == 0 &&
      !stop.IsBounded()) {
    if (why != nullptr) {
      *why = "CeresOptions::max_iterations = 0; with every tolerance 0 and no evaluation or "
             "time limit the run has no end: set one of them > 0";
    }
    return false;
  }
  return true;
}

OptionMap CeresSolver::GetOptions() const {
  return GetOptionFields(options_, CeresOptions::Table());
}

void CeresSolver::Run(SolverContext& context) const {
  if (options_.starts > 1 || options_.restarts == LocalRestarts::kFillBudget) {
    MultiStartOptions ms;
    static_cast<SolverOptions&>(ms) = options_;
    ms.starts = options_.starts;
    ms.start_scale = options_.start_scale;
    ms.fill_budget = options_.restarts == LocalRestarts::kFillBudget;
    CeresOptions single = options_;
    single.starts = 1;
    single.restarts = LocalRestarts::kNone;
    RunMultiStart(context, ms, [single](const StageLimits& limits) {
      CeresOptions o = single;
      ApplyStageLimits(limits, &o);
      return std::make_unique<CeresSolver>(o);
    });
    return;
  }
  RunSingle(context);
}

void CeresSolver::RunSingle(SolverContext& context) const {
  const CeresOptions& o = options_;
  const Problem& problem = context.problem();
  if (!problem.HasResiduals()) {
    context.Stop(TerminationReason::kInvalidProblem,
                 "ceres needs residuals; problem '" + problem.Name() + "' provides none");
    return;
  }
  const int m = problem.NumResiduals();
  const int n = context.dimension();
  if (m < 1) {
    context.Stop(TerminationReason::kInvalidProblem,
                 "ceres: problem '" + problem.Name() + "' declares " + std::to_string(m) +
                     " residuals; needs >= 1");
    return;
  }
  if (problem.HasConstraints() && !o.ignore_constraints) {
    context.Stop(TerminationReason::kInvalidProblem,
                 "ceres cannot enforce the " + std::to_string(problem.NumConstraints()) +
                     " constraints of problem '" + problem.Name() +
                     "'; use ipopt, or set ignore_constraints");
    return;
  }

  LocalSolverRun run(context);
  std::vector<double> x;
  double f0 = 0.0;
  if (!run.Begin(&x, &f0, o.start_scale)) return;

  ResidualBlock block(problem, m, n, &run);
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  ceres_problem.AddResidualBlock(&block, nullptr, x.data());
  const Bounds& bounds = context.bounds();
  for (int i = 0; i < n; ++i) {
    ceres_problem.SetParameterLowerBound(x.data(), i, bounds.lower[i]);
    ceres_problem.SetParameterUpperBound(x.data(), i, bounds.upper[i]);
  }

  Callback callback(run, block, x, f0);
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = o.trust_region == CeresTrustRegion::kDogleg
                                      ? ceres::DOGLEG
                                      : ceres::LEVENBERG_MARQUARDT;
  so.dogleg_type = o.dogleg_type == CeresDoglegType::kSubspace ? ceres::SUBSPACE_DOGLEG
                                                               : ceres::TRADITIONAL_DOGLEG;
  switch (o.linear_solver) {
    case CeresLinearSolver::kDenseQr: so.linear_solver_type = ceres::DENSE_QR; break;
    case CeresLinearSolver::kDenseNormalCholesky:
      so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
      break;
    case CeresLinearSolver::kCgnr: so.linear_solver_type = ceres::CGNR; break;
  }
  so.max_num_iterations =
      o.stop.max_iterations > 0 ? o.stop.max_iterations : std::numeric_limits<int>::max() / 2;
  // The framework's time limit is checked by the callback; Ceres' own bound is a backstop.
  so.max_solver_time_in_seconds = o.stop.time_limit_s > 0 ? o.stop.time_limit_s : 1e9;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.initial_trust_region_radius = o.initial_trust_region_radius;
  so.max_trust_region_radius = std::max(so.max_trust_region_radius, o.initial_trust_region_radius);
  so.max_num_consecutive_invalid_steps = o.max_consecutive_invalid_steps;
  so.num_threads = 1;  // evaluations happen on this thread: deterministic, callbacks safe
  so.minimizer_progress_to_stdout = o.progress_to_stdout;
  so.logging_type = o.progress_to_stdout ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  so.update_state_every_iteration = true;
  so.callbacks.push_back(&callback);
  std::string invalid;
  if (!so.IsValid(&invalid)) {
    context.Stop(TerminationReason::kInvalidOptions, "ceres rejected its options: " + invalid);
    return;
  }

  ceres::Solver::Summary cs;
  ceres::Solve(so, &ceres_problem, &cs);
  if (block.error()) {
    run.Finish(TerminationReason::kProblemError, "the problem threw inside ceres");
    std::rethrow_exception(block.error());
  }

  context.AddCounter("successful_steps", cs.num_successful_steps);
  context.AddCounter("unsuccessful_steps", cs.num_unsuccessful_steps);
  context.AddCounter("invalid_steps", callback.invalid_steps());
  context.AddCounter("non_finite_evaluations", block.non_finite());
  context.AddCounter("linear_solves", cs.num_linear_solves);
  context.AddCounter("ceres.residual_evaluations", cs.num_residual_evaluations);
  context.AddCounter("ceres.jacobian_evaluations", cs.num_jacobian_evaluations);

  LocalOutcome outcome = LocalOutcome::kFailed;
  std::string message;
  switch (cs.termination_type) {
    case ceres::CONVERGENCE:
      outcome = LocalOutcome::kConverged;
      message = "converged (ceres CONVERGENCE): " + cs.message;
      break;
    case ceres::NO_CONVERGENCE:
      outcome = cs.message.find("time") != std::string::npos ? LocalOutcome::kTimeLimit
                                                             : LocalOutcome::kIterationLimit;
      message = "ceres NO_CONVERGENCE: " + cs.message;
      break;
    case ceres::USER_SUCCESS:
      // Our callback asked to stop: the context already holds the rule that fired.
      outcome = LocalOutcome::kStopped;
      message = "ceres stopped by the framework: " + cs.message;
      break;
    case ceres::FAILURE:
    case ceres::USER_FAILURE:
    default:
      message = "ceres FAILURE: " + cs.message;
      if (callback.invalid_steps() > 0 || block.non_finite() > 0) {
        // Trial steps into a region where the residuals are not finite: the run stalls there.
        outcome = LocalOutcome::kStalled;
        message += " (" + std::to_string(block.non_finite()) +
                   " evaluations gave non-finite residuals)";
      }
      break;
  }
  run.Finish(outcome, message);
}

namespace {

using registry_helpers::Configure;
using registry_helpers::Docs;
using registry_helpers::PresetOf;

std::unique_ptr<Solver> MakeCeres(const OptionMap& options, std::string* error) {
  std::string preset;
  if (!PresetOf(options, "ceres", &preset, error)) return nullptr;
  CeresOptions o;
  if (!Configure(&o, "CeresOptions", options, error)) return nullptr;
  return std::make_unique<CeresSolver>(o);
}

std::unique_ptr<Solver> MakeCfaAbcThenCeres(const OptionMap& options, std::string* error) {
  return MakeCfaAbcThen<CeresOptions, CeresSolver>("ceres", "CeresOptions", options, error);
}

}  // namespace

bool RegisterCeresSolvers() {
  static const bool registered = [] {
    // Runs before main(): only this library's own tables may be used here (CfaAbcOptions'
    // table reads globals of another translation unit, not yet initialised at this point).
    const bool a = RegisterSolver("ceres", MakeCeres, Docs(CeresOptions{}));
    const bool b = RegisterSolver("cfa_abc_then_ceres", MakeCfaAbcThenCeres,
                                  CfaAbcThenDocs<CeresOptions>("ceres"),
                                  CfaAbcThenBudgetCaps("ceres"));
    return a && b;
  }();
  return registered;
}

}  // namespace kinetune::solvers

// Pulled in by every consumer of kinetune::solvers_ceres (the target's INTERFACE link option
// -u kinetune_solvers_ceres_registered), so that the registration runs before main().
extern "C" {
extern const bool kinetune_solvers_ceres_registered;
const bool kinetune_solvers_ceres_registered = kinetune::solvers::RegisterCeresSolvers();
}

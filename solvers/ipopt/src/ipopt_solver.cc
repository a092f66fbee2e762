// The only translation unit of kinetune that includes Ipopt's headers.

#include "kinetune/solvers/ipopt_solver.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include "kinetune/solvers/cfa_abc_then.h"
#include "kinetune/solvers/local_solver.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/solvers/registry_helpers.h"

#include "deterministic_blas.h"

namespace kinetune::solvers {

namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr double kIpoptInfinity = 1e20;  // beyond Ipopt's nlp_{lower,upper}_bound_inf (1e19)

// Ipopt's MUMPS interface (and the MPI stub of the sequential MUMPS) keeps process-wide state.
std::mutex& IpoptMutex() {
  static std::mutex mutex;
  return mutex;
}

const char* StatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown status";
}

// The problem seen by Ipopt. Tracks the best point: every evaluated point's exact objective is
// known (eval_f, eval_grad_f); with constraints a point counts only once its constraint values
// are known to be within the tolerance.
class Nlp final : public Ipopt::TNLP {
 public:
  Nlp(const Problem& problem, const Bounds& bounds, std::vector<double> x0, bool constraints,
      double constraint_tolerance, LocalSolverRun& run)
      : problem_(problem),
        bounds_(bounds),
        x0_(std::move(x0)),
        n_(static_cast<int>(x0_.size())),
        m_(constraints ? problem.NumConstraints() : 0),
        tolerance_(constraint_tolerance),
        run_(run),
        gradient_(n_),
        values_(m_),
        jacobian_(static_cast<std::size_t>(m_) * n_) {
    if (m_ > 0) constraint_bounds_ = problem.GetConstraintBounds();
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = m_ * n_;  // dense
    nnz_h_lag = 0;        // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l,
                       Number* g_u) override {
    for (int i = 0; i < n_; ++i) {
      x_l[i] = bounds_.lower[i];
      x_u[i] = bounds_.upper[i];
    }
    for (int j = 0; j < m_; ++j) {
      g_l[j] = std::max(constraint_bounds_.lower[j], -kIpoptInfinity);
      g_u[j] = std::min(constraint_bounds_.upper[j], kIpoptInfinity);
    }
    return true;
  }

  bool get_starting_point(Index, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    std::copy(x0_.begin(), x0_.end(), x);
    return true;
  }

  bool eval_f(Index, const Number* x, bool new_x, Number& obj_value) override {
    return Guard([&] {
      if (new_x) NewPoint(x);
      if (!have_f_) {
        // Past the budget an evaluation fails (Ipopt cuts its step back); the intermediate
        // callback then ends the run.
        if (!run_.Admit(&LocalEvaluationCounts::objective)) return false;
        f_ = problem_.Evaluate(std::span<const double>(x, n_));
        have_f_ = true;
        MaybeOffer(x);
      }
      obj_value = f_;
      return std::isfinite(f_);
    });
  }

  bool eval_grad_f(Index, const Number* x, bool new_x, Number* grad_f) override {
    return Guard([&] {
      if (new_x) NewPoint(x);
      if (!run_.Admit(&LocalEvaluationCounts::gradient)) return false;
      const double f = problem_.EvaluateWithGradient(std::span<const double>(x, n_), gradient_);
      if (!have_f_) {
        f_ = std::isnan(f) ? std::numeric_limits<double>::infinity() : f;
        have_f_ = true;
        MaybeOffer(x);
      }
      std::copy(gradient_.begin(), gradient_.end(), grad_f);
      return std::isfinite(f) && std::all_of(gradient_.begin(), gradient_.end(),
                                             [](double v) { return std::isfinite(v); });
    });
  }

  bool eval_g(Index, const Number* x, bool new_x, Index, Number* g) override {
    return Guard([&] {
      if (new_x) NewPoint(x);
      if (!have_g_) {
        if (!run_.Admit(&LocalEvaluationCounts::constraint)) return false;
        const bool ok = problem_.EvaluateConstraints(std::span<const double>(x, n_), values_, {});
        if (!ok) return false;
        SetViolation();
        MaybeOffer(x);
      }
      std::copy(values_.begin(), values_.end(), g);
      return true;
    });
  }

  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      for (int j = 0; j < m_; ++j) {
        for (int i = 0; i < n_; ++i) {
          iRow[j * n_ + i] = j;
          jCol[j * n_ + i] = i;
        }
      }
      return true;
    }
    return Guard([&] {
      if (new_x) NewPoint(x);
      if (!run_.Admit(&LocalEvaluationCounts::constraint_jacobian)) return false;
      const bool ok =
          problem_.EvaluateConstraints(std::span<const double>(x, n_), values_, jacobian_);
      if (!ok) return false;
      if (!have_g_) {
        SetViolation();
        MaybeOffer(x);
      }
      std::copy(jacobian_.begin(), jacobian_.end(), values);
      return true;
    });
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number*, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {}

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value, Number,
                             Number, Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    if (error_) return false;
    if (mode == Ipopt::RestorationPhaseMode) ++restoration_iterations_;
    if (iter == 0 && mode == Ipopt::RegularMode) return true;  // the start is already recorded
    return run_.EndIteration(mode == Ipopt::RegularMode ? obj_value
                                                        : std::numeric_limits<double>::infinity());
  }

  std::exception_ptr error() const { return error_; }
  bool found_feasible() const { return found_feasible_; }
  void MarkFeasibleStart() { found_feasible_ = true; }
  std::int64_t restoration_iterations() const { return restoration_iterations_; }

 private:
  template <class F>
  bool Guard(F&& f) {
    try {
      return f();
    } catch (...) {
      // Exceptions must not cross Ipopt: kept, the run stops at the next callback and the
      // exception is rethrown after OptimizeTNLP.
      if (!error_) error_ = std::current_exception();
      return false;
    }
  }

  void NewPoint(const Number*) {
    have_f_ = false;
    have_g_ = m_ == 0;
    violation_ = 0.0;
    offered_ = false;
  }

  void SetViolation() {
    double v = 0.0;
    for (int j = 0; j < m_; ++j) {
      v = std::max(v, constraint_bounds_.lower[j] - values_[j]);
      v = std::max(v, values_[j] - constraint_bounds_.upper[j]);
      if (!std::isfinite(values_[j])) v = std::numeric_limits<double>::infinity();
    }
    violation_ = v;
    have_g_ = true;
  }

  void MaybeOffer(const Number* x) {
    if (offered_ || !have_f_ || !have_g_ || !std::isfinite(f_)) return;
    if (m_ > 0 && !(violation_ <= tolerance_)) return;
    offered_ = true;
    found_feasible_ = true;
    run_.Offer(std::span<const double>(x, n_), f_);
  }

  const Problem& problem_;
  const Bounds& bounds_;
  std::vector<double> x0_;
  const int n_;
  const int m_;
  const double tolerance_;
  LocalSolverRun& run_;
  ConstraintBounds constraint_bounds_;
  std::vector<double> gradient_;
  std::vector<double> values_;
  std::vector<double> jacobian_;
  bool have_f_ = false;
  bool have_g_ = false;
  bool offered_ = false;
  bool found_feasible_ = false;
  double f_ = 0.0;
  double violation_ = 0.0;
  std::int64_t restoration_iterations_ = 0;
  std::exception_ptr error_;
};

}  // namespace

const OptionTable<IpoptOptions>& IpoptOptions::Table() {
  using O = IpoptOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendSolverOptionFields(&t);
    t.push_back(RealField<O>("tolerance", [](auto& o) -> auto& { return o.tolerance; },
                             Rule::GreaterThan(0), "Ipopt tol (scaled NLP error)"));
    t.push_back(RealField<O>("acceptable_tolerance",
                             [](auto& o) -> auto& { return o.acceptable_tolerance; },
                             Rule::GreaterThan(0), "Ipopt acceptable_tol"));
    t.push_back(RealField<O>("constraint_tolerance",
                             [](auto& o) -> auto& { return o.constraint_tolerance; },
                             Rule::GreaterThan(0),
                             "Ipopt constr_viol_tol; also the feasibility test of the best point"));
    t.push_back(IntegerField<O>("limited_memory_history",
                                [](auto& o) -> auto& { return o.limited_memory_history; },
                                Rule::AtLeast(1), "L-BFGS pairs kept"));
    t.push_back(EnumField<O, IpoptMuStrategy>(
        "mu_strategy", [](auto& o) -> auto& { return o.mu_strategy; },
        {{"monotone", IpoptMuStrategy::kMonotone}, {"adaptive", IpoptMuStrategy::kAdaptive}},
        "barrier parameter update"));
    t.push_back(RealField<O>("bound_relax_factor",
                             [](auto& o) -> auto& { return o.bound_relax_factor; },
                             Rule::AtLeast(0), "relaxation of the box (0 keeps iterates inside)"));
    t.push_back(IntegerField<O>("print_level", [](auto& o) -> auto& { return o.print_level; },
                                Rule::Closed(0, 12), "Ipopt's output on stdout, 0 = none"));
    t.push_back(BoolField<O>("derivative_test", [](auto& o) -> auto& { return o.derivative_test; },
                             "run Ipopt's first-order derivative checker (printed)"));
    t.push_back(RealField<O>("derivative_test_tolerance",
                             [](auto& o) -> auto& { return o.derivative_test_tolerance; },
                             Rule::GreaterThan(0), "relative error the checker reports"));
    t.push_back(BoolField<O>("use_constraints", [](auto& o) -> auto& { return o.use_constraints; },
                             "apply the problem's general constraints"));
    t.push_back(IntegerField<O>("starts", [](auto& o) -> auto& { return o.starts; },
                                Rule::AtLeast(1), "local runs (multi-start), best kept"));
    t.push_back(RealField<O>("start_scale", [](auto& o) -> auto& { return o.start_scale; },
                             Rule::OpenClosed(0, 1),
                             "sampled starts shrunk towards the box centre by this factor"));
    t.push_back(EnumField<O, LocalRestarts>(
        "restarts", [](auto& o) -> auto& { return o.restarts; },
        {{"none", LocalRestarts::kNone}, {"fill_budget", LocalRestarts::kFillBudget}},
        "fill_budget: restart from new points until the budget is spent, best kept"));
    return t;
  }();
  return table;
}

bool IpoptOptions::IsValid(std::string* why) const {
  if (!CheckOptionFields(*this, Table(), "IpoptOptions", why)) return false;
  return CheckLocalRestarts("IpoptOptions", restarts, stop, why);
}

OptionMap IpoptSolver::GetOptions() const {
  return GetOptionFields(options_, IpoptOptions::Table());
}

void IpoptSolver::Run(SolverContext& context) const {
  if (options_.starts > 1 || options_.restarts == LocalRestarts::kFillBudget) {
    MultiStartOptions ms;
    static_cast<SolverOptions&>(ms) = options_;
    ms.starts = options_.starts;
    ms.start_scale = options_.start_scale;
    ms.fill_budget = options_.restarts == LocalRestarts::kFillBudget;
    ms.stage_thread_safe = false;
    IpoptOptions single = options_;
    single.starts = 1;
    single.restarts = LocalRestarts::kNone;
    RunMultiStart(context, ms, [single](const StageLimits& limits) {
      IpoptOptions o = single;
      ApplyStageLimits(limits, &o);
      return std::make_unique<IpoptSolver>(o);
    });
    return;
  }
  RunSingle(context);
}

void IpoptSolver::RunSingle(SolverContext& context) const {
  const IpoptOptions& o = options_;
  const Problem& problem = context.problem();
  if (!problem.HasGradient()) {
    context.Stop(TerminationReason::kInvalidProblem,
                 "ipopt needs a gradient; problem '" + problem.Name() + "' provides none");
    return;
  }
  const bool constraints = o.use_constraints && problem.HasConstraints();
  if (constraints) {
    const ConstraintBounds cb = problem.GetConstraintBounds();
    const auto m = static_cast<std::size_t>(problem.NumConstraints());
    if (cb.lower.size() != m || cb.upper.size() != m) {
      context.Stop(TerminationReason::kInvalidProblem,
                   "ipopt: problem '" + problem.Name() + "' has " + std::to_string(m) +
                       " constraints but constraint bounds of sizes " +
                       std::to_string(cb.lower.size()) + " and " + std::to_string(cb.upper.size()));
      return;
    }
  }

  LocalSolverRun run(context);
  std::vector<double> x0;
  double f0 = 0.0;
  bool start_feasible = true;
  if (constraints) {
    const ConstraintBounds cb = problem.GetConstraintBounds();
    std::vector<double> values(cb.lower.size());
    const double tolerance = o.constraint_tolerance;
    auto feasible = [&](std::span<const double> x) {
      if (!run.Admit(&LocalEvaluationCounts::constraint)) return start_feasible = false;
      const bool ok = problem.EvaluateConstraints(x, values, {});
      for (std::size_t j = 0; ok && j < values.size(); ++j) {
        if (!(values[j] >= cb.lower[j] - tolerance && values[j] <= cb.upper[j] + tolerance)) {
          start_feasible = false;
        }
      }
      start_feasible = start_feasible && ok;
      return start_feasible;
    };
    if (!run.BeginConstrained(&x0, &f0, o.start_scale, feasible)) return;
  } else if (!run.Begin(&x0, &f0, o.start_scale)) {
    return;
  }

  Ipopt::SmartPtr<Nlp> nlp = new Nlp(problem, context.bounds(), x0, constraints,
                                     o.constraint_tolerance, run);
  if (start_feasible) nlp->MarkFeasibleStart();
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  {
    std::lock_guard<std::mutex> lock(IpoptMutex());
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    Ipopt::SmartPtr<Ipopt::OptionsList> options = app->Options();
    options->SetStringValue("sb", "yes");  // no banner
    options->SetIntegerValue("print_level", o.print_level);
    options->SetStringValue("hessian_approximation", "limited-memory");
    options->SetIntegerValue("limited_memory_max_history", o.limited_memory_history);
    options->SetNumericValue("tol", o.tolerance);
    options->SetNumericValue("acceptable_tol", o.acceptable_tolerance);
    options->SetNumericValue("constr_viol_tol", o.constraint_tolerance);
    options->SetNumericValue("bound_relax_factor", o.bound_relax_factor);
    options->SetStringValue("mu_strategy",
                            o.mu_strategy == IpoptMuStrategy::kAdaptive ? "adaptive" : "monotone");
    options->SetIntegerValue("max_iter", o.stop.max_iterations > 0 ? o.stop.max_iterations
                                                                   : 100000000);
    // The framework's wall-clock limit is checked by the callback; CPU time is a backstop.
    if (o.stop.time_limit_s > 0) options->SetNumericValue("max_cpu_time", o.stop.time_limit_s);
    if (o.derivative_test) {
      options->SetStringValue("derivative_test", "first-order");
      options->SetNumericValue("derivative_test_tol", o.derivative_test_tolerance);
      // At the start itself: Ipopt's default perturbs the test point by up to 10 per
      // coordinate, far into the chaotic part of a closed loop's weight space.
      options->SetNumericValue("point_perturbation_radius", 0.0);
    }
    const Ipopt::ApplicationReturnStatus init = app->Initialize();
    if (init != Ipopt::Solve_Succeeded) {
      context.Stop(TerminationReason::kInvalidOptions,
                   std::string("ipopt rejected its options: ") + StatusName(init));
      return;
    }
    status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  }
  if (nlp->error()) {
    run.Finish(TerminationReason::kProblemError, "the problem threw inside ipopt");
    std::rethrow_exception(nlp->error());
  }
  context.AddCounter("restoration_iterations", nlp->restoration_iterations());
  if (constraints) context.AddCounter("best_is_feasible", nlp->found_feasible() ? 1 : 0);
  const bool deterministic_blas = DeterministicBlasInUse();
  context.AddCounter("deterministic_blas", deterministic_blas ? 1 : 0);

  LocalOutcome outcome = LocalOutcome::kFailed;
  std::string message;
  const std::string name = StatusName(status);
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      outcome = LocalOutcome::kConverged;
      message = "converged (ipopt " + name + ")";
      break;
    case Ipopt::Search_Direction_Becomes_Too_Small:
      outcome = LocalOutcome::kStalled;
      message = "ipopt " + name + ": no further progress possible (not a certified optimum)";
      break;
    case Ipopt::Error_In_Step_Computation:
      // Typically the line search failing at a kink or jump of the objective.
      outcome = LocalOutcome::kStalled;
      message = "ipopt " + name + ": no acceptable step could be computed";
      break;
    case Ipopt::Restoration_Failed:
      outcome = constraints && !nlp->found_feasible() ? LocalOutcome::kFailed
                                                      : LocalOutcome::kStalled;
      message = "ipopt " + name + ": the restoration phase found no acceptable point";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      outcome = LocalOutcome::kIterationLimit;
      message = "ipopt " + name;
      break;
    case Ipopt::Maximum_CpuTime_Exceeded:
      outcome = LocalOutcome::kTimeLimit;
      message = "ipopt " + name;
      break;
    case Ipopt::User_Requested_Stop:
      outcome = LocalOutcome::kStopped;
      message = "ipopt stopped by the framework";
      break;
    case Ipopt::Invalid_Option:
      outcome = LocalOutcome::kInvalidOptions;
      message = "ipopt " + name;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      message = "ipopt " + name + ": the constraints appear infeasible from this start";
      break;
    default:
      message = "ipopt " + name;
      break;
  }
  if (constraints && !nlp->found_feasible()) {
    outcome = outcome == LocalOutcome::kStopped ? outcome : LocalOutcome::kFailed;
    message += "; no point satisfying the constraints was found";
  }
  if (!deterministic_blas) {
    message += "; warning: ddot_/dasum_/dnrm2_ resolve to another BLAS, whose sums may depend "
               "on memory alignment: this run may not repeat bit for bit";
  }
  run.Finish(outcome, message);
}

namespace {

using registry_helpers::Configure;
using registry_helpers::Docs;
using registry_helpers::PresetOf;

std::unique_ptr<Solver> MakeIpopt(const OptionMap& options, std::string* error) {
  std::string preset;
  if (!PresetOf(options, "ipopt", &preset, error)) return nullptr;
  IpoptOptions o;
  if (!Configure(&o, "IpoptOptions", options, error)) return nullptr;
  return std::make_unique<IpoptSolver>(o);
}

std::unique_ptr<Solver> MakeCfaAbcThenIpopt(const OptionMap& options, std::string* error) {
  return MakeCfaAbcThen<IpoptOptions, IpoptSolver>("ipopt", "IpoptOptions", options, error);
}

}  // namespace

bool RegisterIpoptSolvers() {
  static const bool registered = [] {
    // Runs before main(): only this library's own tables may be used here (CfaAbcOptions'
    // table reads globals of another translation unit, not yet initialised at this point).
    const bool a = RegisterSolver("ipopt", MakeIpopt, Docs(IpoptOptions{}));
    const bool b = RegisterSolver("cfa_abc_then_ipopt", MakeCfaAbcThenIpopt,
                                  CfaAbcThenDocs<IpoptOptions>("ipopt"),
                                  CfaAbcThenBudgetCaps("ipopt"));
    return a && b;
  }();
  return registered;
}

}  // namespace kinetune::solvers

extern "C" {
extern const bool kinetune_solvers_ipopt_registered;
const bool kinetune_solvers_ipopt_registered = kinetune::solvers::RegisterIpoptSolvers();
}

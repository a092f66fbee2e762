#include "kinetune/models/cvode_integrator.h"

// CVODES, the CVODE of SUNDIALS with sensitivity analysis: the same solver and API for Advance,
// plus the forward sensitivities AdvanceWithJacobian needs. (One library only: CVODE and
// CVODES export the same symbols and must not be loaded together.)
#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "cvode_unicycle.h"

namespace kinetune::models {

namespace {

// Shortest text that reads back as `v` ("1e-20", not "9.9999999999999995e-21").
std::string Shortest(double v) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v);
  return std::string(buffer.data(), result.ptr);
}

bool Reject(std::string* why, const std::string& field, const std::string& value,
            const std::string& rule) {
  if (why != nullptr) *why = "CvodeOptions::" + field + " = " + value + "; " + rule;
  return false;
}

constexpr double kMinRtol = 1e-15;
constexpr double kMaxRtol = 1e-2;

Pose<double> NanPose() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan, nan};
}

}  // namespace

bool CvodeOptions::IsValid(std::string* why) const {
  if (method != "adams" && method != "bdf") {
    return Reject(why, "method", "\"" + method + "\"", "must be one of: adams, bdf");
  }
  if (!(rtol >= kMinRtol && rtol <= kMaxRtol)) {
    return Reject(why, "rtol", Shortest(rtol),
                  "must be in [" + Shortest(kMinRtol) + ", " + Shortest(kMaxRtol) +
                      "] (tighter than 1e-15 is below double resolution)");
  }
  if (!(atol > 0 && atol <= 1.0)) {
    return Reject(why, "atol", Shortest(atol), "must be in (0, 1]");
  }
  if (max_steps < 1) {
    return Reject(why, "max_steps", std::to_string(max_steps), "must be >= 1");
  }
  const int highest = method == "adams" ? 12 : 5;
  if (max_order < 0 || max_order > highest) {
    return Reject(why, "max_order", std::to_string(max_order),
                  "must be in [0, " + std::to_string(highest) + "] for method \"" + method +
                      "\" (0 = CVODE's default)");
  }
  return true;
}

// One CVODE instance with everything it needs: not reentrant, so used by one thread at a
// time (the pool below hands it out).
struct CvodeWorkspace {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  void* memory = nullptr;
  SUNMatrix jacobian = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  SUNNonlinearSolver nonlinear_solver = nullptr;
  // With forward sensitivities (AdvanceWithJacobian) only: s_p = d d / d p for
  // p = (theta_k, V, Omega), and their corrector.
  bool sensitivities = false;
  N_Vector* sens = nullptr;
  SUNNonlinearSolver sens_solver = nullptr;

  // Read by the right-hand side (cvode_unicycle.h): the twist held over the current sample
  // and the heading at its start.
  Twist<double> twist;
  double start_theta = 0.0;

  // The last error CVODE reported through ErrorHandler (fixed storage: capturing a failure
  // must not allocate).
  std::array<char, 320> error_text{};

  // Written by the one thread using the workspace, read by Stats().
  std::atomic<std::int64_t> advances{0};
  std::atomic<std::int64_t> failures{0};
  std::atomic<std::int64_t> steps{0};
  std::atomic<std::int64_t> rhs_evaluations{0};

  CvodeWorkspace() = default;
  CvodeWorkspace(const CvodeWorkspace&) = delete;
  CvodeWorkspace& operator=(const CvodeWorkspace&) = delete;
  ~CvodeWorkspace() {
    if (memory != nullptr) CVodeFree(&memory);
    if (sens_solver != nullptr) SUNNonlinSolFree(sens_solver);
    if (sens != nullptr) N_VDestroyVectorArray(sens, internal::kNumStepParameters);
    if (linear_solver != nullptr) SUNLinSolFree(linear_solver);
    if (nonlinear_solver != nullptr) SUNNonlinSolFree(nonlinear_solver);
    if (jacobian != nullptr) SUNMatDestroy(jacobian);
    if (y != nullptr) N_VDestroy(y);
    if (context != nullptr) SUNContext_Free(&context);
  }
};

namespace {

// CVODE's callbacks; the mathematics is in cvode_unicycle.h.
int UnicycleRhs(realtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  const auto* w = static_cast<const CvodeWorkspace*>(user_data);
  internal::UnicycleDisplacementRhs(w->start_theta, w->twist, NV_DATA_S(y), NV_DATA_S(ydot));
  return 0;
}

int UnicycleJacobian(realtype /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* user_data,
                     N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
  const auto* w = static_cast<const CvodeWorkspace*>(user_data);
  double j[3][3];
  internal::UnicycleDisplacementJacobian(w->start_theta, w->twist, NV_DATA_S(y), j);
  for (sunindextype r = 0; r < 3; ++r) {
    for (sunindextype c = 0; c < 3; ++c) SM_ELEMENT_D(jac, r, c) = j[r][c];
  }
  return 0;
}

int UnicycleSensitivityRhs(int ns, realtype /*t*/, N_Vector y, N_Vector /*ydot*/, N_Vector* ys,
                           N_Vector* ysdot, void* user_data, N_Vector /*tmp1*/, N_Vector /*tmp2*/) {
  const auto* w = static_cast<const CvodeWorkspace*>(user_data);
  for (int i = 0; i < ns; ++i) {
    internal::UnicycleSensitivityRhs(w->start_theta, w->twist, NV_DATA_S(y), i, NV_DATA_S(ys[i]),
                                     NV_DATA_S(ysdot[i]));
  }
  return 0;
}

// Keeps CVODE's messages (it would print them to stderr) for Stats().last_failure.
void ErrorHandler(int error_code, const char* /*module*/, const char* function, char* message,
                  void* user_data) {
  if (error_code >= 0) return;  // warnings (e.g. "t + h = t") are not failures
  auto* w = static_cast<CvodeWorkspace*>(user_data);
  std::snprintf(w->error_text.data(), w->error_text.size(), "%s: %s",
                function != nullptr ? function : "?", message != nullptr ? message : "");
}

// CVodeGetReturnFlagName mallocs its answer; this table does not (failures must not allocate).
const char* FlagName(int flag) {
  switch (flag) {
#define KINETUNE_CVODE_FLAG(name) \
  case name:                      \
    return #name;
    KINETUNE_CVODE_FLAG(CV_SUCCESS)
    KINETUNE_CVODE_FLAG(CV_TSTOP_RETURN)
    KINETUNE_CVODE_FLAG(CV_ROOT_RETURN)
    KINETUNE_CVODE_FLAG(CV_WARNING)
    KINETUNE_CVODE_FLAG(CV_TOO_MUCH_WORK)
    KINETUNE_CVODE_FLAG(CV_TOO_MUCH_ACC)
    KINETUNE_CVODE_FLAG(CV_ERR_FAILURE)
    KINETUNE_CVODE_FLAG(CV_CONV_FAILURE)
    KINETUNE_CVODE_FLAG(CV_LINIT_FAIL)
    KINETUNE_CVODE_FLAG(CV_LSETUP_FAIL)
    KINETUNE_CVODE_FLAG(CV_LSOLVE_FAIL)
    KINETUNE_CVODE_FLAG(CV_RHSFUNC_FAIL)
    KINETUNE_CVODE_FLAG(CV_FIRST_RHSFUNC_ERR)
    KINETUNE_CVODE_FLAG(CV_REPTD_RHSFUNC_ERR)
    KINETUNE_CVODE_FLAG(CV_UNREC_RHSFUNC_ERR)
    KINETUNE_CVODE_FLAG(CV_RTFUNC_FAIL)
    KINETUNE_CVODE_FLAG(CV_NLS_INIT_FAIL)
    KINETUNE_CVODE_FLAG(CV_NLS_SETUP_FAIL)
    KINETUNE_CVODE_FLAG(CV_CONSTR_FAIL)
    KINETUNE_CVODE_FLAG(CV_NLS_FAIL)
    KINETUNE_CVODE_FLAG(CV_MEM_FAIL)
    KINETUNE_CVODE_FLAG(CV_MEM_NULL)
    KINETUNE_CVODE_FLAG(CV_ILL_INPUT)
    KINETUNE_CVODE_FLAG(CV_NO_MALLOC)
    KINETUNE_CVODE_FLAG(CV_BAD_K)
    KINETUNE_CVODE_FLAG(CV_BAD_T)
    KINETUNE_CVODE_FLAG(CV_BAD_DKY)
    KINETUNE_CVODE_FLAG(CV_TOO_CLOSE)
    KINETUNE_CVODE_FLAG(CV_VECTOROP_ERR)
    KINETUNE_CVODE_FLAG(CV_CONTEXT_ERR)
#undef KINETUNE_CVODE_FLAG
    default:
      return "an unknown CVODE flag";
  }
}

// The CVLS (linear solver interface) flags overlap the CV_ ones numerically.
const char* LinearSolverFlagName(int flag) {
  switch (flag) {
    case CVLS_MEM_NULL:
      return "CVLS_MEM_NULL";
    case CVLS_LMEM_NULL:
      return "CVLS_LMEM_NULL";
    case CVLS_ILL_INPUT:
      return "CVLS_ILL_INPUT";
    case CVLS_MEM_FAIL:
      return "CVLS_MEM_FAIL";
    case CVLS_SUNMAT_FAIL:
      return "CVLS_SUNMAT_FAIL";
    case CVLS_SUNLS_FAIL:
      return "CVLS_SUNLS_FAIL";
    default:
      return "an unknown CVLS flag";
  }
}

enum class FlagKind { kCvode, kLinearSolver, kSundials };

// Throws std::runtime_error naming the call when `flag` is a failure.
void CheckSetup(int flag, const char* call, FlagKind kind = FlagKind::kCvode) {
  if (flag < 0) {
    const char* name = kind == FlagKind::kCvode          ? FlagName(flag)
                       : kind == FlagKind::kLinearSolver ? LinearSolverFlagName(flag)
                                                         : "an error";
    throw std::runtime_error(std::string("CvodeIntegrator: ") + call + " failed with " + name +
                             " (" + std::to_string(flag) + ")");
  }
}

template <typename P>
P* CheckNotNull(P* p, const char* call) {
  if (p == nullptr) {
    throw std::runtime_error(std::string("CvodeIntegrator: ") + call + " returned NULL");
  }
  return p;
}

std::unique_ptr<CvodeWorkspace> MakeWorkspace(const CvodeOptions& options, bool sensitivities) {
  auto w = std::make_unique<CvodeWorkspace>();
  w->sensitivities = sensitivities;
  CheckSetup(SUNContext_Create(nullptr, &w->context), "SUNContext_Create", FlagKind::kSundials);
  w->y = CheckNotNull(N_VNew_Serial(3, w->context), "N_VNew_Serial");
  N_VConst(0.0, w->y);
  const bool adams = options.method == "adams";
  w->memory = CheckNotNull(CVodeCreate(adams ? CV_ADAMS : CV_BDF, w->context), "CVodeCreate");
  CheckSetup(CVodeSetErrHandlerFn(w->memory, ErrorHandler, w.get()), "CVodeSetErrHandlerFn");
  CheckSetup(CVodeInit(w->memory, UnicycleRhs, 0.0, w->y), "CVodeInit");
  CheckSetup(CVodeSetUserData(w->memory, w.get()), "CVodeSetUserData");
  CheckSetup(CVodeSStolerances(w->memory, options.rtol, options.atol), "CVodeSStolerances");
  CheckSetup(CVodeSetMaxNumSteps(w->memory, static_cast<long>(options.max_steps)),
             "CVodeSetMaxNumSteps");
  if (options.max_order > 0) {
    CheckSetup(CVodeSetMaxOrd(w->memory, options.max_order), "CVodeSetMaxOrd");
  }
  // A warning per tiny step is noise here (the error handler drops it anyway).
  CheckSetup(CVodeSetMaxHnilWarns(w->memory, -1), "CVodeSetMaxHnilWarns");
  if (adams) {
    // Non-stiff: the fixed-point corrector needs no Jacobian. (Here h J is nilpotent,
    // (h J)^2 = 0, so the iteration converges in two sweeps.)
    w->nonlinear_solver =
        CheckNotNull(SUNNonlinSol_FixedPoint(w->y, 0, w->context), "SUNNonlinSol_FixedPoint");
    CheckSetup(CVodeSetNonlinearSolver(w->memory, w->nonlinear_solver), "CVodeSetNonlinearSolver");
  } else {
    w->jacobian = CheckNotNull(SUNDenseMatrix(3, 3, w->context), "SUNDenseMatrix");
    w->linear_solver =
        CheckNotNull(SUNLinSol_Dense(w->y, w->jacobian, w->context), "SUNLinSol_Dense");
    CheckSetup(CVodeSetLinearSolver(w->memory, w->linear_solver, w->jacobian),
               "CVodeSetLinearSolver", FlagKind::kLinearSolver);
    CheckSetup(CVodeSetJacFn(w->memory, UnicycleJacobian), "CVodeSetJacFn",
               FlagKind::kLinearSolver);
  }
  if (sensitivities) {
    // Forward sensitivities with the analytic sensitivity right-hand side, staggered
    // corrector, and the sensitivities in the error test (so that they are as accurate as
    // the state: rtol, atol on every s_p).
    constexpr int ns = internal::kNumStepParameters;
    w->sens = CheckNotNull(N_VCloneVectorArray(ns, w->y), "N_VCloneVectorArray");
    for (int i = 0; i < ns; ++i) N_VConst(0.0, w->sens[i]);
    CheckSetup(CVodeSensInit(w->memory, ns, CV_STAGGERED, UnicycleSensitivityRhs, w->sens),
               "CVodeSensInit");
    realtype abstol[ns];
    for (double& a : abstol) a = options.atol;
    CheckSetup(CVodeSensSStolerances(w->memory, options.rtol, abstol), "CVodeSensSStolerances");
    CheckSetup(CVodeSetSensErrCon(w->memory, SUNTRUE), "CVodeSetSensErrCon");
    if (adams) {
      w->sens_solver = CheckNotNull(SUNNonlinSol_FixedPointSens(ns, w->y, 0, w->context),
                                    "SUNNonlinSol_FixedPointSens");
      CheckSetup(CVodeSetNonlinearSolverSensStg(w->memory, w->sens_solver),
                 "CVodeSetNonlinearSolverSensStg");
    }
    // BDF: CVODES' default Newton corrector for the sensitivities, on the linear solver above.
  }
  return w;
}

}  // namespace

struct CvodeIntegrator::Impl {
  explicit Impl(CvodeOptions o) : options(std::move(o)) {}

  const CvodeOptions options;

  mutable std::mutex mutex;  // guards every member below
  mutable std::vector<std::unique_ptr<CvodeWorkspace>> all;
  // Free workspaces without [0] and with [1] sensitivities; capacity >= all.size(), so that
  // Release never allocates.
  mutable std::array<std::vector<CvodeWorkspace*>, 2> free;
  mutable std::array<char, 1024> first_failure{};
  mutable std::array<char, 1024> last_failure{};
  mutable std::int64_t input_failures = 0;  // non-finite input, caught before CVODE

  // A workspace for the calling thread's exclusive use. Creates one only when every
  // existing one of its kind is in use (may throw: SUNDIALS setup or memory).
  CvodeWorkspace* Acquire(bool sensitivities) const {
    std::vector<CvodeWorkspace*>& pool = free[sensitivities ? 1 : 0];
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!pool.empty()) {
        CvodeWorkspace* w = pool.back();
        pool.pop_back();
        return w;
      }
    }
    std::unique_ptr<CvodeWorkspace> created = MakeWorkspace(options, sensitivities);  // unlocked
    CvodeWorkspace* w = created.get();
    std::lock_guard<std::mutex> lock(mutex);
    all.push_back(std::move(created));
    for (auto& f : free) f.reserve(all.size());
    return w;
  }

  void Release(CvodeWorkspace* w) const {
    std::lock_guard<std::mutex> lock(mutex);
    free[w->sensitivities ? 1 : 0].push_back(w);  // never reallocates (see Acquire)
  }

  // One sample from `pose` with `twist` held for dt_s > 0 (finite inputs); with `jacobian`,
  // also its derivatives. NaN pose (and Jacobian) on any failure, recorded. Never throws.
  Pose<double> Sample(const Pose<double>& pose, const Twist<double>& twist, double dt_s,
                      StepJacobian* jacobian) const;

  // Gives the workspace back to the pool on every path out of Advance.
  class Lease {
   public:
    Lease(const Impl& impl, bool sensitivities)
        : impl_(impl), workspace_(impl.Acquire(sensitivities)) {}
    ~Lease() { impl_.Release(workspace_); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    CvodeWorkspace& operator*() const { return *workspace_; }

   private:
    const Impl& impl_;
    CvodeWorkspace* workspace_;
  };

  template <typename... Args>
  void RecordFailure(const char* format, Args... args) const {
    std::lock_guard<std::mutex> lock(mutex);
    std::snprintf(last_failure.data(), last_failure.size(), format, args...);
    if (first_failure[0] == '\0') first_failure = last_failure;
  }
};

CvodeIntegrator::CvodeIntegrator(CvodeOptions options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  impl_ = std::make_unique<Impl>(std::move(options));
  // Set up the first workspace now: a setup problem is an error here, not a NaN later.
  impl_->Release(impl_->Acquire(false));
}

CvodeIntegrator::~CvodeIntegrator() = default;

const CvodeOptions& CvodeIntegrator::options() const { return impl_->options; }

namespace {

bool AllFinite(const Pose<double>& pose, const Twist<double>& twist, double dt_s) {
  return std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.theta) &&
         std::isfinite(twist.v) && std::isfinite(twist.omega) && std::isfinite(dt_s);
}

void FillNan(StepJacobian* jacobian) {
  if (jacobian == nullptr) return;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (auto& row : jacobian->d_pose) row.fill(nan);
  for (auto& row : jacobian->d_twist) row.fill(nan);
}

}  // namespace

Pose<double> CvodeIntegrator::Impl::Sample(const Pose<double>& pose, const Twist<double>& twist,
                                           double dt_s, StepJacobian* jacobian) const {
  try {
    Lease lease(*this, jacobian != nullptr);
    CvodeWorkspace& w = *lease;
    w.advances.store(w.advances.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    w.twist = twist;
    w.start_theta = pose.theta;
    w.error_text[0] = '\0';
    realtype* d = NV_DATA_S(w.y);
    d[0] = 0.0;
    d[1] = 0.0;
    d[2] = 0.0;
    // A fresh initial-value problem per sample: the twist jumps at t_k, and CVODE's
    // Nordsieck history must not span the jump.
    int flag = CVodeReInit(w.memory, 0.0, w.y);
    const char* call = "CVodeReInit";
    if (flag >= 0 && w.sensitivities) {
      // d(0) = 0 whatever theta_k, V and Omega are: the sensitivities start at zero.
      for (int i = 0; i < internal::kNumStepParameters; ++i) N_VConst(0.0, w.sens[i]);
      call = "CVodeSensReInit";
      flag = CVodeSensReInit(w.memory, CV_STAGGERED, w.sens);
    }
    if (flag >= 0) {
      call = "CVodeSetStopTime";
      flag = CVodeSetStopTime(w.memory, dt_s);
    }
    realtype t = 0.0;
    if (flag >= 0) {
      call = "CVode";
      flag = CVode(w.memory, dt_s, w.y, &t, CV_NORMAL);
    }
    realtype t_sens = t;
    if (flag >= 0 && w.sensitivities) {
      call = "CVodeGetSens";
      flag = CVodeGetSens(w.memory, &t_sens, w.sens);
    }
    long steps = 0;
    long rhs = 0;
    if (CVodeGetNumSteps(w.memory, &steps) >= 0 && CVodeGetNumRhsEvals(w.memory, &rhs) >= 0) {
      w.steps.store(w.steps.load(std::memory_order_relaxed) + steps, std::memory_order_relaxed);
      w.rhs_evaluations.store(w.rhs_evaluations.load(std::memory_order_relaxed) + rhs,
                              std::memory_order_relaxed);
    }
    const Pose<double> next{pose.x + d[0], pose.y + d[1], pose.theta + d[2]};
    // Properties every solution has, checked because CVODE can report success on a sample
    // it did not resolve (seen with |Omega| ~ 1e300: the heading did not move): theta' =
    // Omega is constant, so d_theta = Omega dt (and d d_theta / d Omega = dt, the other
    // heading sensitivities 0); the chord of the arc is |(d_x, d_y)| = |V| dt |sinc(Omega dt
    // / 2)| (checked both ways: with |V| ~ 1e301 CVODE reported success without moving).
    // The margins are 100x CVODE's own error bound.
    const double turn = twist.omega * dt_s;
    const double path = std::abs(twist.v) * dt_s;
    const double half_turn = turn / 2;
    const double chord = half_turn == 0 ? path : path * std::abs(std::sin(half_turn) / half_turn);
    auto slack = [this](double scale) { return 100 * (options.rtol * scale + options.atol); };
    const char* problem = nullptr;
    if (flag < 0) {
      problem = FlagName(flag);
    } else if (t != dt_s || t_sens != dt_s) {  // success must end at the stop time
      problem = "an early return";
    } else if (!std::isfinite(next.x) || !std::isfinite(next.y) || !std::isfinite(next.theta)) {
      problem = "a non-finite state";
    } else if (!(std::abs(d[2] - turn) <= slack(std::abs(turn)))) {
      problem = "a heading change that is not Omega dt (the sample was not resolved)";
    } else if (!(std::abs(std::hypot(d[0], d[1]) - chord) <= slack(path))) {
      problem = "a chord that is not the arc's |V| dt sinc(Omega dt / 2) (the sample was not "
                "resolved)";
    } else if (w.sensitivities) {
      const realtype* s_theta = NV_DATA_S(w.sens[internal::kStartHeading]);
      const realtype* s_v = NV_DATA_S(w.sens[internal::kSpeed]);
      const realtype* s_omega = NV_DATA_S(w.sens[internal::kTurnRate]);
      bool finite = true;
      for (int i = 0; i < 3; ++i) {
        finite = finite && std::isfinite(s_theta[i]) && std::isfinite(s_v[i]) &&
                 std::isfinite(s_omega[i]);
      }
      if (!finite) {
        problem = "a non-finite sensitivity";
      } else if (!(std::abs(s_omega[2] - dt_s) <= slack(dt_s)) ||
                 !(std::abs(s_theta[2]) <= slack(1.0)) || !(std::abs(s_v[2]) <= slack(1.0))) {
        problem = "heading sensitivities that are not (0, 0, dt) (the sample was not resolved)";
      } else {
        // q[k+1] = q[k] + d(theta_k, V, Omega): x_k and y_k enter only through the sum.
        jacobian->d_pose = {
            {{1.0, 0.0, s_theta[0]}, {0.0, 1.0, s_theta[1]}, {0.0, 0.0, 1.0 + s_theta[2]}}};
        for (int i = 0; i < 3; ++i) jacobian->d_twist[i] = {s_v[i], s_omega[i]};
      }
    }
    if (problem == nullptr) return next;
    w.failures.store(w.failures.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    RecordFailure(
        "%s returned %s (flag %d) at t = %.17g of dt_s = %.17g, after %ld steps; pose (%.17g, "
        "%.17g, %.17g), twist (%.17g, %.17g)%s%s",
        call, problem, flag, static_cast<double>(t), dt_s, steps, pose.x, pose.y, pose.theta,
        twist.v, twist.omega, w.error_text[0] != '\0' ? ": " : "", w.error_text.data());
  } catch (const std::exception& e) {
    RecordFailure("%s", e.what());
  } catch (...) {
    RecordFailure("%s", "unknown exception");
  }
  FillNan(jacobian);
  return NanPose();
}

Pose<double> CvodeIntegrator::Advance(const Pose<double>& pose, const HeadingTrig<double>& /*trig*/,
                                      const Twist<double>& twist, double dt_s) const {
  return AdvanceWithJacobian(pose, twist, dt_s, nullptr);
}

Pose<double> CvodeIntegrator::AdvanceWithJacobian(const Pose<double>& pose,
                                                  const Twist<double>& twist, double dt_s,
                                                  StepJacobian* jacobian) const {
  const bool finite = AllFinite(pose, twist, dt_s);
  if (!finite || dt_s < 0) {
    impl_->RecordFailure("%s: pose (%.17g, %.17g, %.17g), twist (%.17g, %.17g), dt_s %.17g",
                         finite ? "dt_s < 0" : "non-finite input", pose.x, pose.y, pose.theta,
                         twist.v, twist.omega, dt_s);
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      ++impl_->input_failures;
    }
    FillNan(jacobian);
    return NanPose();
  }
  if (dt_s == 0) {
    if (jacobian != nullptr) {
      jacobian->d_pose = {{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};
      for (auto& row : jacobian->d_twist) row = {0.0, 0.0};
    }
    return pose;
  }
  return impl_->Sample(pose, twist, dt_s, jacobian);
}

void CvodeIntegrator::Reserve(int workspaces) const {
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      int plain = 0;
      for (const auto& w : impl_->all) plain += w->sensitivities ? 0 : 1;
      if (plain >= workspaces) return;
    }
    std::unique_ptr<CvodeWorkspace> created = MakeWorkspace(impl_->options, false);
    std::lock_guard<std::mutex> lock(impl_->mutex);
    for (auto& f : impl_->free) f.reserve(impl_->all.size() + 1);
    impl_->free[0].push_back(created.get());
    impl_->all.push_back(std::move(created));
  }
}

CvodeStats CvodeIntegrator::Stats() const {
  CvodeStats stats;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  for (const auto& w : impl_->all) {
    stats.advances += w->advances.load(std::memory_order_relaxed);
    stats.failures += w->failures.load(std::memory_order_relaxed);
    stats.steps += w->steps.load(std::memory_order_relaxed);
    stats.rhs_evaluations += w->rhs_evaluations.load(std::memory_order_relaxed);
  }
  stats.advances += impl_->input_failures;
  stats.failures += impl_->input_failures;
  stats.workspaces = static_cast<std::int64_t>(impl_->all.size());
  stats.first_failure = impl_->first_failure.data();
  stats.last_failure = impl_->last_failure.data();
  return stats;
}

Pose<double> CvodeIntegrator::Forward(const StepPoint& at, bool with_derivatives,
                                      double* t) const {
  const Pose<double> next = Advance(at.pose, at.trig, at.twist, at.dt_s);
  if (!with_derivatives) return next;
  StepJacobian jacobian;
  AdvanceWithJacobian(at.pose, at.twist, at.dt_s, &jacobian);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t[3 * r + c] = jacobian.d_pose[r][c];
    for (int c = 0; c < 2; ++c) t[9 + 2 * r + c] = jacobian.d_twist[r][c];
  }
  return next;
}

// q[k+1] = g(q[k], V, Omega) with the step Jacobian (P = dg/dq, U = dg/d(V, Omega)): the
// twist's adjoint is U^T q_bar and q[k]'s share P^T q_bar; cos and sin of theta[k] do not
// enter g.
void CvodeIntegrator::Reverse(const StepPoint& /*at*/, const double* t, double* pose_bar,
                              double* trig_bar, double* twist_bar) const {
  const double* pj = t;
  const double* uj = t + 9;
  double carried[3];
  for (int i = 0; i < 3; ++i) {
    carried[i] = pj[i] * pose_bar[0] + pj[3 + i] * pose_bar[1] + pj[6 + i] * pose_bar[2];
  }
  twist_bar[0] = uj[0] * pose_bar[0] + uj[2] * pose_bar[1] + uj[4] * pose_bar[2];
  twist_bar[1] = uj[1] * pose_bar[0] + uj[3] * pose_bar[1] + uj[5] * pose_bar[2];
  for (int i = 0; i < 3; ++i) pose_bar[i] = carried[i];
  trig_bar[0] = 0.0;
  trig_bar[1] = 0.0;
}

// dq[k+1] = P dq[k] + U d(V, Omega).
void CvodeIntegrator::Tangent(const StepPoint& /*at*/, const double* t, int p, double* const* q,
                              const double* v_row, const double* omega_row) const {
  const double* pj = t;
  const double* uj = t + 9;
  for (int j = 0; j < p; ++j) {
    const double dv = v_row[j];
    const double dw = omega_row[j];
    const double dx = q[0][j];
    const double dy = q[1][j];
    const double dth = q[2][j];
    for (int r = 0; r < 3; ++r) {
      q[r][j] = pj[3 * r] * dx + pj[3 * r + 1] * dy + pj[3 * r + 2] * dth + uj[2 * r] * dv +
                uj[2 * r + 1] * dw;
    }
  }
}

}  // namespace kinetune::models

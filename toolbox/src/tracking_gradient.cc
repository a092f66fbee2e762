#include "kinetune/toolbox/tracking_gradient.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#ifdef KINETUNE_WITH_CVODE
#include "kinetune/models/cvode_integrator.h"
#endif
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/euler_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/models/kanayama_controller.h"
#include "kinetune/models/mlp_controller.h"
#include "kinetune/models/tracking_error.h"
#include "kinetune/models/vector_sigmoid.h"

namespace kinetune::toolbox {

namespace {

using models::Activation;

// Fixed fields of a step's tape.
enum TapeField : int {
  kCos,        // cos theta[k]
  kSin,        // sin theta[k]
  kEx,         // global error e[k]
  kEy,
  kEth,
  kEmx,        // robot-frame error em[k]
  kEmy,
  kEmth,
  kOut0,       // controller's raw outputs (network outputs, or Kanayama's V and Omega)
  kOut1,
  kMaskRight,  // 1 where the saturation passes VR through, 0 where it clamps
  kMaskLeft,
  kRight,      // applied wheel speeds
  kLeft,
  kSpeed,      // twist (V, Omega)
  kTurnRate,
  kHalfCos,    // exact ZOH: cos and sin of a = Omega dt / 2, sinc(a), sinc'(a), the chord and
  kHalfSin,    // the mid-arc heading's cos and sin
  kSinc,
  kSincSlope,
  kChord,
  kMidCos,
  kMidSin,
  kKanayamaCos,  // Kanayama: cos and sin of ethm, reference speeds
  kKanayamaSin,
  kRefSpeed,
  kRefTurnRate,
  kStepJacobian,  // cvode: d q[k+1] / d q[k] (3 x 3, row-major), then d q[k+1] / d (V, Omega)
  kStepTwistJacobian = kStepJacobian + 9,  // (3 x 2, row-major), from CVODES sensitivities
  kTapeFixed = kStepTwistJacobian + 6
};

constexpr int kLanes = 4;  // the vectorised MLP kernel's lanes (mlp_forward.cc)


// Activation value -> its slope F'(z), from F itself.
double ActivationSlope(Activation activation, double f) {
  switch (activation) {
    case Activation::kBipolarSigmoid: return 0.5 * (1.0 - f) * (1.0 + f);
    case Activation::kTanh: return (1.0 - f) * (1.0 + f);
    case Activation::kLogistic: return f * (1.0 - f);
  }
  return 0.0;
}

bool AllFinite(const double* v, int n) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += v[i] * 0.0;  // NaN or inf anywhere makes the sum NaN
  return sum == 0.0;
}

}  // namespace

std::string RolloutDerivatives::Unsupported(const models::ClosedLoop<double>& loop) {
  const auto& controller = loop.controller();
  if (dynamic_cast<const models::MlpController<double>*>(&controller) == nullptr &&
      dynamic_cast<const models::KanayamaController<double>*>(&controller) == nullptr) {
    return "exact derivatives support the 'mlp' and 'kanayama' controllers; this loop's is '" +
           std::string(controller.Name()) + "'";
  }
  const auto& integrator = loop.integrator();
  if (dynamic_cast<const models::EulerIntegrator<double>*>(&integrator) == nullptr &&
      dynamic_cast<const models::ExactZohIntegrator<double>*>(&integrator) == nullptr
#ifdef KINETUNE_WITH_CVODE
      && dynamic_cast<const models::CvodeIntegrator*>(&integrator) == nullptr
#endif
  ) {
#ifdef KINETUNE_WITH_CVODE
    const char* supported = "'euler', 'exact_zoh' and 'cvode'";
#else
    const char* supported = "'euler' and 'exact_zoh' (built without SUNDIALS: no 'cvode')";
#endif
    return std::string("exact derivatives support the ") + supported +
           " integrators; this loop uses '" + std::string(integrator.Name()) + "'";
  }
  return "";
}

RolloutDerivatives::RolloutDerivatives(std::shared_ptr<const models::ClosedLoop<double>> loop)
    : loop_(std::move(loop)) {
  if (!loop_) throw std::invalid_argument("RolloutDerivatives: no loop");
  const std::string why = Unsupported(*loop_);
  if (!why.empty()) throw std::invalid_argument("RolloutDerivatives: " + why);
  const auto* mlp = dynamic_cast<const models::MlpController<double>*>(&loop_->controller());
  if (mlp != nullptr) {
    controller_kind_ = ControllerKind::kMlp;
    mlp_ = mlp->structure();
    inputs_ = mlp_.NumInputs();
    hidden_ = mlp_.hidden_size;
    padded_hidden_ = (hidden_ + kLanes - 1) / kLanes * kLanes;
    for (models::MlpInput input : mlp_.inputs) input_kind_.push_back(static_cast<int>(input));
  } else {
    controller_kind_ = ControllerKind::kKanayama;
  }
  integrator_kind_ =
      dynamic_cast<const models::EulerIntegrator<double>*>(&loop_->integrator()) != nullptr
          ? IntegratorKind::kEuler
          : IntegratorKind::kExactZoh;
#ifdef KINETUNE_WITH_CVODE
  cvode_ = dynamic_cast<const models::CvodeIntegrator*>(&loop_->integrator());
  if (cvode_ != nullptr) integrator_kind_ = IntegratorKind::kCvode;
#endif
  num_parameters_ = loop_->NumParameters();
  horizon_ = loop_->timing().horizon;
  lead_ = loop_->timing().reference_lead;
  dt_s_ = loop_->timing().dt_s;
  axle_length_m_ = loop_->robot().axle_length_m;

  // The controller holds its own robot (for the twist output and Kanayama's law), which this
  // class takes to be the loop's: check on a probe input that both compute the same speeds.
  std::vector<double> params(num_parameters_);
  for (int i = 0; i < num_parameters_; ++i) params[i] = 0.3 * std::sin(1.3 * i + 0.2) + 0.35;
  models::ControllerInput<double> probe;
  probe.error = {0.11, -0.23, 0.31};
  probe.previous_error = {0.05, 0.13, -0.21};
  probe.previous_wheels = {0.17, -0.09};
  probe.reference_twist = {0.1, 0.12};
  const std::array<double, 10> all = {probe.error.x,
                                      probe.error.y,
                                      probe.error.theta,
                                      probe.previous_error.x,
                                      probe.previous_error.y,
                                      probe.previous_error.theta,
                                      probe.previous_wheels.right,
                                      probe.previous_wheels.left,
                                      probe.reference_twist.v,
                                      probe.reference_twist.omega};
  std::vector<double> tape(TapeBlock());
  ControllerForward(params, all.data(), tape.data());
  const models::WheelSpeeds<double> expected =
      loop_->controller().Compute(params, std::span<const double>(), probe);
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-12 * (1.0 + std::abs(b)); };
  if (!close(tape[kRight], expected.right) || !close(tape[kLeft], expected.left)) {
    std::ostringstream os;
    os.precision(17);
    os << "RolloutDerivatives: the controller computes (" << expected.right << ", "
       << expected.left << ") on a probe input where its derivative model computes ("
       << tape[kRight] << ", " << tape[kLeft]
       << "); was the controller built with another robot than the loop's?";
    throw std::invalid_argument(os.str());
  }
}

int RolloutDerivatives::TapeBlock() const { return kTapeFixed + inputs_ + 2 * padded_hidden_; }

void RolloutDerivatives::ControllerForward(std::span<const double> params,
                                           const double* all_inputs, double* t) const {
  const models::DiffDriveParams& robot = loop_->robot();
  double right = 0.0;
  double left = 0.0;
  if (controller_kind_ == ControllerKind::kMlp) {
    const int m = inputs_;
    const int h = hidden_;
    const int hp = padded_hidden_;
    double* x = t + kTapeFixed;
    double* f = x + m;       // hidden values F(z_j), padded
    double* slope = f + hp;  // F'(z_j)
    for (int i = 0; i < m; ++i) x[i] = all_inputs[input_kind_[i]];
    const double* v = params.data();  // V, h x m row-major
    const double* b1 = v + h * m;
    const double* w0 = b1 + h;
    const double* w1 = w0 + h;
    const double* b2 = w1 + h;
    // The operations of models::MlpForward, in its order: each node sums its products in input
    // order, then subtracts its bias; padded nodes are 0 - 0.
    for (int j = 0; j < h; ++j) {
      const double* row = v + j * m;
      double d = row[0] * x[0];
      for (int i = 1; i < m; ++i) d += row[i] * x[i];
      f[j] = d - b1[j];
    }
    for (int j = h; j < hp; ++j) f[j] = 0.0;
    switch (mlp_.activation) {
      case Activation::kBipolarSigmoid: models::BipolarSigmoidInPlace(f, hp); break;
      case Activation::kLogistic: models::LogisticInPlace(f, hp); break;
      case Activation::kTanh:
        for (int j = 0; j < hp; ++j) f[j] = std::tanh(f[j]);
        break;
    }
    for (int j = 0; j < hp; ++j) slope[j] = j < h ? ActivationSlope(mlp_.activation, f[j]) : 0.0;
    double acc0[kLanes] = {0, 0, 0, 0};
    double acc1[kLanes] = {0, 0, 0, 0};
    for (int j = 0; j < hp; j += kLanes) {
      for (int l = 0; l < kLanes; ++l) {
        const double wa = j + l < h ? w0[j + l] : 0.0;
        const double wb = j + l < h ? w1[j + l] : 0.0;
        acc0[l] += wa * f[j + l];
        acc1[l] += wb * f[j + l];
      }
    }
    const double out0 = ((acc0[0] + acc0[1]) + (acc0[2] + acc0[3])) - b2[0];
    const double out1 = ((acc1[0] + acc1[1]) + (acc1[2] + acc1[3])) - b2[1];
    t[kOut0] = out0;
    t[kOut1] = out1;
    const models::WheelSpeeds<double> wheels =
        mlp_.output == models::MlpOutput::kTwist
            ? models::ToWheelSpeeds(models::Twist<double>{out0, out1}, robot)
            : models::WheelSpeeds<double>{out0, out1};
    right = wheels.right;
    left = wheels.left;
  } else {
    // Kanayama: V = vr cos(ethm) + kx exm, Omega = wr + vr (ky eym + kth sin(ethm)).
    const double kx = params[0];
    const double ky = params[1];
    const double kth = params[2];
    const double vr = all_inputs[static_cast<int>(models::MlpInput::kReferenceSpeed)];
    const double wr = all_inputs[static_cast<int>(models::MlpInput::kReferenceTurnRate)];
    const double exm = all_inputs[0];
    const double eym = all_inputs[1];
    const double ethm = all_inputs[2];
    t[kKanayamaCos] = std::cos(ethm);
    t[kKanayamaSin] = std::sin(ethm);
    t[kRefSpeed] = vr;
    t[kRefTurnRate] = wr;
    const models::Twist<double> twist{vr * t[kKanayamaCos] + kx * exm,
                                      wr + vr * (ky * eym + kth * t[kKanayamaSin])};
    t[kOut0] = twist.v;
    t[kOut1] = twist.omega;
    const models::WheelSpeeds<double> wheels = models::ToWheelSpeeds(twist, robot);
    right = wheels.right;
    left = wheels.left;
  }
  t[kMaskRight] = 1.0;
  t[kMaskLeft] = 1.0;
  const double limit = controller_kind_ == ControllerKind::kMlp ? mlp_.wheel_speed_limit_mps : 0.0;
  if (limit > 0) {
    // MlpController::Saturate: outside the limit the value is a constant (slope 0).
    if (right > limit || right < -limit) {
      right = right > limit ? limit : -limit;
      t[kMaskRight] = 0.0;
    }
    if (left > limit || left < -limit) {
      left = left > limit ? limit : -limit;
      t[kMaskLeft] = 0.0;
    }
  }
  t[kRight] = right;
  t[kLeft] = left;
}

void RolloutDerivatives::Step(std::span<const double> params, int k, bool with_jacobian,
                              double* state, double* t) const {
  const models::ReferenceSample& r = loop_->reference()[k + lead_];
  const models::Pose<double> q{state[0], state[1], state[2]};
  // The operations of ClosedLoop::RunSteps, in its order.
  const models::Pose<double> e = models::GlobalError(r.pose, q);
  const models::HeadingTrig<double> trig = models::TrigOf(q.theta);
  const models::Pose<double> em = models::ToRobotFrame(e, trig.cos, trig.sin);
  if (k == 0) {
    state[3] = em.x;
    state[4] = em.y;
    state[5] = em.theta;
  }
  t[kCos] = trig.cos;
  t[kSin] = trig.sin;
  t[kEx] = e.x;
  t[kEy] = e.y;
  t[kEth] = e.theta;
  t[kEmx] = em.x;
  t[kEmy] = em.y;
  t[kEmth] = em.theta;
  const std::array<double, 10> all = {em.x,     em.y,     em.theta, state[3],     state[4],
                                      state[5], state[6], state[7], r.twist.v, r.twist.omega};
  ControllerForward(params, all.data(), t);
  const models::Twist<double> twist =
      models::ToTwist(models::WheelSpeeds<double>{t[kRight], t[kLeft]}, loop_->robot());
  t[kSpeed] = twist.v;
  t[kTurnRate] = twist.omega;
  models::Pose<double> next;
  if (integrator_kind_ == IntegratorKind::kCvode) {
    next = CvodeStep(q, twist, with_jacobian, t);
  } else if (integrator_kind_ == IntegratorKind::kEuler) {
    // models::EulerIntegrator::Advance.
    const double step = twist.v * dt_s_;
    next = {q.x + step * trig.cos, q.y + step * trig.sin, q.theta + twist.omega * dt_s_};
  } else {
    // models::ExactZohIntegrator::Advance.
    const double half_turn = twist.omega * (0.5 * dt_s_);
    const models::HeadingTrig<double> half = models::TrigOf(half_turn);
    const double sinc = models::Sinc(half_turn, half.sin);
    const double chord = twist.v * dt_s_ * sinc;
    const double mid_cos = trig.cos * half.cos - trig.sin * half.sin;
    const double mid_sin = trig.sin * half.cos + trig.cos * half.sin;
    next = {q.x + chord * mid_cos, q.y + chord * mid_sin, q.theta + twist.omega * dt_s_};
    t[kHalfCos] = half.cos;
    t[kHalfSin] = half.sin;
    t[kSinc] = sinc;
    t[kSincSlope] = models::SincSlope(half_turn, half.sin, half.cos);
    t[kChord] = chord;
    t[kMidCos] = mid_cos;
    t[kMidSin] = mid_sin;
  }
  state[0] = next.x;
  state[1] = next.y;
  state[2] = next.theta;
  state[3] = em.x;
  state[4] = em.y;
  state[5] = em.theta;
  state[6] = t[kRight];
  state[7] = t[kLeft];
}

models::Pose<double> RolloutDerivatives::CvodeStep(const models::Pose<double>& q,
                                                  const models::Twist<double>& twist,
                                                  bool with_jacobian, double* t) const {
#ifdef KINETUNE_WITH_CVODE
  // The value is the very call ClosedLoop::Run makes, so J is bit-identical to Evaluate's.
  // The Jacobian comes from a second solve of the same sample with sensitivities: they take
  // part in CVODE's error test (that keeps them as accurate as the state), which changes the
  // steps and so the last digits of that solve's pose, which is therefore not used. Both
  // solves start from the same q[k] and twist, so the Jacobian is taken at the rollout's own
  // point. A failed sample is NaN in either, which makes J or the gradient non-finite.
  const models::Pose<double> next = cvode_->Advance(q, twist, dt_s_);
  if (!with_jacobian) return next;
  models::StepJacobian jacobian;
  cvode_->AdvanceWithJacobian(q, twist, dt_s_, &jacobian);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t[kStepJacobian + 3 * r + c] = jacobian.d_pose[r][c];
    for (int c = 0; c < 2; ++c) t[kStepTwistJacobian + 2 * r + c] = jacobian.d_twist[r][c];
  }
  return next;
#else
  (void)q;
  (void)twist;
  (void)with_jacobian;
  (void)t;
  throw std::logic_error("RolloutDerivatives: built without SUNDIALS, no cvode step");
#endif
}

double RolloutDerivatives::CostAndGradient(std::span<const double> params, double scale,
                                           std::span<double> gradient,
                                           DerivativeWorkspace* workspace) const {
  if (static_cast<int>(params.size()) != num_parameters_ ||
      static_cast<int>(gradient.size()) != num_parameters_) {
    throw std::invalid_argument("RolloutDerivatives::CostAndGradient: params and gradient must "
                                "have " + std::to_string(num_parameters_) + " entries");
  }
  const int n = horizon_;
  const int block = TapeBlock();
  double* tape = workspace->Get(static_cast<std::size_t>(block) * n);

  // ---- forward sweep: the rollout, recording the tape ----
  const models::Pose<double>& q0 = loop_->initial_pose();
  double state[8] = {q0.x, q0.y, q0.theta, 0.0, 0.0, 0.0, 0.0, 0.0};
  double sum_sq = 0.0;
  for (int k = 0; k < n; ++k) {
    double* t = tape + static_cast<std::size_t>(k) * block;
    Step(params, k, /*with_jacobian=*/true, state, t);
    sum_sq += t[kEx] * t[kEx] + t[kEy] * t[kEy] + t[kEth] * t[kEth];  // as TrackingCost
  }
  const double cost = sum_sq * (0.5 / n);
  if (!std::isfinite(cost)) return cost;

  // ---- backward sweep: adjoints of q[k+1], em[k] (as step k+1's previous error) and
  // (VR, VL)[k] (as step k+1's previous wheel speeds) ----
  const double dt = dt_s_;
  const double inv_axle = 1.0 / axle_length_m_;
  const double half_axle = 0.5 * axle_length_m_;
  const double seed = scale / n;  // dJ/de[k] = e[k] / N
  const bool euler = integrator_kind_ == IntegratorKind::kEuler;
  const bool cvode = integrator_kind_ == IntegratorKind::kCvode;
  const bool twist_output = controller_kind_ == ControllerKind::kMlp &&
                            mlp_.output == models::MlpOutput::kTwist;
  const int m = inputs_;
  const int h = hidden_;
  const double* v = params.data();
  const double* b1 = v + h * m;
  const double* w0 = b1 + h;
  const double* w1 = w0 + h;
  double* g_v = gradient.data();
  double* g_b1 = g_v + h * m;
  double* g_w0 = g_b1 + h;
  double* g_w1 = g_w0 + h;
  double* g_b2 = g_w1 + h;

  double q_bar[3] = {0.0, 0.0, 0.0};
  double prev_em_bar[3] = {0.0, 0.0, 0.0};
  double prev_wheel_bar[2] = {0.0, 0.0};
  for (int k = n - 1; k >= 0; --k) {
    const double* t = tape + static_cast<std::size_t>(k) * block;
    const double c = t[kCos];
    const double s = t[kSin];
    // Integrator: q[k+1] = g(q[k], cos, sin, V, Omega).
    double c_bar = 0.0;
    double s_bar = 0.0;
    double v_bar = 0.0;
    double omega_bar = 0.0;
    if (cvode) {
      // q[k+1] = g(q[k], V, Omega) with CVODES' step Jacobian (P = dg/dq, U = dg/d(V, Omega)):
      // the twist's adjoint is U^T q_bar, and q[k]'s share is P^T q_bar (not the identity the
      // explicit updates have); cos and sin of theta[k] do not enter g.
      const double* pj = t + kStepJacobian;
      const double* uj = t + kStepTwistJacobian;
      double carried[3];
      for (int i = 0; i < 3; ++i) {
        carried[i] = pj[i] * q_bar[0] + pj[3 + i] * q_bar[1] + pj[6 + i] * q_bar[2];
      }
      v_bar = uj[0] * q_bar[0] + uj[2] * q_bar[1] + uj[4] * q_bar[2];
      omega_bar = uj[1] * q_bar[0] + uj[3] * q_bar[1] + uj[5] * q_bar[2];
      for (int i = 0; i < 3; ++i) q_bar[i] = carried[i];
    } else if (euler) {
      const double step = t[kSpeed] * dt;
      c_bar = q_bar[0] * step;
      s_bar = q_bar[1] * step;
      v_bar = dt * (q_bar[0] * c + q_bar[1] * s);
      omega_bar = dt * q_bar[2];
    } else {
      const double chord_bar = q_bar[0] * t[kMidCos] + q_bar[1] * t[kMidSin];
      const double mid_cos_bar = q_bar[0] * t[kChord];
      const double mid_sin_bar = q_bar[1] * t[kChord];
      const double hc = t[kHalfCos];
      const double hs = t[kHalfSin];
      c_bar = mid_cos_bar * hc + mid_sin_bar * hs;
      s_bar = mid_sin_bar * hc - mid_cos_bar * hs;
      const double hc_bar = mid_cos_bar * c + mid_sin_bar * s;
      const double hs_bar = mid_sin_bar * c - mid_cos_bar * s;
      v_bar = chord_bar * dt * t[kSinc];
      const double sinc_bar = chord_bar * t[kSpeed] * dt;
      const double half_bar = sinc_bar * t[kSincSlope] - hc_bar * hs + hs_bar * hc;
      omega_bar = half_bar * (0.5 * dt) + q_bar[2] * dt;
    }
    // Twist of the wheels, plus the wheels' use at step k+1; then the saturation.
    double right_bar = prev_wheel_bar[0] + 0.5 * v_bar + omega_bar * inv_axle;
    double left_bar = prev_wheel_bar[1] + 0.5 * v_bar - omega_bar * inv_axle;
    right_bar *= t[kMaskRight];
    left_bar *= t[kMaskLeft];

    double em_bar[3] = {prev_em_bar[0], prev_em_bar[1], prev_em_bar[2]};
    double new_prev_em_bar[3] = {0.0, 0.0, 0.0};
    double new_prev_wheel_bar[2] = {0.0, 0.0};
    if (controller_kind_ == ControllerKind::kMlp) {
      const double out0_bar = twist_output ? right_bar + left_bar : right_bar;
      const double out1_bar = twist_output ? (right_bar - left_bar) * half_axle : left_bar;
      const double* x = t + kTapeFixed;
      const double* f = x + m;
      const double* slope = f + padded_hidden_;
      g_b2[0] -= out0_bar;
      g_b2[1] -= out1_bar;
      double x_bar[models::MlpStructure::kMaxInputs] = {};
      for (int j = 0; j < h; ++j) {
        g_w0[j] += out0_bar * f[j];
        g_w1[j] += out1_bar * f[j];
        const double z_bar = (w0[j] * out0_bar + w1[j] * out1_bar) * slope[j];
        g_b1[j] -= z_bar;
        const double* row = v + j * m;
        double* g_row = g_v + j * m;
        for (int i = 0; i < m; ++i) {
          g_row[i] += z_bar * x[i];
          x_bar[i] += row[i] * z_bar;
        }
      }
      for (int i = 0; i < m; ++i) {
        const int kind = input_kind_[i];
        if (kind < 3) {
          em_bar[kind] += x_bar[i];
        } else if (kind < 6) {
          new_prev_em_bar[kind - 3] += x_bar[i];
        } else if (kind < 8) {
          new_prev_wheel_bar[kind - 6] += x_bar[i];
        }  // reference speeds: constants
      }
    } else {
      const double speed_bar = right_bar + left_bar;
      const double turn_bar = (right_bar - left_bar) * half_axle;
      const double vr = t[kRefSpeed];
      const double kx = params[0];
      const double ky = params[1];
      const double kth = params[2];
      gradient[0] += speed_bar * t[kEmx];
      gradient[1] += turn_bar * vr * t[kEmy];
      gradient[2] += turn_bar * vr * t[kKanayamaSin];
      em_bar[0] += speed_bar * kx;
      em_bar[1] += turn_bar * vr * ky;
      em_bar[2] += -speed_bar * vr * t[kKanayamaSin] + turn_bar * vr * kth * t[kKanayamaCos];
    }
    // em = Rot(theta) e.
    const double ex = t[kEx];
    const double ey = t[kEy];
    double ex_bar = c * em_bar[0] - s * em_bar[1];
    double ey_bar = s * em_bar[0] + c * em_bar[1];
    double eth_bar = em_bar[2];
    c_bar += ex * em_bar[0] + ey * em_bar[1];
    s_bar += ey * em_bar[0] - ex * em_bar[1];
    // The objective's own term.
    ex_bar += seed * ex;
    ey_bar += seed * ey;
    eth_bar += seed * t[kEth];
    // e = r - q (wrap: slope 1), cos and sin of theta[k].
    q_bar[0] = q_bar[0] - ex_bar;
    q_bar[1] = q_bar[1] - ey_bar;
    q_bar[2] = q_bar[2] - eth_bar - s * c_bar + c * s_bar;
    for (int i = 0; i < 3; ++i) prev_em_bar[i] = new_prev_em_bar[i];
    prev_wheel_bar[0] = new_prev_wheel_bar[0];
    prev_wheel_bar[1] = new_prev_wheel_bar[1];
  }
  return cost;
}

bool RolloutDerivatives::Forward(std::span<const double> params, const ForwardOutputs& out,
                                 DerivativeWorkspace* workspace) const {
  const int n = horizon_;
  const int p = num_parameters_;
  auto check = [&](std::span<double> span, std::size_t expected, const char* name) {
    if (!span.empty() && span.size() != expected) {
      throw std::invalid_argument(std::string("RolloutDerivatives::Forward: ") + name + " has " +
                                  std::to_string(span.size()) + " entries; expected " +
                                  std::to_string(expected));
    }
  };
  if (static_cast<int>(params.size()) != p) {
    throw std::invalid_argument("RolloutDerivatives::Forward: params has " +
                                std::to_string(params.size()) + " entries; expected " +
                                std::to_string(p));
  }
  check(out.residuals, static_cast<std::size_t>(3) * n, "residuals");
  check(out.residual_jacobian, static_cast<std::size_t>(3) * n * p, "residual_jacobian");
  check(out.wheels, static_cast<std::size_t>(2) * n, "wheels");
  check(out.wheel_jacobian, static_cast<std::size_t>(2) * n * p, "wheel_jacobian");
  const bool sensitivities = !out.residual_jacobian.empty() || !out.wheel_jacobian.empty();

  // Workspace: one tape block, then (with sensitivities) the rows of dS/dw.
  const int block = TapeBlock();
  constexpr int kRows = 13;
  double* t = workspace->Get(block + (sensitivities ? static_cast<std::size_t>(kRows) * p : 0));
  double* rows = t + block;
  double* sq[3] = {rows, rows + p, rows + 2 * p};              // dq[k]/dw
  double* sem[3] = {rows + 3 * p, rows + 4 * p, rows + 5 * p};  // dem[k]/dw
  double* sprev[3] = {rows + 6 * p, rows + 7 * p, rows + 8 * p};  // dem[k-1]/dw
  double* swheel[2] = {rows + 9 * p, rows + 10 * p};            // d(VR, VL)[k-1]/dw
  double* sout[2] = {rows + 11 * p, rows + 12 * p};             // d(VR, VL)[k]/dw
  if (sensitivities) std::fill(rows, rows + static_cast<std::size_t>(kRows) * p, 0.0);

  const double residual_factor = out.residual_scale / std::sqrt(2.0 * n);
  const double dt = dt_s_;
  const double inv_axle = 1.0 / axle_length_m_;
  const double half_axle = 0.5 * axle_length_m_;
  const bool euler = integrator_kind_ == IntegratorKind::kEuler;
  const int m = inputs_;
  const int h = hidden_;
  const double* v = params.data();
  const double* w0 = v + h * m + h;
  const double* w1 = w0 + h;

  const models::Pose<double>& q0 = loop_->initial_pose();
  double state[8] = {q0.x, q0.y, q0.theta, 0.0, 0.0, 0.0, 0.0, 0.0};
  bool finite = true;
  double sum_sq = 0.0;  // J's sum: finite residuals whose squares overflow are not finite
  for (int k = 0; k < n; ++k) {
    Step(params, k, sensitivities, state, t);
    sum_sq += t[kEx] * t[kEx] + t[kEy] * t[kEy] + t[kEth] * t[kEth];
    if (!out.residuals.empty()) {
      out.residuals[3 * k] = residual_factor * t[kEx];
      out.residuals[3 * k + 1] = residual_factor * t[kEy];
      out.residuals[3 * k + 2] = residual_factor * t[kEth];
    }
    if (!out.wheels.empty()) {
      out.wheels[2 * k] = t[kRight];
      out.wheels[2 * k + 1] = t[kLeft];
    }
    finite = finite && std::isfinite(t[kEx] + t[kEy] + t[kEth] + t[kRight] + t[kLeft]);
    if (!sensitivities) continue;

    const double c = t[kCos];
    const double s = t[kSin];
    // Residual rows: de[k]/dw = -dq[k]/dw (the wrap has slope 1).
    if (!out.residual_jacobian.empty()) {
      for (int a = 0; a < 3; ++a) {
        double* row = out.residual_jacobian.data() + static_cast<std::size_t>(3 * k + a) * p;
        const double* src = sq[a];
        for (int j = 0; j < p; ++j) row[j] = -residual_factor * src[j];
      }
    }
    // em = Rot(theta) (r - q):
    //   d emx = -c dx - s dy + emy dtheta,  d emy = s dx - c dy - emx dtheta,  d ethm = -dtheta.
    {
      const double emx = t[kEmx];
      const double emy = t[kEmy];
      for (int j = 0; j < p; ++j) {
        const double dx = sq[0][j];
        const double dy = sq[1][j];
        const double dth = sq[2][j];
        sem[0][j] = -c * dx - s * dy + emy * dth;
        sem[1][j] = s * dx - c * dy - emx * dth;
        sem[2][j] = -dth;
      }
    }
    if (k == 0) {
      for (int a = 0; a < 3; ++a) std::copy(sem[a], sem[a] + p, sprev[a]);
    }
    // Controller: d(VR, VL)[k]/dw.
    std::fill(sout[0], sout[0] + p, 0.0);
    std::fill(sout[1], sout[1] + p, 0.0);
    if (controller_kind_ == ControllerKind::kMlp) {
      const double* x = t + kTapeFixed;
      const double* f = x + m;
      const double* slope = f + padded_hidden_;
      // Through the inputs: d out_o = sum_i A[o][i] d in_i, A = W diag(F') V.
      double a0[models::MlpStructure::kMaxInputs] = {};
      double a1[models::MlpStructure::kMaxInputs] = {};
      for (int jj = 0; jj < h; ++jj) {
        const double g0 = w0[jj] * slope[jj];
        const double g1 = w1[jj] * slope[jj];
        const double* row = v + jj * m;
        for (int i = 0; i < m; ++i) {
          a0[i] += g0 * row[i];
          a1[i] += g1 * row[i];
        }
      }
      for (int i = 0; i < m; ++i) {
        const int kind = input_kind_[i];
        const double* src = kind < 3   ? sem[kind]
                            : kind < 6 ? sprev[kind - 3]
                            : kind < 8 ? swheel[kind - 6]
                                       : nullptr;
        if (src == nullptr) continue;
        const double c0 = a0[i];
        const double c1 = a1[i];
        for (int j = 0; j < p; ++j) {
          sout[0][j] += c0 * src[j];
          sout[1][j] += c1 * src[j];
        }
      }
      // Explicit: d out_o / dV[j][i] = W[o][j] F'_j x_i, / dB1[j] = -W[o][j] F'_j,
      // / dW[o][j] = F_j, / dB2[o] = -1.
      const int b1_off = h * m;
      const int w0_off = b1_off + h;
      const int w1_off = w0_off + h;
      const int b2_off = w1_off + h;
      for (int jj = 0; jj < h; ++jj) {
        const double g0 = w0[jj] * slope[jj];
        const double g1 = w1[jj] * slope[jj];
        for (int i = 0; i < m; ++i) {
          sout[0][jj * m + i] += g0 * x[i];
          sout[1][jj * m + i] += g1 * x[i];
        }
        sout[0][b1_off + jj] -= g0;
        sout[1][b1_off + jj] -= g1;
        sout[0][w0_off + jj] += f[jj];
        sout[1][w1_off + jj] += f[jj];
      }
      sout[0][b2_off] -= 1.0;
      sout[1][b2_off + 1] -= 1.0;
      if (mlp_.output == models::MlpOutput::kTwist) {
        for (int j = 0; j < p; ++j) {
          const double dv = sout[0][j];
          const double dw = sout[1][j];
          sout[0][j] = dv + half_axle * dw;
          sout[1][j] = dv - half_axle * dw;
        }
      }
    } else {
      // Kanayama: dV = kx d exm - vr sin(ethm) d ethm (+ exm dkx),
      //           dOmega = vr (ky d eym + kth cos(ethm) d ethm) (+ vr eym dky + vr sin dkth).
      const double vr = t[kRefSpeed];
      const double kx = params[0];
      const double ky = params[1];
      const double kth = params[2];
      const double ks = t[kKanayamaSin];
      const double kc = t[kKanayamaCos];
      for (int j = 0; j < p; ++j) {
        const double dv = kx * sem[0][j] - vr * ks * sem[2][j] + (j == 0 ? t[kEmx] : 0.0);
        const double dw = vr * (ky * sem[1][j] + kth * kc * sem[2][j]) +
                          (j == 1 ? vr * t[kEmy] : 0.0) + (j == 2 ? vr * ks : 0.0);
        sout[0][j] = dv + half_axle * dw;
        sout[1][j] = dv - half_axle * dw;
      }
    }
    if (t[kMaskRight] == 0.0) std::fill(sout[0], sout[0] + p, 0.0);
    if (t[kMaskLeft] == 0.0) std::fill(sout[1], sout[1] + p, 0.0);
    if (!out.wheel_jacobian.empty()) {
      for (int a = 0; a < 2; ++a) {
        std::copy(sout[a], sout[a] + p,
                  out.wheel_jacobian.data() + static_cast<std::size_t>(2 * k + a) * p);
      }
    }
    // Integrator: dq[k+1]/dw.
    const double speed = t[kSpeed];
    if (integrator_kind_ == IntegratorKind::kCvode) {
      // dq[k+1] = P dq[k] + U d(V, Omega), CVODES' step Jacobian.
      const double* pj = t + kStepJacobian;
      const double* uj = t + kStepTwistJacobian;
      for (int j = 0; j < p; ++j) {
        const double dv = 0.5 * (sout[0][j] + sout[1][j]);
        const double dw = (sout[0][j] - sout[1][j]) * inv_axle;
        const double dx = sq[0][j];
        const double dy = sq[1][j];
        const double dth = sq[2][j];
        for (int r = 0; r < 3; ++r) {
          sq[r][j] = pj[3 * r] * dx + pj[3 * r + 1] * dy + pj[3 * r + 2] * dth + uj[2 * r] * dv +
                     uj[2 * r + 1] * dw;
        }
      }
    } else if (euler) {
      const double vs = speed * s;
      const double vc = speed * c;
      for (int j = 0; j < p; ++j) {
        const double dv = 0.5 * (sout[0][j] + sout[1][j]);
        const double dw = (sout[0][j] - sout[1][j]) * inv_axle;
        const double dth = sq[2][j];
        sq[0][j] += dt * (c * dv - vs * dth);
        sq[1][j] += dt * (s * dv + vc * dth);
        sq[2][j] = dth + dt * dw;
      }
    } else {
      const double sinc = t[kSinc];
      const double sinc_slope = t[kSincSlope];
      const double chord = t[kChord];
      const double mc = t[kMidCos];
      const double ms = t[kMidSin];
      for (int j = 0; j < p; ++j) {
        const double dv = 0.5 * (sout[0][j] + sout[1][j]);
        const double dw = (sout[0][j] - sout[1][j]) * inv_axle;
        const double dth = sq[2][j];
        const double dhalf = (0.5 * dt) * dw;
        const double dchord = dt * (sinc * dv + speed * sinc_slope * dhalf);
        const double dphi = dth + dhalf;
        sq[0][j] += mc * dchord - chord * ms * dphi;
        sq[1][j] += ms * dchord + chord * mc * dphi;
        sq[2][j] = dth + dt * dw;
      }
    }
    // Step k+1's previous error and wheel speeds are this step's.
    std::swap(sprev[0], sem[0]);
    std::swap(sprev[1], sem[1]);
    std::swap(sprev[2], sem[2]);
    std::swap(swheel[0], sout[0]);
    std::swap(swheel[1], sout[1]);
  }
  finite = finite && std::isfinite(sum_sq);
  if (sensitivities && finite) {
    // The sensitivities are linear recurrences: a non-finite entry anywhere stays non-finite
    // in the final pose's rows.
    finite = AllFinite(sq[0], p) && AllFinite(sq[1], p) && AllFinite(sq[2], p) &&
             AllFinite(swheel[0], p) && AllFinite(swheel[1], p);
  }
  return finite;
}

}  // namespace kinetune::toolbox

#include "kinetune/models/mlp_derivatives.h"

#include <algorithm>
#include <cmath>

#include "kinetune/models/output_stage.h"
#include "kinetune/models/vector_sigmoid.h"

namespace kinetune::models {

namespace {

constexpr int kLanes = 4;  // the vectorised MLP kernel's lanes (mlp_forward.cc)

// Fixed fields of a step's tape; then the inputs x (m), hidden values F(z) and slopes F'(z)
// (padded_hidden each).
enum TapeField : int {
  kOut0,       // the network's raw outputs
  kOut1,
  kMaskRight,  // 1 where the saturation passes VR through, 0 where it clamps
  kMaskLeft,
  kFixed
};

// slope[j] = F'(z_j) from F(z_j) itself, j < h.
void ActivationSlopes(Activation activation, const double* f, int h, double* slope) {
  switch (activation) {
    case Activation::kBipolarSigmoid:
      for (int j = 0; j < h; ++j) slope[j] = 0.5 * (1.0 - f[j]) * (1.0 + f[j]);
      break;
    case Activation::kTanh:
      for (int j = 0; j < h; ++j) slope[j] = (1.0 - f[j]) * (1.0 + f[j]);
      break;
    case Activation::kLogistic:
      for (int j = 0; j < h; ++j) slope[j] = f[j] * (1.0 - f[j]);
      break;
  }
}

}  // namespace

MlpDerivatives::MlpDerivatives(MlpStructure structure, DiffDriveParams robot)
    : structure_(std::move(structure)),
      robot_(robot),
      inputs_(structure_.NumInputs()),
      hidden_(structure_.hidden_size),
      padded_hidden_((structure_.hidden_size + kLanes - 1) / kLanes * kLanes) {}

int MlpDerivatives::TapeSize() const { return kFixed + inputs_ + 2 * padded_hidden_; }

void MlpDerivatives::RecordInputs(const ControllerSignals& s, double* t) const {
  double* x = t + kFixed;
  for (int i = 0; i < inputs_; ++i) x[i] = s[static_cast<int>(structure_.inputs[i])];
}

WheelSpeeds<double> MlpDerivatives::Finish(const ControllerSignals& s, double out0, double out1,
                                           double* t) const {
  const double* f = t + kFixed + inputs_;
  double* slope = t + kFixed + inputs_ + padded_hidden_;
  ActivationSlopes(structure_.activation, f, hidden_, slope);
  std::fill(slope + hidden_, slope + padded_hidden_, 0.0);
  t[kOut0] = out0;
  t[kOut1] = out1;
  const Twist<double> reference{s[static_cast<int>(ControllerSignal::kReferenceSpeed)],
                                s[static_cast<int>(ControllerSignal::kReferenceTurnRate)]};
  return ApplyOutputStage(structure_.output, robot_, structure_.wheel_speed_limit_mps, reference,
                          out0, out1, t + kMaskRight);
}

WheelSpeeds<double> MlpDerivatives::Forward(std::span<const double> w, const ControllerSignals& s,
                                            double* t) const {
  const int m = inputs_;
  const int h = hidden_;
  const int hp = padded_hidden_;
  RecordInputs(s, t);
  const double* x = t + kFixed;
  double* f = t + kFixed + m;  // hidden values F(z_j), padded
  const double* v = w.data();  // V, h x m row-major
  const double* b1 = v + h * m;
  const double* w0 = b1 + h;
  const double* w1 = w0 + h;
  const double* b2 = w1 + h;
  for (int j = 0; j < h; ++j) {
    const double* row = v + j * m;
    double d = row[0] * x[0];
    for (int i = 1; i < m; ++i) d += row[i] * x[i];
    f[j] = d - b1[j];
  }
  for (int j = h; j < hp; ++j) f[j] = 0.0;
  switch (structure_.activation) {
    case Activation::kBipolarSigmoid: BipolarSigmoidInPlace(f, hp); break;
    case Activation::kLogistic: LogisticInPlace(f, hp); break;
    case Activation::kTanh:
      for (int j = 0; j < hp; ++j) f[j] = std::tanh(f[j]);
      break;
  }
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
  return Finish(s, ((acc0[0] + acc0[1]) + (acc0[2] + acc0[3])) - b2[0],
                ((acc1[0] + acc1[1]) + (acc1[2] + acc1[3])) - b2[1], t);
}

WheelSpeeds<double> MlpDerivatives::Replay(std::span<const double> /*w*/,
                                           const ControllerSignals& s, const double* recorded,
                                           double* t) const {
  RecordInputs(s, t);
  double* f = t + kFixed + inputs_;
  // The padding nodes' values are never read (their slopes are 0 and Reverse and Tangent stop
  // at h): 0 in place of Forward's F(0).
  std::copy(recorded + 2, recorded + 2 + hidden_, f);
  std::fill(f + hidden_, f + padded_hidden_, 0.0);
  return Finish(s, recorded[0], recorded[1], t);
}

void MlpDerivatives::Reverse(std::span<const double> w, const double* t,
                             const WheelSpeeds<double>& u_bar, std::span<double> w_bar,
                             double* s_bar) const {
  const int m = inputs_;
  const int h = hidden_;
  const auto [out0_bar, out1_bar] =
      OutputStageAdjoint(structure_.output, robot_, t + kMaskRight, u_bar);
  const double* v = w.data();
  const double* w0 = v + h * m + h;
  const double* w1 = w0 + h;
  double* g_v = w_bar.data();
  double* g_b1 = g_v + h * m;
  double* g_w0 = g_b1 + h;
  double* g_w1 = g_w0 + h;
  double* g_b2 = g_w1 + h;
  const double* x = t + kFixed;
  const double* f = x + m;
  const double* slope = f + padded_hidden_;
  g_b2[0] -= out0_bar;
  g_b2[1] -= out1_bar;
  double x_bar[MlpStructure::kMaxInputs] = {};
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
    const int signal = static_cast<int>(structure_.inputs[i]);
    if (signal < kNumStateSignals) s_bar[signal] += x_bar[i];  // the reference's: constants
  }
}

void MlpDerivatives::Tangent(std::span<const double> w, const double* t,
                             const double* const* s_rows, double* right_row,
                             double* left_row) const {
  const int m = inputs_;
  const int h = hidden_;
  const int p = static_cast<int>(w.size());
  const double* v = w.data();
  const double* w0 = v + h * m + h;
  const double* w1 = w0 + h;
  const double* x = t + kFixed;
  const double* f = x + m;
  const double* slope = f + padded_hidden_;
  double* out[2] = {right_row, left_row};
  std::fill(out[0], out[0] + p, 0.0);
  std::fill(out[1], out[1] + p, 0.0);
  // Through the inputs: d out_o = sum_i A[o][i] d in_i, A = W diag(F') V.
  double a0[MlpStructure::kMaxInputs] = {};
  double a1[MlpStructure::kMaxInputs] = {};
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
    const int signal = static_cast<int>(structure_.inputs[i]);
    if (signal >= kNumStateSignals) continue;  // the reference's: constants
    const double* src = s_rows[signal];
    const double c0 = a0[i];
    const double c1 = a1[i];
    for (int j = 0; j < p; ++j) {
      out[0][j] += c0 * src[j];
      out[1][j] += c1 * src[j];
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
      out[0][jj * m + i] += g0 * x[i];
      out[1][jj * m + i] += g1 * x[i];
    }
    out[0][b1_off + jj] -= g0;
    out[1][b1_off + jj] -= g1;
    out[0][w0_off + jj] += f[jj];
    out[1][w1_off + jj] += f[jj];
  }
  out[0][b2_off] -= 1.0;
  out[1][b2_off + 1] -= 1.0;
  OutputStageTangent(structure_.output, robot_, t + kMaskRight, p, out[0], out[1]);
}

}  // namespace kinetune::models

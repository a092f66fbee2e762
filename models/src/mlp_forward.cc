#include "kinetune/models/mlp_forward.h"

#include <array>
#include <cmath>

#include "exp_kernel.h"

namespace kinetune::models {

namespace {

constexpr int kLanes = 4;

int Padded(int hidden) { return MlpPaddedHidden(hidden); }
static_assert(MlpPaddedHidden(17) == 20 && MlpPaddedHidden(20) % kLanes == 0);

// Workspace: Vt (inputs x padded, row i = the weights of input i), B1, W row 0, W row 1 (each
// padded), B2 (2).
struct Layout {
  int hp;
  const double* vt;
  const double* b1;
  const double* w0;
  const double* w1;
  const double* b2;
};

Layout LayoutOf(const double* workspace, int inputs, int hidden) {
  const int hp = Padded(hidden);
  const double* vt = workspace;
  const double* b1 = vt + inputs * hp;
  return {hp, vt, b1, b1 + hp, b1 + 2 * hp, b1 + 3 * hp};
}

}  // namespace

int MlpWorkspaceSize(int inputs, int hidden) { return (inputs + 3) * Padded(hidden) + 2; }

void PrepareMlpWorkspace(const double* weights, int inputs, int hidden, double* workspace) {
  const int m = inputs;
  const int h = hidden;
  const int hp = Padded(h);
  const double* v = weights;      // V, h x m row-major
  const double* b1 = v + h * m;   // B1
  const double* w2 = b1 + h;      // W, 2 x h row-major
  const double* b2 = w2 + 2 * h;  // B2
  double* out = workspace;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < hp; ++j) *out++ = j < h ? v[j * m + i] : 0.0;
  }
  for (const double* row : {b1, w2, w2 + h}) {
    for (int j = 0; j < hp; ++j) *out++ = j < h ? row[j] : 0.0;
  }
  *out++ = b2[0];
  *out++ = b2[1];
}

namespace {

// kInputs, kPadded > 0: the sizes are compile-time constants (the paper's 8 inputs and 17
// nodes, padded to 20), so the compiler unrolls the short loops; 0: they come at run time.
template <int kInputs, int kPadded>
[[gnu::always_inline]] inline void Forward(const double* workspace, const double* x, int run_inputs,
                                           int hidden, Activation activation, double* outputs) {
  const int inputs = kInputs > 0 ? kInputs : run_inputs;
  Layout w = LayoutOf(workspace, inputs, hidden);
  const int hp = kPadded > 0 ? kPadded : w.hp;
  alignas(32) std::array<double, MlpStructure::kMaxHidden + kLanes> d;
  for (int j = 0; j < hp; ++j) d[j] = w.vt[j] * x[0];
  for (int i = 1; i < inputs; ++i) {
    const double xi = x[i];
    const double* row = w.vt + i * hp;
    for (int j = 0; j < hp; ++j) d[j] += row[j] * xi;
  }
  switch (activation) {
    case Activation::kBipolarSigmoid:
      for (int j = 0; j < hp; ++j) d[j] = internal::BipolarSigmoid(d[j] - w.b1[j]);
      break;
    case Activation::kLogistic:
      for (int j = 0; j < hp; ++j) d[j] = 1.0 / (1.0 + internal::ClampedExp(w.b1[j] - d[j]));
      break;
    case Activation::kTanh:
      for (int j = 0; j < hp; ++j) d[j] = std::tanh(d[j] - w.b1[j]);
      break;
  }
  // Four partial sums per output, lane l summing nodes l, l + 4, ...; padded nodes add 0.
  double acc0[kLanes] = {0, 0, 0, 0};
  double acc1[kLanes] = {0, 0, 0, 0};
  for (int j = 0; j < hp; j += kLanes) {
    for (int l = 0; l < kLanes; ++l) {
      acc0[l] += w.w0[j + l] * d[j + l];
      acc1[l] += w.w1[j + l] * d[j + l];
    }
  }
  outputs[0] = ((acc0[0] + acc0[1]) + (acc0[2] + acc0[3])) - w.b2[0];
  outputs[1] = ((acc1[0] + acc1[1]) + (acc1[2] + acc1[3])) - w.b2[1];
}

}  // namespace

KINETUNE_VECTOR_CLONES void MlpForward(const double* workspace, const double* x, int inputs,
                                       int hidden, Activation activation, double* outputs) {
  if (inputs == 8 && Padded(hidden) == 20) {
    Forward<8, 20>(workspace, x, inputs, hidden, activation, outputs);
  } else {
    Forward<0, 0>(workspace, x, inputs, hidden, activation, outputs);
  }
}

}  // namespace kinetune::models

#pragma once
// The paper's neural kinematic controller (eq. 23-26, paper-preset section 4):
//   d_j = sum_i V[j][i] in_i - B1[j],  h_j = F(d_j),  (VR, VL)[o] = sum_j W[o][j] h_j - B2[o],
// with F the bipolar sigmoid 2 / (1 + exp(-d)) - 1 in the preset.

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "kinetune/models/controller.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/loop_step.h"
#include "kinetune/models/mlp_derivatives.h"
#include "kinetune/models/mlp_structure.h"
#include "kinetune/models/output_stage.h"
#include "kinetune/models/mlp_forward.h"
#include "kinetune/models/vector_sigmoid.h"

namespace kinetune::models {

template <typename T>
T Activate(Activation activation, const T& d) {
  using std::exp;
  using std::tanh;
  switch (activation) {
    case Activation::kBipolarSigmoid: return 2.0 / (1.0 + exp(-d)) - 1.0;
    case Activation::kTanh: return tanh(d);
    case Activation::kLogistic: return 1.0 / (1.0 + exp(-d));
  }
  return d;
}

/// Applies the activation to d[0..n) in place. The double path batches the exponentials into
/// a vectorised kernel: the 17 sigmoids of a step are most of the rollout's cost.
inline void ActivateInPlace(Activation activation, double* d, int n) {
  switch (activation) {
    case Activation::kBipolarSigmoid: BipolarSigmoidInPlace(d, n); break;
    case Activation::kTanh:
      for (int i = 0; i < n; ++i) d[i] = std::tanh(d[i]);
      break;
    case Activation::kLogistic: LogisticInPlace(d, n); break;
  }
}

static_assert((MlpStructure::kMaxInputs + 3) * (MlpStructure::kMaxHidden + 3) + 2 <=
              Controller<double>::kMaxWorkspace);

template <typename T>
class MlpController final : public Controller<T> {
 public:
  /// Throws std::invalid_argument when the structure or the robot is invalid.
  MlpController(MlpStructure structure, DiffDriveParams robot)
      : structure_(std::move(structure)),
        robot_(robot),
        derivatives_(Checked(structure_, robot_)) {}

  std::string_view Name() const override { return "mlp"; }
  int NumParameters() const override { return structure_.NumParameters(); }
  ParameterBox DefaultBox() const override {
    return InputScaledBox(NumParameters(), structure_.weight_bound, structure_.hidden_size,
                          structure_.NumInputs(), structure_.input_scales);  // V: hidden x m
  }
  const MlpStructure& structure() const { return structure_; }
  int PreviewSteps() const override {
    return ReadsPreview(structure_.inputs) ? structure_.preview_steps : 0;
  }
  bool ReadsErrorAhead() const override { return models::ReadsErrorAhead(structure_.inputs); }
  /// The robot the output stage turns a twist into wheel speeds for.
  const DiffDriveParams& robot() const { return robot_; }

  const ControllerDerivatives* Derivatives() const override {
    if constexpr (std::is_same_v<T, double>) return &derivatives_;
    return nullptr;
  }

  std::optional<LaneNetwork> Lanes() const override {
    if constexpr (std::is_same_v<T, double>) return LaneNetwork{&structure_, &robot_};
    return std::nullopt;
  }

  int WorkspaceSize() const override {
    if constexpr (std::is_same_v<T, double>) {
      return MlpWorkspaceSize(structure_.NumInputs(), structure_.hidden_size);
    }
    return 0;
  }

  void Prepare(std::span<const T> w, std::span<T> workspace) const override {
    if constexpr (std::is_same_v<T, double>) {
      PrepareMlpWorkspace(w.data(), structure_.NumInputs(), structure_.hidden_size,
                          workspace.data());
    }
  }

  /// Without a prepared workspace (a caller outside a rollout) the double path prepares one
  /// on the stack itself.
  WheelSpeeds<T> Compute(std::span<const T> w, std::span<const T> workspace,
                         const ControllerInput<T>& in) const override {
    const int m = structure_.NumInputs();
    const int h = structure_.hidden_size;
    // Every candidate input in MlpInput's order, then the configured ones picked by index:
    // no branch per input.
    const std::array<T, MlpStructure::kMaxInputs> all = SignalArrayOf(in);
    std::array<T, MlpStructure::kMaxInputs> x;
    for (int i = 0; i < m; ++i) x[i] = all[static_cast<int>(structure_.inputs[i])];

    T out0, out1;
    if constexpr (std::is_same_v<T, double>) {
      double out[2];
      if (workspace.empty()) {
        std::array<double, Controller<T>::kMaxWorkspace> own;
        PrepareMlpWorkspace(w.data(), m, h, own.data());
        MlpForward(own.data(), x.data(), m, h, structure_.activation, out);
      } else {
        MlpForward(workspace.data(), x.data(), m, h, structure_.activation, out);
      }
      out0 = out[0];
      out1 = out[1];
    } else {
      // One node at a time: no buffer of h derivative-carrying scalars.
      const T* v = w.data();        // V, h x m row-major
      const T* b1 = v + h * m;      // B1
      const T* w2 = b1 + h;         // W, 2 x h row-major
      const T* b2 = w2 + 2 * h;     // B2
      out0 = T(0.0);
      out1 = T(0.0);
      for (int j = 0; j < h; ++j) {
        const T hj = Activate(structure_.activation, Dot(v + j * m, x.data(), m) - b1[j]);
        out0 += w2[j] * hj;
        out1 += w2[h + j] * hj;
      }
      out0 -= b2[0];
      out1 -= b2[1];
    }
    return ApplyOutputStage(structure_.output, robot_, structure_.wheel_speed_limit_mps,
                            in.reference_twist, out0, out1, nullptr);
  }

 private:
  static T Dot(const T* a, const T* b, int n) {
    T sum = T(0.0);
    for (int i = 0; i < n; ++i) sum += a[i] * b[i];
    return sum;
  }

  static MlpDerivatives Checked(const MlpStructure& structure, const DiffDriveParams& robot) {
    std::string error;
    if (!structure.IsValid(&error) || !robot.IsValid(&error)) throw std::invalid_argument(error);
    return MlpDerivatives(structure, robot);
  }

  const MlpStructure structure_;
  const DiffDriveParams robot_;
  const MlpDerivatives derivatives_;
};

}  // namespace kinetune::models

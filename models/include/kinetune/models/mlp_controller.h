#pragma once
// The paper's neural kinematic controller (eq. 23-26, paper-preset section 4):
//   d_j = sum_i V[j][i] in_i - B1[j],  h_j = F(d_j),  (VR, VL)[o] = sum_j W[o][j] h_j - B2[o],
// with F the bipolar sigmoid 2 / (1 + exp(-d)) - 1 in the preset.

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include <Eigen/Core>

#include "kinetune/models/controller.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/mlp_structure.h"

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

/// Applies the activation to d[0..n) in place. The double path batches the exponentials so
/// that Eigen evaluates them two at a time in SIMD registers: the 17 sigmoids of a step are
/// most of the rollout's cost.
inline void ActivateInPlace(Activation activation, double* d, int n) {
  Eigen::Map<Eigen::ArrayXd> a(d, n);
  switch (activation) {
    case Activation::kBipolarSigmoid: a = 2.0 / (1.0 + (-a).exp()) - 1.0; break;
    case Activation::kTanh: a = a.tanh(); break;
    case Activation::kLogistic: a = 1.0 / (1.0 + (-a).exp()); break;
  }
}

template <typename T>
class MlpController final : public Controller<T> {
 public:
  /// Throws std::invalid_argument when the structure or the robot is invalid.
  MlpController(MlpStructure structure, DiffDriveParams robot)
      : structure_(std::move(structure)), robot_(robot) {
    std::string error;
    if (!structure_.IsValid(&error) || !robot_.IsValid(&error)) {
      throw std::invalid_argument(error);
    }
  }

  std::string_view Name() const override { return "mlp"; }
  int NumParameters() const override { return structure_.NumParameters(); }
  ParameterBox DefaultBox() const override {
    const auto n = static_cast<std::size_t>(NumParameters());
    return {std::vector<double>(n, -structure_.weight_bound),
            std::vector<double>(n, structure_.weight_bound)};
  }
  const MlpStructure& structure() const { return structure_; }

  WheelSpeeds<T> Compute(std::span<const T> w, const ControllerInput<T>& in) const override {
    const int m = structure_.NumInputs();
    const int h = structure_.hidden_size;
    std::array<T, MlpStructure::kMaxInputs> x;
    for (int i = 0; i < m; ++i) x[i] = Input(structure_.inputs[i], in);

    const T* v = w.data();        // V, h x m row-major
    const T* b1 = v + h * m;      // B1
    const T* w2 = b1 + h;         // W, 2 x h row-major
    const T* b2 = w2 + 2 * h;     // B2
    T out0 = T(0.0), out1 = T(0.0);
    if constexpr (std::is_same_v<T, double>) {
      alignas(16) std::array<double, MlpStructure::kMaxHidden> hidden;
      for (int j = 0; j < h; ++j) hidden[j] = Dot(v + j * m, x.data(), m) - b1[j];
      ActivateInPlace(structure_.activation, hidden.data(), h);
      out0 = Dot(w2, hidden.data(), h);
      out1 = Dot(w2 + h, hidden.data(), h);
    } else {
      // One neuron at a time: no buffer of h derivative-carrying scalars.
      for (int j = 0; j < h; ++j) {
        const T hj = Activate(structure_.activation, Dot(v + j * m, x.data(), m) - b1[j]);
        out0 += w2[j] * hj;
        out1 += w2[h + j] * hj;
      }
    }
    out0 -= b2[0];
    out1 -= b2[1];
    WheelSpeeds<T> wheels = structure_.output == MlpOutput::kTwist
                                ? ToWheelSpeeds(Twist<T>{out0, out1}, robot_)
                                : WheelSpeeds<T>{out0, out1};
    if (structure_.wheel_speed_limit_mps > 0) {
      wheels.right = Saturate(wheels.right);
      wheels.left = Saturate(wheels.left);
    }
    return wheels;
  }

 private:
  static T Dot(const T* a, const T* b, int n) {
    T sum = T(0.0);
    for (int i = 0; i < n; ++i) sum += a[i] * b[i];
    return sum;
  }

  // Clamping: outside the limit the value is a constant, so its subgradient is 0.
  T Saturate(const T& value) const {
    const double limit = structure_.wheel_speed_limit_mps;
    if (value > limit) return T(limit);
    if (value < -limit) return T(-limit);
    return value;
  }

  static T Input(MlpInput input, const ControllerInput<T>& in) {
    switch (input) {
      case MlpInput::kErrorX: return in.error.x;
      case MlpInput::kErrorY: return in.error.y;
      case MlpInput::kErrorTheta: return in.error.theta;
      case MlpInput::kPreviousErrorX: return in.previous_error.x;
      case MlpInput::kPreviousErrorY: return in.previous_error.y;
      case MlpInput::kPreviousErrorTheta: return in.previous_error.theta;
      case MlpInput::kPreviousWheelRight: return in.previous_wheels.right;
      case MlpInput::kPreviousWheelLeft: return in.previous_wheels.left;
      case MlpInput::kReferenceSpeed: return T(in.reference_twist.v);
      case MlpInput::kReferenceTurnRate: return T(in.reference_twist.omega);
    }
    return T(0.0);
  }

  const MlpStructure structure_;
  const DiffDriveParams robot_;
};

}  // namespace kinetune::models

#pragma once
// A linear state-feedback law over the configurable signals (the MLP's inputs):
//   (o0, o1) = K s + b,   K: 2 x m,  b: 2,  s: the configured inputs (ControllerSignal),
// where (o0, o1) are the wheel speeds (VR, VL) or, with the twist output, (V, Omega) turned
// into wheel speeds by the robot; with an optional symmetric wheel-speed saturation. Its
// decision vector is K row-major, then b (2m + 2 numbers), searched in [-gain_bound,
// gain_bound]. The simplest controller a gradient or a metaheuristic can tune, and the
// baseline a network must beat to justify its hidden layer.

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "kinetune/models/controller.h"
#include "kinetune/models/controller_derivatives.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/loop_step.h"
#include "kinetune/models/mlp_structure.h"
#include "kinetune/models/output_stage.h"

namespace kinetune::models {

struct LinearStructure {
  std::vector<ControllerSignal> inputs = PaperMlpInputs();
  ControllerOutput output = ControllerOutput::kWheelSpeeds;
  /// Symmetric wheel-speed saturation |VR|, |VL| <= limit (m/s); 0 means none.
  double wheel_speed_limit_mps = 0.0;
  /// Samples beyond the chased one that the *_ahead inputs read (ignored without them).
  int preview_steps = 2;
  /// Default search box of every entry of K and b, [-gain_bound, gain_bound]; the entries of K
  /// that read input i, [-gain_bound, gain_bound] * InputScale(input_scales, i).
  double gain_bound = 2.0;
  std::vector<double> input_scales;

  int NumInputs() const { return static_cast<int>(inputs.size()); }
  int NumParameters() const { return 2 * NumInputs() + 2; }
  bool IsValid(std::string* error) const {
    if (!ControllerInputsAreValid(inputs, error)) return false;
    if (!WheelSpeedLimitIsValid(wheel_speed_limit_mps, error)) return false;
    if (!PreviewStepsIsValid(preview_steps, error)) return false;
    if (!InputScalesAreValid(input_scales, inputs.size(), error)) return false;
    if (!(gain_bound > 0) || !std::isfinite(gain_bound)) {
      if (error != nullptr) {
        *error = "controller.gain_bound = " + std::to_string(gain_bound) +
                 "; must be a finite number > 0";
      }
      return false;
    }
    return true;
  }
};

namespace linear_law {

// The law's operations, written once for the rollout (any scalar) and for the derivatives'
// forward pass, so both give the same bits: each output sums its products in input order, then
// adds its bias; then the output stage (output_stage.h), whose saturation slopes go to `mask`
// (if not null).
template <typename T, typename Signal>
WheelSpeeds<T> Apply(const LinearStructure& s, const DiffDriveParams& robot, const T* w,
                     const Signal& signal, const Twist<double>& reference, double* mask) {
  const int m = s.NumInputs();
  const T* k0 = w;
  const T* k1 = w + m;
  const T* b = w + 2 * m;
  T out0 = k0[0] * signal(0);
  T out1 = k1[0] * signal(0);
  for (int i = 1; i < m; ++i) {
    out0 += k0[i] * signal(i);
    out1 += k1[i] * signal(i);
  }
  out0 += b[0];
  out1 += b[1];
  return ApplyOutputStage(s.output, robot, s.wheel_speed_limit_mps, reference, out0, out1, mask);
}

}  // namespace linear_law

/// The law's exact derivatives at one step. Tape: the saturation's masks, then the inputs.
class LinearDerivatives final : public ControllerDerivatives {
 public:
  LinearDerivatives(LinearStructure structure, DiffDriveParams robot)
      : structure_(std::move(structure)), robot_(robot) {}

  int TapeSize() const override { return 2 + structure_.NumInputs(); }

  WheelSpeeds<double> Forward(std::span<const double> w, const ControllerSignals& s,
                              double* t) const override {
    double* x = t + 2;
    for (int i = 0; i < structure_.NumInputs(); ++i) {
      x[i] = s[static_cast<int>(structure_.inputs[i])];
    }
    const Twist<double> reference{s[static_cast<int>(ControllerSignal::kReferenceSpeed)],
                                  s[static_cast<int>(ControllerSignal::kReferenceTurnRate)]};
    return linear_law::Apply(structure_, robot_, w.data(), [x](int i) { return x[i]; },
                             reference, t);
  }

  void Reverse(std::span<const double> w, const double* t, const WheelSpeeds<double>& u_bar,
               std::span<double> w_bar, double* s_bar) const override {
    const int m = structure_.NumInputs();
    const std::array<double, 2> o_bar = OutputStageAdjoint(structure_.output, robot_, t, u_bar);
    const double* x = t + 2;
    for (int i = 0; i < m; ++i) {
      w_bar[i] += o_bar[0] * x[i];
      w_bar[m + i] += o_bar[1] * x[i];
      const int signal = static_cast<int>(structure_.inputs[i]);
      if (signal < kNumStateSignals) s_bar[signal] += w[i] * o_bar[0] + w[m + i] * o_bar[1];
    }
    w_bar[2 * m] += o_bar[0];
    w_bar[2 * m + 1] += o_bar[1];
  }

  void Tangent(std::span<const double> w, const double* t, const double* const* s_rows,
               double* right_row, double* left_row) const override {
    const int m = structure_.NumInputs();
    const int p = static_cast<int>(w.size());
    double* out[2] = {right_row, left_row};
    std::fill(out[0], out[0] + p, 0.0);
    std::fill(out[1], out[1] + p, 0.0);
    const double* x = t + 2;
    for (int i = 0; i < m; ++i) {
      const int signal = static_cast<int>(structure_.inputs[i]);
      if (signal < kNumStateSignals) {
        const double* src = s_rows[signal];
        for (int j = 0; j < p; ++j) {
          out[0][j] += w[i] * src[j];
          out[1][j] += w[m + i] * src[j];
        }
      }
      out[0][i] += x[i];
      out[1][m + i] += x[i];
    }
    out[0][2 * m] += 1.0;
    out[1][2 * m + 1] += 1.0;
    OutputStageTangent(structure_.output, robot_, t, p, out[0], out[1]);
  }

 private:
  const LinearStructure structure_;
  const DiffDriveParams robot_;
};

template <typename T>
class LinearController final : public Controller<T> {
 public:
  static constexpr std::string_view kName = "linear";

  /// Throws std::invalid_argument when the structure or the robot is invalid.
  LinearController(LinearStructure structure, DiffDriveParams robot)
      : structure_(Checked(std::move(structure), robot)),
        robot_(robot),
        derivatives_(structure_, robot_) {}

  std::string_view Name() const override { return kName; }
  int NumParameters() const override { return structure_.NumParameters(); }
  ParameterBox DefaultBox() const override {
    return InputScaledBox(NumParameters(), structure_.gain_bound, 2, structure_.NumInputs(),
                          structure_.input_scales);  // K: 2 x m
  }
  const LinearStructure& structure() const { return structure_; }
  int PreviewSteps() const override {
    return ReadsPreview(structure_.inputs) ? structure_.preview_steps : 0;
  }
  bool ReadsErrorAhead() const override { return models::ReadsErrorAhead(structure_.inputs); }

  WheelSpeeds<T> Compute(std::span<const T> w, std::span<const T> /*workspace*/,
                         const ControllerInput<T>& in) const override {
    const std::array<T, kNumControllerSignals> all = SignalArrayOf(in);
    const auto& inputs = structure_.inputs;
    return linear_law::Apply(structure_, robot_, w.data(),
                             [&](int i) { return all[static_cast<int>(inputs[i])]; },
                             in.reference_twist, nullptr);
  }

  const ControllerDerivatives* Derivatives() const override {
    if constexpr (std::is_same_v<T, double>) return &derivatives_;
    return nullptr;
  }

 private:
  static LinearStructure Checked(LinearStructure structure, const DiffDriveParams& robot) {
    std::string error;
    if (!structure.IsValid(&error) || !robot.IsValid(&error)) throw std::invalid_argument(error);
    return structure;
  }

  const LinearStructure structure_;
  const DiffDriveParams robot_;
  const LinearDerivatives derivatives_;
};

}  // namespace kinetune::models

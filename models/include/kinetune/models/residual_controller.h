#pragma once
// A base law with a learned correction added to it (a residual policy):
//   (VR, VL)[k] = sat( base(w_b; s[k]) + correction(w_c; s[k]) ),   w = (w_b, w_c),
// with sat the symmetric wheel-speed saturation of output_stage.h (none when the limit is 0).
// Both parts are controllers of their own and carry their own derivatives; this one chains
// them: the adjoint of the sum reaches both parts through the saturation's mask, and the
// sensitivities of each part come from its adjoint (two reverse sweeps per step, one per
// wheel). With a Kanayama base the design tunes the law's gains and the network's weights in
// one decision vector, and a network of zero output leaves Kanayama's law as it is.

#include <algorithm>
#include <array>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "kinetune/models/controller.h"
#include "kinetune/models/controller_derivatives.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/mlp_structure.h"  // WheelSpeedLimitIsValid
#include "kinetune/models/output_stage.h"

namespace kinetune::models {

/// The derivatives of ResidualController's step: the parts' tapes side by side, then the
/// saturation's two masks.
class ResidualDerivatives final : public ControllerDerivatives {
 public:
  ResidualDerivatives(const ControllerDerivatives* base, int base_parameters,
                      const ControllerDerivatives* correction, int correction_parameters,
                      DiffDriveParams robot, double wheel_speed_limit_mps)
      : base_(base),
        correction_(correction),
        base_parameters_(base_parameters),
        correction_parameters_(correction_parameters),
        robot_(robot),
        limit_(wheel_speed_limit_mps) {}

  int TapeSize() const override { return base_->TapeSize() + correction_->TapeSize() + 2; }

  WheelSpeeds<double> Forward(std::span<const double> w, const ControllerSignals& s,
                              double* tape) const override {
    const WheelSpeeds<double> a = base_->Forward(BaseOf(w), s, tape);
    const WheelSpeeds<double> b = correction_->Forward(CorrectionOf(w), s, CorrectionTape(tape));
    return Saturate(a, b, MaskOf(tape));
  }

  // The batched rollout's trace is of the correction's network (the base law's lanes keep
  // none): the base computes its step again, the correction replays its own.
  WheelSpeeds<double> Replay(std::span<const double> w, const ControllerSignals& s,
                             const double* recorded, double* tape) const override {
    const WheelSpeeds<double> a = base_->Forward(BaseOf(w), s, tape);
    const WheelSpeeds<double> b =
        correction_->Replay(CorrectionOf(w), s, recorded, CorrectionTape(tape));
    return Saturate(a, b, MaskOf(tape));
  }

  void Reverse(std::span<const double> w, const double* tape, const WheelSpeeds<double>& u_bar,
               std::span<double> w_bar, double* s_bar) const override {
    const double* mask = MaskOf(tape);
    const WheelSpeeds<double> sum_bar{u_bar.right * mask[0], u_bar.left * mask[1]};
    base_->Reverse(BaseOf(w), tape, sum_bar, w_bar.first(Base()), s_bar);
    correction_->Reverse(CorrectionOf(w), CorrectionTape(tape), sum_bar,
                         w_bar.subspan(Base(), Correction()), s_bar);
  }

  void Tangent(std::span<const double> w, const double* tape, const double* const* s_rows,
               double* right_row, double* left_row) const override {
    const double* mask = MaskOf(tape);
    const std::size_t p = w.size();
    std::fill(right_row, right_row + p, 0.0);
    std::fill(left_row, left_row + p, 0.0);
    double* rows[2] = {right_row, left_row};
    // d u_o / dw = sum_i (d u_o / d s_i) (d s_i / dw) + (partial u_o / partial w): both terms
    // from each part's adjoint of a unit wheel speed.
    std::array<double, Controller<double>::kMaxWorkspace> partial;
    for (int o = 0; o < 2; ++o) {
      if (mask[o] == 0.0) continue;  // a clamped wheel does not move
      const WheelSpeeds<double> unit = o == 0 ? WheelSpeeds<double>{1.0, 0.0}
                                              : WheelSpeeds<double>{0.0, 1.0};
      std::array<double, kNumControllerSignals> s_bar{};
      std::fill(partial.begin(), partial.begin() + static_cast<std::ptrdiff_t>(p), 0.0);
      const std::span<double> all(partial.data(), p);
      base_->Reverse(BaseOf(w), tape, unit, all.first(Base()), s_bar.data());
      correction_->Reverse(CorrectionOf(w), CorrectionTape(tape), unit,
                           all.subspan(Base(), Correction()), s_bar.data());
      for (std::size_t j = 0; j < p; ++j) {
        double sum = partial[j];
        for (int i = 0; i < kNumStateSignals; ++i) sum += s_bar[i] * s_rows[i][j];
        rows[o][j] = sum;
      }
    }
  }

 private:
  std::size_t Base() const { return static_cast<std::size_t>(base_parameters_); }
  std::size_t Correction() const { return static_cast<std::size_t>(correction_parameters_); }
  std::span<const double> BaseOf(std::span<const double> w) const { return w.first(Base()); }
  std::span<const double> CorrectionOf(std::span<const double> w) const {
    return w.subspan(Base(), Correction());
  }
  double* CorrectionTape(double* tape) const { return tape + base_->TapeSize(); }
  const double* CorrectionTape(const double* tape) const { return tape + base_->TapeSize(); }
  double* MaskOf(double* tape) const { return CorrectionTape(tape) + correction_->TapeSize(); }
  const double* MaskOf(const double* tape) const {
    return CorrectionTape(tape) + correction_->TapeSize();
  }
  // ResidualController::Compute's sum and saturation.
  WheelSpeeds<double> Saturate(const WheelSpeeds<double>& a, const WheelSpeeds<double>& b,
                               double* mask) const {
    return ApplyOutputStage(ControllerOutput::kWheelSpeeds, robot_, limit_, Twist<double>{},
                            a.right + b.right, a.left + b.left, mask);
  }

  const ControllerDerivatives* base_;
  const ControllerDerivatives* correction_;
  const int base_parameters_;
  const int correction_parameters_;
  const DiffDriveParams robot_;
  const double limit_;
};

template <typename T>
class ResidualController final : public Controller<T> {
 public:
  /// `name` is the kind's ("kanayama_residual"); the parts are shared, immutable controllers.
  /// Throws std::invalid_argument when a part is missing, the limit is negative or not finite,
  /// or the parts' workspaces do not fit one.
  ResidualController(std::string name, std::shared_ptr<const Controller<T>> base,
                     std::shared_ptr<const Controller<T>> correction, DiffDriveParams robot,
                     double wheel_speed_limit_mps)
      : name_(std::move(name)),
        base_(std::move(base)),
        correction_(std::move(correction)),
        robot_(robot),
        limit_(wheel_speed_limit_mps) {
    if (!base_ || !correction_) {
      throw std::invalid_argument(
          "ResidualController: the base law and the correction are required");
    }
    std::string error;
    if (!WheelSpeedLimitIsValid(limit_, &error)) throw std::invalid_argument(error);
    if (base_->WorkspaceSize() > 0) {
      throw std::invalid_argument("ResidualController: the base law must need no workspace");
    }
    if constexpr (std::is_same_v<T, double>) {
      const ControllerDerivatives* a = base_->Derivatives();
      const ControllerDerivatives* b = correction_->Derivatives();
      if (a != nullptr && b != nullptr) {
        derivatives_ = std::make_unique<ResidualDerivatives>(
            a, base_->NumParameters(), b, correction_->NumParameters(), robot_, limit_);
      }
    }
  }

  std::string_view Name() const override { return name_; }
  int NumParameters() const override {
    return base_->NumParameters() + correction_->NumParameters();
  }
  ParameterBox DefaultBox() const override {
    ParameterBox box = base_->DefaultBox();
    const ParameterBox more = correction_->DefaultBox();
    box.lower.insert(box.lower.end(), more.lower.begin(), more.lower.end());
    box.upper.insert(box.upper.end(), more.upper.begin(), more.upper.end());
    return box;
  }
  int WorkspaceSize() const override { return correction_->WorkspaceSize(); }
  void Prepare(std::span<const T> params, std::span<T> workspace) const override {
    correction_->Prepare(CorrectionOf(params), workspace);
  }
  int PreviewSteps() const override {
    return std::max(base_->PreviewSteps(), correction_->PreviewSteps());
  }
  bool ReadsErrorAhead() const override {
    return base_->ReadsErrorAhead() || correction_->ReadsErrorAhead();
  }

  WheelSpeeds<T> Compute(std::span<const T> params, std::span<const T> workspace,
                         const ControllerInput<T>& in) const override {
    const WheelSpeeds<T> a = base_->Compute(params.first(Base()), std::span<const T>(), in);
    const WheelSpeeds<T> b = correction_->Compute(CorrectionOf(params), workspace, in);
    return ApplyOutputStage(ControllerOutput::kWheelSpeeds, robot_, limit_, Twist<double>{},
                            T(a.right + b.right), T(a.left + b.left), nullptr);
  }

  const ControllerDerivatives* Derivatives() const override { return derivatives_.get(); }

  /// Lanes when the base offers a law for them and the correction a network without a law of
  /// its own: the kernel runs both and this sum's saturation.
  std::optional<LaneNetwork> Lanes() const override {
    std::optional<LaneNetwork> network = correction_->Lanes();
    const std::optional<LaneLaw> law = base_->LanesLaw();
    if (!network || network->law || !law || law->num_parameters != base_->NumParameters()) {
      return std::nullopt;
    }
    network->law = law;
    network->sum_limit_mps = limit_;
    return network;
  }

  const Controller<T>& base() const { return *base_; }
  const Controller<T>& correction() const { return *correction_; }
  double wheel_speed_limit_mps() const { return limit_; }

 private:
  std::size_t Base() const { return static_cast<std::size_t>(base_->NumParameters()); }
  std::span<const T> CorrectionOf(std::span<const T> params) const {
    return params.subspan(Base(), static_cast<std::size_t>(correction_->NumParameters()));
  }

  const std::string name_;
  const std::shared_ptr<const Controller<T>> base_;
  const std::shared_ptr<const Controller<T>> correction_;
  const DiffDriveParams robot_;
  const double limit_;
  std::unique_ptr<const ResidualDerivatives> derivatives_;
};

}  // namespace kinetune::models

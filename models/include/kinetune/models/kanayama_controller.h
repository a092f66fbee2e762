#pragma once
// Kanayama's tracking law (Kanayama, Kimura, Miyazaki, Noguchi, "A stable tracking control
// method for an autonomous mobile robot", ICRA 1990), the classical baseline:
//   V = vr cos(ethm) + kx exm,   Omega = wr + vr (ky eym + kth sin(ethm)),
// with the robot-frame error em of eq. 22. Its three gains (kx, ky, kth) are its decision
// vector, so every solver can tune it exactly as it tunes the network's weights.

#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "kinetune/models/controller.h"
#include "kinetune/models/controller_derivatives.h"
#include "kinetune/models/diff_drive.h"

namespace kinetune::models {

#include "kinetune/models/kanayama_law-inl.h"  // IWYU pragma: export

/// The exact derivatives of Kanayama's law at one step (double): the tape holds cos and sin
/// of ethm, the reference speed and the robot-frame error it multiplies.
class KanayamaDerivatives final : public ControllerDerivatives {
 public:
  explicit KanayamaDerivatives(DiffDriveParams robot) : robot_(robot) {}

  int TapeSize() const override { return kFixed; }

  WheelSpeeds<double> Forward(std::span<const double> gains, const ControllerSignals& s,
                              double* t) const override {
    const double kx = gains[0];
    const double ky = gains[1];
    const double kth = gains[2];
    const double vr = s[static_cast<int>(ControllerSignal::kReferenceSpeed)];
    const double wr = s[static_cast<int>(ControllerSignal::kReferenceTurnRate)];
    t[kCos] = std::cos(s[2]);
    t[kSin] = std::sin(s[2]);
    t[kRefSpeed] = vr;
    t[kEmx] = s[0];
    t[kEmy] = s[1];
    // KanayamaController::Compute's operations.
    return KanayamaLawOf(kx, ky, kth, Pose<double>{s[0], s[1], s[2]}, t[kCos], t[kSin],
                         Twist<double>{vr, wr}, 0.5 * robot_.axle_length_m);
  }

  void Reverse(std::span<const double> gains, const double* t, const WheelSpeeds<double>& u_bar,
               std::span<double> g_bar, double* s_bar) const override {
    const double speed_bar = u_bar.right + u_bar.left;
    const double turn_bar = (u_bar.right - u_bar.left) * (0.5 * robot_.axle_length_m);
    const double vr = t[kRefSpeed];
    g_bar[0] += speed_bar * t[kEmx];
    g_bar[1] += turn_bar * vr * t[kEmy];
    g_bar[2] += turn_bar * vr * t[kSin];
    s_bar[0] += speed_bar * gains[0];
    s_bar[1] += turn_bar * vr * gains[1];
    s_bar[2] += -speed_bar * vr * t[kSin] + turn_bar * vr * gains[2] * t[kCos];
  }

  // dV = kx d exm - vr sin(ethm) d ethm (+ exm dkx),
  // dOmega = vr (ky d eym + kth cos(ethm) d ethm) (+ vr eym dky + vr sin dkth).
  void Tangent(std::span<const double> gains, const double* t, const double* const* s_rows,
               double* right_row, double* left_row) const override {
    const double vr = t[kRefSpeed];
    const double kx = gains[0];
    const double ky = gains[1];
    const double kth = gains[2];
    const double ks = t[kSin];
    const double kc = t[kCos];
    const double half_axle = 0.5 * robot_.axle_length_m;
    const double* dex = s_rows[0];
    const double* dey = s_rows[1];
    const double* deth = s_rows[2];
    for (int j = 0; j < static_cast<int>(gains.size()); ++j) {
      const double dv = kx * dex[j] - vr * ks * deth[j] + (j == 0 ? t[kEmx] : 0.0);
      const double dw = vr * (ky * dey[j] + kth * kc * deth[j]) + (j == 1 ? vr * t[kEmy] : 0.0) +
                        (j == 2 ? vr * ks : 0.0);
      right_row[j] = dv + half_axle * dw;
      left_row[j] = dv - half_axle * dw;
    }
  }

 private:
  enum TapeField : int { kCos, kSin, kRefSpeed, kEmx, kEmy, kFixed };
  const DiffDriveParams robot_;
};

template <typename T>
class KanayamaController final : public Controller<T> {
 public:
  static constexpr int kNumGains = 3;

  /// Gains are searched in [0, gain_bound]; Kanayama's law is stable for all positive gains.
  explicit KanayamaController(DiffDriveParams robot, double gain_bound = 10.0)
      : robot_(robot), gain_bound_(gain_bound), derivatives_(robot) {
    std::string error;
    if (!robot_.IsValid(&error)) throw std::invalid_argument(error);
    if (!(gain_bound_ > 0) || !std::isfinite(gain_bound_)) {
      throw std::invalid_argument("controller.gain_bound must be a finite number > 0");
    }
  }

  std::string_view Name() const override { return "kanayama"; }
  int NumParameters() const override { return kNumGains; }
  ParameterBox DefaultBox() const override {
    return {std::vector<double>(kNumGains, 0.0), std::vector<double>(kNumGains, gain_bound_)};
  }

  WheelSpeeds<T> Compute(std::span<const T> gains, std::span<const T> /*workspace*/,
                         const ControllerInput<T>& in) const override {
    using std::cos;
    using std::sin;
    const T& kx = gains[0];
    const T& ky = gains[1];
    const T& kth = gains[2];
    return KanayamaLawOf(kx, ky, kth, in.error, T(cos(in.error.theta)), T(sin(in.error.theta)),
                         in.reference_twist, 0.5 * robot_.axle_length_m);
  }

  std::optional<LaneLaw> LanesLaw() const override {
    if constexpr (std::is_same_v<T, double>) {
      return LaneLaw{LaneLaw::Kind::kKanayama, &robot_, kNumGains};
    }
    return std::nullopt;
  }

  const ControllerDerivatives* Derivatives() const override {
    if constexpr (std::is_same_v<T, double>) return &derivatives_;
    return nullptr;
  }

 private:
  const DiffDriveParams robot_;
  const double gain_bound_;
  const KanayamaDerivatives derivatives_;
};

}  // namespace kinetune::models

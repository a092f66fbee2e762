#pragma once
// The exact derivatives of the MLP controller's step (mlp_controller.h, eq. 23-26): every
// input, activation and output mode, with or without the wheel-speed saturation. The tape of a
// step holds the network's outputs, the saturation's masks, its inputs, hidden values and
// activation slopes. Forward repeats models::MlpForward's operations in its order (each node
// sums its products in input order and subtracts its bias; the output sums run over four
// lanes, padded nodes contributing 0), so a derivative pass reproduces the rollout's bits.

#include "kinetune/models/controller_derivatives.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/mlp_structure.h"

namespace kinetune::models {

class MlpDerivatives final : public ControllerDerivatives {
 public:
  MlpDerivatives(MlpStructure structure, DiffDriveParams robot);

  int TapeSize() const override;
  WheelSpeeds<double> Forward(std::span<const double> w, const ControllerSignals& s,
                              double* tape) const override;
  /// `recorded`: the raw outputs o0, o1, then the hidden values F(z_j), j < h.
  WheelSpeeds<double> Replay(std::span<const double> w, const ControllerSignals& s,
                             const double* recorded, double* tape) const override;
  void Reverse(std::span<const double> w, const double* tape, const WheelSpeeds<double>& u_bar,
               std::span<double> w_bar, double* s_bar) const override;
  void Tangent(std::span<const double> w, const double* tape, const double* const* s_rows,
               double* right_row, double* left_row) const override;

 private:
  // The tape's inputs x from the step's signals.
  void RecordInputs(const ControllerSignals& s, double* tape) const;
  // The slopes from the tape's hidden values, the outputs, then the output stage.
  WheelSpeeds<double> Finish(const ControllerSignals& s, double out0, double out1,
                             double* tape) const;

  MlpStructure structure_;
  DiffDriveParams robot_;
  int inputs_ = 0;         // m
  int hidden_ = 0;         // h
  int padded_hidden_ = 0;  // h rounded up to the kernel's 4 lanes
};

}  // namespace kinetune::models

#pragma once
// Structure of the paper's neural kinematic controller (eq. 23-26, paper-preset section 4) and
// the layout of its weights in the flat decision vector.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinetune/models/controller.h"

namespace kinetune::models {

/// One input of the network: one of the signals a controller can read.
using MlpInput = ControllerSignal;

enum class Activation {
  kBipolarSigmoid,  ///< "bipolar_sigmoid": 2 / (1 + exp(-d)) - 1 (eq. 24, sign typo fixed)
  kTanh,            ///< "tanh"
  kLogistic,        ///< "logistic": 1 / (1 + exp(-d))
};

using MlpOutput = ControllerOutput;

std::string ToString(MlpInput input);
std::string ToString(Activation activation);
std::string ToString(MlpOutput output);
/// Inverses of ToString; std::invalid_argument listing the valid names.
MlpInput MlpInputFromString(const std::string& name);
Activation ActivationFromString(const std::string& name);
MlpOutput MlpOutputFromString(const std::string& name);

/// The paper's eight inputs, in the paper's order.
std::vector<MlpInput> PaperMlpInputs();

/// Checks shared by the configurable controllers: 1..kMaxInputs inputs, none twice; a
/// wheel-speed limit that is finite and >= 0. Write the message to *error (if not null).
bool ControllerInputsAreValid(const std::vector<MlpInput>& inputs, std::string* error);
bool WheelSpeedLimitIsValid(double limit_mps, std::string* error);
/// Whether `inputs` read the reference ahead (v_ref_ahead, w_ref_ahead, or the error ahead).
bool ReadsPreview(const std::vector<MlpInput>& inputs);
/// Whether `inputs` read the error to the reference ahead (ex_ahead, ey_ahead, eth_ahead).
bool ReadsErrorAhead(const std::vector<MlpInput>& inputs);
/// How far a controller may look ahead, in samples.
inline constexpr int kMaxPreviewSteps = 100;
bool PreviewStepsIsValid(int preview_steps, std::string* error);
/// Per-input multiples of the search box of the weights that read the input, as if the input
/// were fed multiplied by them (an input normalisation that leaves the forward pass, and so every
/// rollout's bits, as they are): empty (all 1) or one finite number > 0 per input.
bool InputScalesAreValid(const std::vector<double>& scales, std::size_t num_inputs,
                         std::string* error);
inline double InputScale(const std::vector<double>& scales, int input) {
  return scales.empty() ? 1.0 : scales[static_cast<std::size_t>(input)];
}
/// The box [-bound, bound] on `num_parameters` entries whose first rows x inputs entries (a
/// row-major matrix, column i reading input i: the MLP's V, the linear law's K) are scaled by
/// InputScale(scales, i).
ParameterBox InputScaledBox(int num_parameters, double bound, int rows, int inputs,
                            const std::vector<double>& scales);

struct MlpStructure {
  static constexpr int kMaxInputs = kNumControllerSignals;
  static constexpr int kMaxHidden = 256;

  std::vector<MlpInput> inputs = PaperMlpInputs();
  int hidden_size = 17;  ///< paper: 2m + 1
  Activation activation = Activation::kBipolarSigmoid;
  MlpOutput output = MlpOutput::kWheelSpeeds;
  /// Symmetric wheel-speed saturation |VR|, |VL| <= limit (m/s); 0 means none (the preset).
  double wheel_speed_limit_mps = 0.0;
  /// Samples beyond the chased one that the *_ahead inputs read (ignored without them).
  int preview_steps = 2;
  /// Default search box of every weight, [-weight_bound, weight_bound]; the weights of V that
  /// read input i, [-weight_bound, weight_bound] * InputScale(input_scales, i).
  double weight_bound = 1.0;
  std::vector<double> input_scales;

  int NumInputs() const { return static_cast<int>(inputs.size()); }
  /// hidden * inputs + hidden + 2 * hidden + 2 (189 for the preset).
  int NumParameters() const;
  bool IsValid(std::string* error) const;
};

/// The weights of eq. 23-26 as matrices. The flat layout (paper-preset section 4) is
/// V row-major (hidden x inputs), then B1 (hidden), then W row-major (2 x hidden), then B2 (2).
struct MlpWeights {
  Eigen::MatrixXd input_weights;   ///< V
  Eigen::VectorXd hidden_bias;     ///< B1
  Eigen::MatrixXd output_weights;  ///< W
  Eigen::Vector2d output_bias;     ///< B2
};

/// Flat decision vector -> matrices; std::invalid_argument when the size does not fit.
MlpWeights UnpackMlpWeights(const MlpStructure& structure, std::span<const double> flat);
/// Matrices -> flat decision vector in the preset's layout.
std::vector<double> PackMlpWeights(const MlpWeights& weights);

}  // namespace kinetune::models

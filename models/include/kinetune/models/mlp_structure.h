#pragma once
// Structure of the paper's neural kinematic controller (eq. 23-26, paper-preset section 4) and
// the layout of its weights in the flat decision vector.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace kinetune::models {

/// One input of the network, by what it measures. The values index the inputs a controller
/// can see, in this order.
enum class MlpInput {
  kErrorX = 0,          ///< "ex": exm[k]
  kErrorY,              ///< "ey": eym[k]
  kErrorTheta,          ///< "eth": ethm[k]
  kPreviousErrorX,      ///< "ex_prev": exm[k-1]
  kPreviousErrorY,      ///< "ey_prev": eym[k-1]
  kPreviousErrorTheta,  ///< "eth_prev": ethm[k-1]
  kPreviousWheelRight,  ///< "vr_prev": VR[k-1]
  kPreviousWheelLeft,   ///< "vl_prev": VL[k-1]
  kReferenceSpeed,      ///< "v_ref": feedforward linear speed of the reference
  kReferenceTurnRate,   ///< "w_ref": feedforward angular speed of the reference
};

enum class Activation {
  kBipolarSigmoid,  ///< "bipolar_sigmoid": 2 / (1 + exp(-d)) - 1 (eq. 24, sign typo fixed)
  kTanh,            ///< "tanh"
  kLogistic,        ///< "logistic": 1 / (1 + exp(-d))
};

enum class MlpOutput {
  kWheelSpeeds,  ///< "wheel_speeds": the two outputs are (VR, VL) (eq. 25-26)
  kTwist,        ///< "twist": the outputs are (V, Omega), turned into wheel speeds by the robot
};

std::string ToString(MlpInput input);
std::string ToString(Activation activation);
std::string ToString(MlpOutput output);
/// Inverses of ToString; std::invalid_argument listing the valid names.
MlpInput MlpInputFromString(const std::string& name);
Activation ActivationFromString(const std::string& name);
MlpOutput MlpOutputFromString(const std::string& name);

/// The paper's eight inputs, in the paper's order.
std::vector<MlpInput> PaperMlpInputs();

struct MlpStructure {
  static constexpr int kMaxInputs = 10;
  static constexpr int kMaxHidden = 256;

  std::vector<MlpInput> inputs = PaperMlpInputs();
  int hidden_size = 17;  ///< paper: 2m + 1
  Activation activation = Activation::kBipolarSigmoid;
  MlpOutput output = MlpOutput::kWheelSpeeds;
  /// Symmetric wheel-speed saturation |VR|, |VL| <= limit (m/s); 0 means none (the preset).
  double wheel_speed_limit_mps = 0.0;
  /// Default search box of every weight, [-weight_bound, weight_bound].
  double weight_bound = 1.0;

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

#include "kinetune/models/mlp_structure.h"

#include <stdexcept>

#include "checks.h"

namespace kinetune::models {

namespace {

constexpr MlpInput kAllInputs[] = {
    MlpInput::kErrorX,          MlpInput::kErrorY,          MlpInput::kErrorTheta,
    MlpInput::kPreviousErrorX,  MlpInput::kPreviousErrorY,  MlpInput::kPreviousErrorTheta,
    MlpInput::kPreviousWheelRight, MlpInput::kPreviousWheelLeft, MlpInput::kErrorAheadX,
    MlpInput::kErrorAheadY,     MlpInput::kErrorAheadTheta,   MlpInput::kReferenceSpeed,
    MlpInput::kReferenceTurnRate, MlpInput::kReferenceSpeedAhead,
    MlpInput::kReferenceTurnRateAhead};
constexpr Activation kAllActivations[] = {Activation::kBipolarSigmoid, Activation::kTanh,
                                          Activation::kLogistic};
constexpr MlpOutput kAllOutputs[] = {MlpOutput::kWheelSpeeds, MlpOutput::kTwist,
                                     MlpOutput::kFeedforwardTwist};

bool IsErrorAhead(MlpInput input) {
  return input == MlpInput::kErrorAheadX || input == MlpInput::kErrorAheadY ||
         input == MlpInput::kErrorAheadTheta;
}

template <typename Enum, std::size_t N>
Enum FromString(const std::string& field, const std::string& name, const Enum (&all)[N]) {
  std::string valid;
  for (Enum e : all) {
    if (ToString(e) == name) return e;
    valid += (valid.empty() ? "" : ", ") + ToString(e);
  }
  throw std::invalid_argument(field + " = \"" + name + "\"; must be one of: " + valid);
}

}  // namespace

std::string ToString(MlpInput input) {
  switch (input) {
    case MlpInput::kErrorX: return "ex";
    case MlpInput::kErrorY: return "ey";
    case MlpInput::kErrorTheta: return "eth";
    case MlpInput::kPreviousErrorX: return "ex_prev";
    case MlpInput::kPreviousErrorY: return "ey_prev";
    case MlpInput::kPreviousErrorTheta: return "eth_prev";
    case MlpInput::kPreviousWheelRight: return "vr_prev";
    case MlpInput::kPreviousWheelLeft: return "vl_prev";
    case MlpInput::kErrorAheadX: return "ex_ahead";
    case MlpInput::kErrorAheadY: return "ey_ahead";
    case MlpInput::kErrorAheadTheta: return "eth_ahead";
    case MlpInput::kReferenceSpeed: return "v_ref";
    case MlpInput::kReferenceTurnRate: return "w_ref";
    case MlpInput::kReferenceSpeedAhead: return "v_ref_ahead";
    case MlpInput::kReferenceTurnRateAhead: return "w_ref_ahead";
  }
  return "unknown";
}

std::string ToString(Activation activation) {
  switch (activation) {
    case Activation::kBipolarSigmoid: return "bipolar_sigmoid";
    case Activation::kTanh: return "tanh";
    case Activation::kLogistic: return "logistic";
  }
  return "unknown";
}

std::string ToString(MlpOutput output) {
  switch (output) {
    case MlpOutput::kWheelSpeeds: return "wheel_speeds";
    case MlpOutput::kTwist: return "twist";
    case MlpOutput::kFeedforwardTwist: return "feedforward_twist";
  }
  return "unknown";
}

MlpInput MlpInputFromString(const std::string& name) {
  return FromString("controller.inputs[]", name, kAllInputs);
}
Activation ActivationFromString(const std::string& name) {
  return FromString("controller.activation", name, kAllActivations);
}
MlpOutput MlpOutputFromString(const std::string& name) {
  return FromString("controller.output", name, kAllOutputs);
}

std::vector<MlpInput> PaperMlpInputs() {
  return {MlpInput::kErrorX,          MlpInput::kErrorY,         MlpInput::kErrorTheta,
          MlpInput::kPreviousErrorX,  MlpInput::kPreviousErrorY, MlpInput::kPreviousErrorTheta,
          MlpInput::kPreviousWheelRight, MlpInput::kPreviousWheelLeft};
}

int MlpStructure::NumParameters() const {
  return hidden_size * NumInputs() + hidden_size + 2 * hidden_size + 2;
}

bool ControllerInputsAreValid(const std::vector<MlpInput>& inputs, std::string* error) {
  const int count = static_cast<int>(inputs.size());
  if (inputs.empty() || count > MlpStructure::kMaxInputs) {
    return internal::Reject(error, "controller.inputs (count)", count,
                            "between 1 and " + std::to_string(MlpStructure::kMaxInputs));
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (inputs[i] == inputs[j]) {
        if (error != nullptr) {
          *error = "controller.inputs lists \"" + ToString(inputs[i]) +
                   "\" twice; each input may appear once";
        }
        return false;
      }
    }
  }
  return true;
}

bool ReadsPreview(const std::vector<MlpInput>& inputs) {
  for (MlpInput input : inputs) {
    if (input == MlpInput::kReferenceSpeedAhead || input == MlpInput::kReferenceTurnRateAhead ||
        IsErrorAhead(input)) {
      return true;
    }
  }
  return false;
}

bool ReadsErrorAhead(const std::vector<MlpInput>& inputs) {
  for (MlpInput input : inputs) {
    if (IsErrorAhead(input)) return true;
  }
  return false;
}

bool PreviewStepsIsValid(int preview_steps, std::string* error) {
  if (preview_steps < 1 || preview_steps > kMaxPreviewSteps) {
    return internal::Reject(error, "controller.preview_steps", preview_steps,
                            "an integer between 1 and " + std::to_string(kMaxPreviewSteps));
  }
  return true;
}

bool InputScalesAreValid(const std::vector<double>& scales, std::size_t num_inputs,
                         std::string* error) {
  if (!scales.empty() && scales.size() != num_inputs) {
    return internal::Reject(error, "controller.input_scales (count)",
                            static_cast<int>(scales.size()),
                            "one per input (" + std::to_string(num_inputs) + ")");
  }
  for (double s : scales) {
    if (!(s > 0) || !std::isfinite(s)) {
      return internal::Reject(error, "controller.input_scales[]", s, "a finite number > 0");
    }
  }
  return true;
}

ParameterBox InputScaledBox(int num_parameters, double bound, int rows, int inputs,
                            const std::vector<double>& scales) {
  const auto n = static_cast<std::size_t>(num_parameters);
  ParameterBox box{std::vector<double>(n, -bound), std::vector<double>(n, bound)};
  for (int row = 0; row < rows; ++row) {
    for (int i = 0; i < inputs; ++i) {
      box.lower[row * inputs + i] *= InputScale(scales, i);
      box.upper[row * inputs + i] *= InputScale(scales, i);
    }
  }
  return box;
}

bool WheelSpeedLimitIsValid(double limit_mps, std::string* error) {
  if (!(limit_mps >= 0) || !std::isfinite(limit_mps)) {
    return internal::Reject(error, "controller.wheel_speed_limit_mps", limit_mps,
                            "a finite number >= 0 (0: no saturation)");
  }
  return true;
}

bool MlpStructure::IsValid(std::string* error) const {
  if (!ControllerInputsAreValid(inputs, error)) return false;
  if (hidden_size < 1 || hidden_size > kMaxHidden) {
    return internal::Reject(error, "controller.hidden_size", hidden_size,
                            "an integer between 1 and " + std::to_string(kMaxHidden));
  }
  if (!WheelSpeedLimitIsValid(wheel_speed_limit_mps, error)) return false;
  if (!PreviewStepsIsValid(preview_steps, error)) return false;
  if (!InputScalesAreValid(input_scales, inputs.size(), error)) return false;
  return internal::CheckPositive(error, "controller.weight_bound", weight_bound);
}

MlpWeights UnpackMlpWeights(const MlpStructure& structure, std::span<const double> flat) {
  if (static_cast<int>(flat.size()) != structure.NumParameters()) {
    throw std::invalid_argument("weights: " + std::to_string(flat.size()) +
                                " numbers; the controller needs " +
                                std::to_string(structure.NumParameters()));
  }
  const int m = structure.NumInputs();
  const int h = structure.hidden_size;
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  MlpWeights w;
  const double* p = flat.data();
  w.input_weights = Eigen::Map<const RowMajor>(p, h, m);
  p += h * m;
  w.hidden_bias = Eigen::Map<const Eigen::VectorXd>(p, h);
  p += h;
  w.output_weights = Eigen::Map<const RowMajor>(p, 2, h);
  p += 2 * h;
  w.output_bias = Eigen::Map<const Eigen::Vector2d>(p);
  return w;
}

std::vector<double> PackMlpWeights(const MlpWeights& w) {
  const auto h = w.input_weights.rows();
  const auto m = w.input_weights.cols();
  if (w.hidden_bias.size() != h || w.output_weights.rows() != 2 || w.output_weights.cols() != h) {
    throw std::invalid_argument("MlpWeights: matrix sizes do not fit one network");
  }
  std::vector<double> flat;
  flat.reserve(h * m + 3 * h + 2);
  for (Eigen::Index j = 0; j < h; ++j)
    for (Eigen::Index i = 0; i < m; ++i) flat.push_back(w.input_weights(j, i));
  for (Eigen::Index j = 0; j < h; ++j) flat.push_back(w.hidden_bias(j));
  for (Eigen::Index o = 0; o < 2; ++o)
    for (Eigen::Index j = 0; j < h; ++j) flat.push_back(w.output_weights(o, j));
  flat.push_back(w.output_bias(0));
  flat.push_back(w.output_bias(1));
  return flat;
}

}  // namespace kinetune::models

#pragma once
// The paper's multilayer perceptron (eq. 23-26) as a case's controller: "type": "mlp", with
// its inputs, output mode, wheel-speed limit, preview, input scales, hidden size, activation
// and weight bound.

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "kinetune/models/diff_drive.h"
#include "kinetune/models/mlp_controller.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

struct MlpKind : models::MlpStructure {
  static constexpr std::string_view kName = "mlp";

  /// The kind's fields of a "controller" object (all but "type" and "receding_horizon"),
  /// over the values already held. Throws ConfigError naming the field.
  void Read(JsonReader& in, const std::string& source);
  /// The same fields, in the form Read reads.
  void Write(nlohmann::json& out) const;

  template <typename T>
  std::shared_ptr<const models::Controller<T>> Make(const models::DiffDriveParams& robot) const {
    return std::make_shared<models::MlpController<T>>(*this, robot);
  }
  /// The saturation of its outputs (m/s); 0: none.
  double WheelSpeedLimit() const { return wheel_speed_limit_mps; }
  /// Samples beyond the chased one it reads; 0 when it reads no preview.
  int PreviewSteps() const { return models::ReadsPreview(inputs) ? preview_steps : 0; }
};

}  // namespace kinetune::toolbox

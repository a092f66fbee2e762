#pragma once
// A linear state-feedback law over the configurable inputs as a case's controller:
// "type": "linear", with its inputs, output mode, wheel-speed limit, preview, input scales and
// gain bound.

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "kinetune/models/diff_drive.h"
#include "kinetune/models/linear_controller.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

struct LinearKind : models::LinearStructure {
  static constexpr std::string_view kName = "linear";

  /// As MlpKind::Read and Write.
  void Read(JsonReader& in, const std::string& source);
  void Write(nlohmann::json& out) const;

  template <typename T>
  std::shared_ptr<const models::Controller<T>> Make(const models::DiffDriveParams& robot) const {
    return std::make_shared<models::LinearController<T>>(*this, robot);
  }
  double WheelSpeedLimit() const { return wheel_speed_limit_mps; }
  int PreviewSteps() const { return models::ReadsPreview(inputs) ? preview_steps : 0; }
};

}  // namespace kinetune::toolbox

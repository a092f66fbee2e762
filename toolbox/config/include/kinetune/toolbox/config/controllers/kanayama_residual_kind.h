#pragma once
// Kanayama's law with a network's correction added to its wheel speeds, as a case's
// controller (models/residual_controller.h):
//   "type": "kanayama_residual", "gain_bound": the law's gains' box [0, gain_bound],
//   "wheel_speed_limit_mps": the saturation of the sum (0: none),
//   "network": the correcting MLP's fields (as "type": "mlp" has them; its output is
//              "twist" (the default) or "wheel_speeds", and it saturates nothing itself).
// The decision vector is the law's three gains, then the network's weights.

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "kinetune/models/diff_drive.h"
#include "kinetune/models/residual_controller.h"
#include "kinetune/toolbox/config/controllers/kanayama_kind.h"
#include "kinetune/toolbox/config/controllers/mlp_kind.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

struct KanayamaResidualKind {
  static constexpr std::string_view kName = "kanayama_residual";

  KanayamaKind law;
  MlpKind network = DefaultNetwork();
  double wheel_speed_limit_mps = 0.0;

  /// The paper's inputs and hidden size, correcting the law's twist.
  static MlpKind DefaultNetwork() {
    MlpKind n;
    n.output = models::ControllerOutput::kTwist;
    return n;
  }

  /// As MlpKind::Read and Write.
  void Read(JsonReader& in, const std::string& source);
  void Write(nlohmann::json& out) const;

  template <typename T>
  std::shared_ptr<const models::Controller<T>> Make(const models::DiffDriveParams& robot) const {
    return std::make_shared<models::ResidualController<T>>(
        std::string(kName), law.Make<T>(robot), network.Make<T>(robot), robot,
        wheel_speed_limit_mps);
  }
  double WheelSpeedLimit() const { return wheel_speed_limit_mps; }
  int PreviewSteps() const { return network.PreviewSteps(); }
};

}  // namespace kinetune::toolbox

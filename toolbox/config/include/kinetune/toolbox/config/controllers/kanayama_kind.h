#pragma once
// Kanayama's tracking law, the classical baseline, as a case's controller: "type": "kanayama",
// with the bound of its three gains' search box.

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "kinetune/models/diff_drive.h"
#include "kinetune/models/kanayama_controller.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

struct KanayamaKind {
  static constexpr std::string_view kName = "kanayama";
  double gain_bound = 10.0;  ///< gains searched in [0, gain_bound]

  /// As MlpKind::Read and Write.
  void Read(JsonReader& in, const std::string& source);
  void Write(nlohmann::json& out) const;

  template <typename T>
  std::shared_ptr<const models::Controller<T>> Make(const models::DiffDriveParams& robot) const {
    return std::make_shared<models::KanayamaController<T>>(robot, gain_bound);
  }
  double WheelSpeedLimit() const { return 0.0; }  // the law saturates nothing
  int PreviewSteps() const { return 0; }
};

}  // namespace kinetune::toolbox

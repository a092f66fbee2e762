#include "kinetune/toolbox/config/controllers/kanayama_residual_kind.h"

#include <cmath>

namespace kinetune::toolbox {

void KanayamaResidualKind::Read(JsonReader& in, const std::string& source) {
  law.Read(in, source);
  wheel_speed_limit_mps = in.Number("wheel_speed_limit_mps", wheel_speed_limit_mps);
  if (!(wheel_speed_limit_mps >= 0) || !std::isfinite(wheel_speed_limit_mps)) {
    in.Fail("wheel_speed_limit_mps", "a finite number >= 0 (0: no saturation)");
  }
  if (in.Has("network")) {
    JsonReader net = in.Object("network");
    network.Read(net, source);
    if (network.wheel_speed_limit_mps != 0.0) {
      net.Fail("wheel_speed_limit_mps",
               "0: the sum of law and network is saturated by the controller's own "
               "wheel_speed_limit_mps");
    }
    if (network.output == models::ControllerOutput::kFeedforwardTwist) {
      net.Fail("output", "\"twist\" or \"wheel_speeds\" (Kanayama's law already drives the "
                         "reference's twist)");
    }
    net.RejectUnknownKeys();
  }
}

void KanayamaResidualKind::Write(nlohmann::json& out) const {
  law.Write(out);
  out["wheel_speed_limit_mps"] = wheel_speed_limit_mps;
  nlohmann::json net = nlohmann::json::object();
  network.Write(net);
  out["network"] = net;
}

}  // namespace kinetune::toolbox

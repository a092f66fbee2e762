#include "kinetune/toolbox/config/controllers/kanayama_kind.h"

#include <cmath>

namespace kinetune::toolbox {

void KanayamaKind::Read(JsonReader& in, const std::string& /*source*/) {
  gain_bound = in.Number("gain_bound", gain_bound);
  if (!(gain_bound > 0) || !std::isfinite(gain_bound)) in.Fail("gain_bound", "a finite number > 0");
}

void KanayamaKind::Write(nlohmann::json& out) const { out["gain_bound"] = gain_bound; }

}  // namespace kinetune::toolbox

#include "kinetune/toolbox/config/controllers/linear_kind.h"

#include "configurable_signals.h"

namespace kinetune::toolbox {

void LinearKind::Read(JsonReader& in, const std::string& source) {
  controllers_internal::ReadSignalsAndOutput(in, *this, source);
  gain_bound = in.Number("gain_bound", gain_bound);
  controllers_internal::Validate(static_cast<const models::LinearStructure&>(*this), source);
}

void LinearKind::Write(nlohmann::json& out) const {
  controllers_internal::WriteSignalsAndOutput(*this, out);
  out["gain_bound"] = gain_bound;
}

}  // namespace kinetune::toolbox

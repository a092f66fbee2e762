#include "kinetune/toolbox/config/controllers/mlp_kind.h"

#include "configurable_signals.h"

namespace kinetune::toolbox {

void MlpKind::Read(JsonReader& in, const std::string& source) {
  controllers_internal::ReadSignalsAndOutput(in, *this, source);
  hidden_size = in.Integer("hidden_size", hidden_size);
  try {
    activation =
        models::ActivationFromString(in.String("activation", models::ToString(activation)));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(source + ": " + e.what());
  }
  weight_bound = in.Number("weight_bound", weight_bound);
  controllers_internal::Validate(static_cast<const models::MlpStructure&>(*this), source);
}

void MlpKind::Write(nlohmann::json& out) const {
  controllers_internal::WriteSignalsAndOutput(*this, out);
  out.update({{"hidden_size", hidden_size}, {"activation", models::ToString(activation)},
              {"weight_bound", weight_bound}});
}

}  // namespace kinetune::toolbox

#pragma once
// The fields the configurable controllers (the MLP, the linear law) share: inputs, output
// mode, wheel-speed limit, preview and input scales; read and written alike for both.

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/models/mlp_structure.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox::controllers_internal {

template <typename Structure>
void ReadSignalsAndOutput(JsonReader& in, Structure& s, const std::string& source) {
  try {
    if (in.Has("inputs")) {
      s.inputs.clear();
      for (const auto& name : in.StringList("inputs")) {
        s.inputs.push_back(models::MlpInputFromString(name));
      }
    }
    s.output = models::MlpOutputFromString(in.String("output", models::ToString(s.output)));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(source + ": " + e.what());
  }
  s.wheel_speed_limit_mps = in.Number("wheel_speed_limit_mps", s.wheel_speed_limit_mps);
  s.preview_steps = in.Integer("preview_steps", s.preview_steps);
  if (in.Has("input_scales")) {
    // {"v_ref": 10, ...}: the configured inputs' names, 1 for those not given.
    JsonReader scales = in.Object("input_scales");
    s.input_scales.clear();
    for (const auto input : s.inputs) {
      s.input_scales.push_back(scales.Number(models::ToString(input), 1.0));
    }
    scales.RejectUnknownKeys();
  }
}

template <typename Structure>
void WriteSignalsAndOutput(const Structure& s, nlohmann::json& out) {
  std::vector<std::string> inputs;
  for (auto input : s.inputs) inputs.push_back(models::ToString(input));
  out.update({{"inputs", inputs}, {"output", models::ToString(s.output)},
              {"wheel_speed_limit_mps", s.wheel_speed_limit_mps}});
  if (models::ReadsPreview(s.inputs)) out["preview_steps"] = s.preview_steps;
  nlohmann::json scales = nlohmann::json::object();
  for (std::size_t i = 0; i < s.input_scales.size(); ++i) {
    if (s.input_scales[i] != 1.0) scales[models::ToString(s.inputs[i])] = s.input_scales[i];
  }
  if (!scales.empty()) out["input_scales"] = scales;
}

// Runs a models-level validator and reports its message against the source.
template <typename Params>
void Validate(const Params& params, const std::string& source) {
  std::string error;
  if (!params.IsValid(&error)) throw ConfigError(source + ": " + error);
}

}  // namespace kinetune::toolbox::controllers_internal

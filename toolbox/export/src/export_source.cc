#include "kinetune/toolbox/export/export_source.h"

#include <cmath>

#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/design/controller_record.h"
#include "kinetune/toolbox/export/code_dialect.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/weights_io.h"

namespace kinetune::toolbox {

namespace {

// What an exported controller depends on in a case: all its cases must agree on it.
nlohmann::json ExportedPart(const CaseConfig& config) {
  const nlohmann::json j = config.ToJson();
  return {{"robot", j["robot"]},
          {"dt_s", j["dt_s"]},
          {"controller", j["controller"]},
          {"reference_lead", config.timing.reference_lead}};
}

// A recorded field as text; "not recorded" when absent.
std::string Field(const nlohmann::json& record, const nlohmann::json::json_pointer& at) {
  if (!record.is_object() || !record.contains(at) || record[at].is_null()) return "not recorded";
  const nlohmann::json& v = record[at];
  return v.is_string() ? v.get<std::string>() : v.dump();
}

}  // namespace

ExportSource LoadExportSource(const std::string& file, const std::string& case_name) {
  ExportSource source;
  source.file = file;
  std::vector<WeightedCase> cases;
  if (!case_name.empty()) {
    cases.push_back({LoadCaseConfig(case_name), 1.0});
  } else {
    ControllerRecord record = ReadControllerRecord(file);
    cases = std::move(record.cases);
    source.record = std::move(record.json);
  }
  for (std::size_t i = 1; i < cases.size(); ++i) {
    if (ExportedPart(cases[i].config) != ExportedPart(cases[0].config)) {
      throw ConfigError(file + ": cases[" + std::to_string(i) + "] ('" + cases[i].config.name +
                        "') differs from cases[0] ('" + cases[0].config.name +
                        "') in robot, dt_s, reference_lead or controller; an exported "
                        "controller runs one of them");
    }
  }
  for (const WeightedCase& c : cases) source.cases.push_back(c.config.name);
  source.config = cases.front().config;
  source.parameters = LoadWeightsFile(file);
  const int needed = MakeController<double>(source.config)->NumParameters();
  if (static_cast<int>(source.parameters.size()) != needed) {
    throw ConfigError(file + ": holds " + std::to_string(source.parameters.size()) +
                      " numbers; the " + std::string(source.config.controller.type()) +
                      " controller of case '" + source.config.name + "' needs " +
                      std::to_string(needed));
  }
  for (std::size_t k = 0; k < source.parameters.size(); ++k) {
    if (!std::isfinite(source.parameters[k])) {
      throw ConfigError(file + ": weights[" + std::to_string(k) +
                        "] = " + std::to_string(source.parameters[k]) +
                        "; an exported controller needs finite numbers");
    }
  }
  return source;
}

std::vector<std::string> ExportSource::Provenance() const {
  using Ptr = nlohmann::json::json_pointer;
  std::string case_list;
  for (const std::string& c : cases) case_list += (case_list.empty() ? "" : ", ") + c;
  const CaseConfig& c = config;
  std::vector<std::string> lines = {
      "file:     " + file, "case:     " + case_list,
      "          " + c.trajectory.type + " path, integrator " + c.integrator + ", dt " +
          ShortestDecimal(c.timing.dt_s) + " s, " + std::to_string(c.timing.horizon) +
          " steps, reference lead " + std::to_string(c.timing.reference_lead)};
  if (record.is_null()) {
    lines.push_back("design:   not recorded (the case was given with --case)");
    return lines;
  }
  lines.push_back("design:   " + Field(record, Ptr("/design")) + ", with kinetune " +
                  Field(record, Ptr("/kinetune_version")));
  lines.push_back("solver:   " + Field(record, Ptr("/solver/name")) + ", seed " +
                  Field(record, Ptr("/seed")) + ", " + Field(record, Ptr("/evaluations")) +
                  " evaluations (" + Field(record, Ptr("/termination")) + ")");
  lines.push_back("J:        " + Field(record, Ptr("/J")) + " (eq. 38; open-loop bound " +
                  Field(record, Ptr("/open_loop_bound")) + ")");
  return lines;
}

}  // namespace kinetune::toolbox

#include "kinetune/toolbox/design/controller_record.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

ControllerRecord ReadControllerRecord(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError("weights file '" + file + "' cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const auto first = s.find_first_not_of(" \t\r\n");
  ControllerRecord record;
  nlohmann::json& json = record.json;
  if (first != std::string::npos && s[first] == '{') {
    try {
      json = nlohmann::json::parse(s);
    } catch (const nlohmann::json::exception& e) {  // also out_of_range: "1e400"
      throw ConfigError(file + ": not valid JSON: " + e.what());
    }
  }
  const auto dir = std::filesystem::path(file).parent_path();
  const std::string base = dir.empty() ? "." : dir.string();
  std::vector<WeightedCase>& cases = record.cases;
  if (json.is_object() && json.contains("case")) {
    cases.push_back({ParseCaseConfig(json["case"], file + " (case)", base), 1.0});
  } else if (json.is_object() && json.contains("cases") && json["cases"].is_array()) {
    for (std::size_t i = 0; i < json["cases"].size(); ++i) {
      const auto& c = json["cases"][i];
      const std::string where = file + " (cases[" + std::to_string(i) + "])";
      if (!c.is_object() || !c.contains("config") || !c.contains("weight") ||
          !c["weight"].is_number()) {
        throw ConfigError(where + ": must be an object with \"config\" and \"weight\"");
      }
      cases.push_back({ParseCaseConfig(c["config"], where, base), c["weight"].get<double>()});
    }
  } else {
    throw ConfigError("--case is required: '" + file +
                      "' is not a controller JSON recording its case (\"case\" or \"cases\")");
  }
  return record;
}

std::vector<CaseConfig> SuiteCasesForController(const SuiteConfig& suite,
                                                const std::string& suite_file,
                                                const ControllerRecord& record,
                                                const std::string& controller_file) {
  std::vector<CaseConfig> cases = GenerateSuite(suite);
  const nlohmann::json structure = record.cases.front().config.ToJson()["controller"];
  for (const CaseConfig& c : cases) {
    const nlohmann::json own = c.ToJson()["controller"];
    if (own != structure) {
      throw ConfigError("--suite " + suite_file + ": case '" + c.name + "' has controller " +
                        own.dump() + "; " + controller_file + " was designed as " +
                        structure.dump() + " (give the suite the controller's structure)");
    }
  }
  return cases;
}

}  // namespace kinetune::toolbox

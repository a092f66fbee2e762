#include "kinetune/toolbox/config/design_config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include "kinetune/models/integrator_registry.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/config/general_design.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

namespace {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const auto& n : names) joined += (joined.empty() ? "" : ", ") + n;
  return joined;
}

std::string Dotted(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// JsonReader tracks the keys it read; the fields read here as raw JSON ("case", "options")
// are outside it, so unknown keys are checked against an explicit list instead.
void RejectKeysExcept(const nlohmann::json& object, const std::vector<std::string>& allowed,
                      const std::string& source, const std::string& path) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    throw ConfigError(source + ": " + Dotted(path, key) +
                      " is not a known field; allowed here: " + JoinNames(allowed));
  }
}

[[noreturn]] void FailField(const std::string& source, const std::string& field,
                            const nlohmann::json* value, const std::string& rule) {
  throw ConfigError(source + ": " + field + " = " + (value ? value->dump() : "(missing)") +
                    "; must be " + rule);
}

// A JSON number that is a whole number in [lo, 2^53] (larger integers do not survive JSON).
std::int64_t ReadWholeNumber(const nlohmann::json& object, const std::string& key,
                             double lo, const std::string& source, const std::string& rule) {
  const nlohmann::json& v = object.at(key);
  if (!v.is_number()) FailField(source, key, &v, rule);
  const double d = v.get<double>();
  if (!std::isfinite(d) || std::floor(d) != d || d < lo || d > 0x1p53) {
    FailField(source, key, &v, rule);
  }
  return static_cast<std::int64_t>(d);
}

solvers::OptionMap ReadSolverOptions(const nlohmann::json& options, const std::string& source) {
  if (!options.is_object()) FailField(source, "solver.options", &options, "an object {...}");
  solvers::OptionMap map;
  for (const auto& [key, value] : options.items()) {
    const std::string field = "solver.options." + key;
    if (key == "seed") {
      throw ConfigError(source + ": " + field +
                        " is not allowed here; set the seed with the design's \"seed\" field");
    }
    if (key == "max_evaluations") {
      throw ConfigError(source + ": " + field +
                        " is not allowed here; set the budget with the design's \"budget\" "
                        "field");
    }
    if (value.is_boolean()) {
      map[key] = value.get<bool>();
    } else if (value.is_number()) {
      map[key] = value.get<double>();
    } else if (value.is_string()) {
      map[key] = value.get<std::string>();
    } else {
      FailField(source, field, &value, "true, false, a number or a string");
    }
  }
  return map;
}

DesignConfig CfaAbcDesign(const std::string& case_name, const std::string& preset) {
  DesignConfig d;
  d.name = case_name + "-cfa-abc" + (preset == "paper" ? "" : "-" + preset);
  d.cases = {WeightedCase{PresetCase(case_name), 1.0}};
  d.solver = "cfa_abc";
  d.solver_options = {{"preset", preset}};
  return d;
}

nlohmann::json OptionToJson(const solvers::OptionValue& value) {
  return std::visit([](const auto& v) { return nlohmann::json(v); }, value);
}

}  // namespace

solvers::OptionMap DesignConfig::SolverOptionMap() const {
  solvers::OptionMap map = solver_options;
  if (seed) map["seed"] = static_cast<double>(*seed);
  if (max_evaluations) map["max_evaluations"] = static_cast<double>(*max_evaluations);
  return map;
}

nlohmann::json DesignConfig::ToJson() const {
  nlohmann::json j;
  j["name"] = name;
  if (suite) {
    j["suite"] = suite->ToJson();
  } else if (cases.size() == 1 && cases.front().weight == 1.0) {
    j["case"] = cases.front().config.ToJson();
  } else {
    j["cases"] = nlohmann::json::array();
    for (const auto& c : cases) {
      j["cases"].push_back({{"case", c.config.ToJson()}, {"weight", c.weight}});
    }
  }
  if (validation_suite) j["validation_suite"] = validation_suite->ToJson();
  nlohmann::json options = nlohmann::json::object();
  for (const auto& [key, value] : solver_options) options[key] = OptionToJson(value);
  j["solver"] = {{"name", solver}, {"options", options}};
  if (seed) j["seed"] = *seed;
  if (max_evaluations) j["budget"] = *max_evaluations;
  if (!integrator.empty()) j["integrator"] = integrator;
  if (!output.empty()) j["output"] = output;
  if (!open_loop_bound) j["open_loop_bound"] = false;
  return j;
}

std::vector<std::string> DesignPresetNames() {
  return {"paper-circle-cfa-abc", "paper-circle-cfa-abc-kinetune", "paper-lemniscate-cfa-abc",
          "paper-lemniscate-cfa-abc-kinetune", "general", "general-2hz"};
}

DesignConfig PresetDesign(const std::string& name) {
  if (name == "general") return GeneralDesign();
  if (name == "general-2hz") return GeneralTwoHertzDesign();
  for (const std::string case_name : {"paper-circle", "paper-lemniscate"}) {
    for (const std::string preset : {"paper", "kinetune"}) {
      DesignConfig d = CfaAbcDesign(case_name, preset);
      if (d.name == name) return d;
    }
  }
  throw ConfigError("design \"" + name + "\" is not a preset; valid presets: " +
                    JoinNames(DesignPresetNames()));
}

void ValidateDesignSolver(const DesignConfig& config, const std::string& source) {
  std::string error;
  if (solvers::MakeSolver(config.solver, config.SolverOptionMap(), &error) == nullptr) {
    throw ConfigError(source + ": solver.options: " + error);
  }
}

DesignConfig ParseDesignConfig(const nlohmann::json& json, const std::string& source,
                               const std::string& base_dir) {
  JsonReader in(json, source);  // throws unless `json` is an object
  RejectKeysExcept(json, {"extends", "name", "case", "cases", "suite", "validation_suite",
                          "solver", "seed", "budget",
                          "integrator", "output", "open_loop_bound"},
                   source, "");
  const std::string extends = in.String("extends", "");
  DesignConfig d;
  if (!extends.empty()) {
    try {
      d = PresetDesign(extends);
    } catch (const ConfigError& e) {
      throw ConfigError(source + ": extends: " + e.what());
    }
  }
  d.open_loop_bound = in.Boolean("open_loop_bound", d.open_loop_bound);
  d.name = in.String("name", d.name);
  if (d.name.empty()) in.Fail("name", "a non-empty string");

  if (json.contains("case") + json.contains("cases") + json.contains("suite") > 1) {
    throw ConfigError(source + ": give one of \"case\", \"cases\" or \"suite\", not several");
  }
  if (json.contains("case") || json.contains("cases")) d.suite.reset();
  if (json.contains("suite")) {
    d.suite = ParseSuiteConfig(json.at("suite"), source, "suite", base_dir);
    d.cases.clear();
    for (CaseConfig& c : GenerateSuite(*d.suite)) d.cases.push_back({std::move(c), 1.0});
  } else if (json.contains("case")) {
    d.cases = {WeightedCase{ResolveCaseValue(json.at("case"), source, "case", base_dir), 1.0}};
  } else if (json.contains("cases")) {
    const nlohmann::json& list = json.at("cases");
    if (!list.is_array() || list.empty()) {
      FailField(source, "cases", &list,
                "a non-empty list of {\"case\": ..., \"weight\": number > 0}");
    }
    d.cases.clear();
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = "cases[" + std::to_string(i) + "]";
      JsonReader item(list[i], source, path);
      RejectKeysExcept(list[i], {"case", "weight"}, source, path);
      if (!list[i].contains("case")) FailField(source, path + ".case", nullptr, "a case");
      WeightedCase c;
      c.config = ResolveCaseValue(list[i].at("case"), source, path + ".case", base_dir);
      c.weight = item.Number("weight", 1.0);
      if (!(c.weight > 0) || !std::isfinite(c.weight)) {
        item.Fail("weight", "a finite number > 0");
      }
      d.cases.push_back(std::move(c));
    }
  } else if (d.cases.empty()) {
    throw ConfigError(source + ": case = (missing); must be a case preset name (" +
                      JoinNames(PresetCaseNames()) +
                      "), the path of a case file or a case object (or give \"cases\" or "
                      "\"suite\")");
  }

  if (json.contains("solver")) {
    const nlohmann::json& solver = json.at("solver");
    if (!solver.is_object()) {
      FailField(source, "solver", &solver,
                "an object {\"name\": one of " + JoinNames(solvers::SolverNames()) +
                    ", \"options\": {...}}");
    }
    RejectKeysExcept(solver, {"name", "options"}, source, "solver");
    JsonReader s(solver, source, "solver");
    const std::string name = s.String("name");
    if (!solvers::HasSolver(name)) s.Fail("name", "one of: " + JoinNames(solvers::SolverNames()));
    if (name != d.solver) d.solver_options.clear();  // a preset's options belong to its solver
    d.solver = name;
    if (solver.contains("options")) {
      for (auto& [key, value] : ReadSolverOptions(solver.at("options"), source)) {
        d.solver_options[key] = value;
      }
    }
  }

  if (json.contains("seed")) {
    d.seed = static_cast<std::uint64_t>(
        ReadWholeNumber(json, "seed", 0, source, "a whole number in [0, 2^53]"));
  }
  if (json.contains("budget")) {
    d.max_evaluations = ReadWholeNumber(
        json, "budget", 0, source,
        "a whole number of objective evaluations in [0, 2^53] (0 = no evaluation limit)");
  }
  d.integrator = in.String("integrator", d.integrator);
  if (!d.integrator.empty()) {
    const auto integrators = models::IntegratorNames();
    if (std::find(integrators.begin(), integrators.end(), d.integrator) == integrators.end()) {
      in.Fail("integrator", "one of: " + JoinNames(integrators));
    }
  }
  if (json.contains("validation_suite")) {
    d.validation_suite =
        ParseSuiteConfig(json.at("validation_suite"), source, "validation_suite", base_dir);
    d.validation_cases = GenerateSuite(*d.validation_suite);
  }
  for (auto& c : d.cases) {
    if (!d.integrator.empty()) c.config.integrator = d.integrator;
  }
  for (auto& c : d.validation_cases) {
    if (!d.integrator.empty()) c.integrator = d.integrator;
  }
  d.output = in.String("output", d.output);
  if (json.contains("output") && d.output.empty()) in.Fail("output", "a non-empty folder path");

  // One controller is designed for every case: its parameter vector must fit them all.
  const int dimension = MakeController<double>(d.cases.front().config)->NumParameters();
  for (std::size_t i = 1; i < d.cases.size(); ++i) {
    const int n = MakeController<double>(d.cases[i].config)->NumParameters();
    if (n != dimension) {
      throw ConfigError(source + ": cases[" + std::to_string(i) + "] ('" +
                        d.cases[i].config.name + "') has " + std::to_string(n) +
                        " controller parameters; cases[0] ('" + d.cases[0].config.name +
                        "') has " + std::to_string(dimension) +
                        "; one controller is designed for all cases");
    }
  }
  ValidateDesignSolver(d, source);
  return d;
}

DesignConfig LoadDesignConfig(const std::string& name_or_path) {
  const auto presets = DesignPresetNames();
  if (std::find(presets.begin(), presets.end(), name_or_path) != presets.end()) {
    return PresetDesign(name_or_path);
  }
  const std::optional<nlohmann::json> json = ReadJsonFile(name_or_path);
  if (!json) {
    throw ConfigError("design \"" + name_or_path + "\" is neither a preset (" +
                      JoinNames(presets) + ") nor a readable JSON file");
  }
  return ParseDesignConfig(*json, name_or_path, BaseDirOf(name_or_path));
}

}  // namespace kinetune::toolbox

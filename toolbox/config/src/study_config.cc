#include "kinetune/toolbox/config/study_config.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "kinetune/models/integrator_registry.h"
#include "kinetune/solvers/random.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/suite_config.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

namespace {

constexpr int kMaxSeeds = 100000;

// FNV-1a over bytes: a stable, platform-independent hash for keys and fingerprints.
std::uint64_t Fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

solvers::OptionMap ReadOptions(const nlohmann::json& object, const std::string& field,
                               const std::string& source) {
  if (!object.is_object()) throw ConfigError(source + ": " + field + " must be an object {...}");
  solvers::OptionMap options;
  for (const auto& [key, value] : object.items()) {
    if (value.is_boolean()) {
      options[key] = value.get<bool>();
    } else if (value.is_number()) {
      options[key] = value.get<double>();
    } else if (value.is_string()) {
      options[key] = value.get<std::string>();
    } else {
      throw ConfigError(source + ": " + field + "." + key + " = " + value.dump() +
                        "; must be a boolean, a number or a string");
    }
  }
  return options;
}

}  // namespace

double PaperTarget(const std::string& case_name) {
  if (case_name == "paper-circle") return 0.0063;
  if (case_name == "paper-lemniscate") return 0.0066;
  return 0.0;
}

std::string StudyConfig::Fingerprint() const {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(Fnv1a(source.dump())));
  return hex;
}

StudyConfig ParseStudyConfig(const nlohmann::json& json, const std::string& source,
                             const std::string& base_dir) {
  JsonReader in(json, source);
  StudyConfig s;
  s.source = json;
  s.name = in.String("name");
  const double seed = in.Number("seed", 0.0);
  if (!(seed >= 0 && seed <= 9007199254740992.0) || seed != std::floor(seed)) {
    in.Fail("seed", "an integer between 0 and 2^53");
  }
  s.seed = static_cast<std::uint64_t>(seed);
  s.seeds = in.Integer("seeds", 1);
  if (s.seeds < 1 || s.seeds > kMaxSeeds) {
    in.Fail("seeds", "an integer between 1 and " + std::to_string(kMaxSeeds));
  }
  const double time_limit_s = in.Number("time_limit_s", 0.0);
  if (!(time_limit_s >= 0) || !std::isfinite(time_limit_s)) {
    in.Fail("time_limit_s", "a number of seconds >= 0 (wall-clock limit per run, 0 = none)");
  }
  // A time limit alone is a budget too (equal-time comparisons); one of the two is needed.
  const double budget = time_limit_s > 0 && !in.Has("budget") ? 0.0 : in.Number("budget");
  if (!(budget >= 1 || (time_limit_s > 0 && budget == 0)) || budget != std::floor(budget) ||
      budget > 1e12) {
    in.Fail("budget", "an integer >= 1 (objective evaluations per run)");
  }

  const nlohmann::json& cases = in.Raw("cases", "a list of cases");
  if (!cases.is_array() || cases.empty()) in.Fail("cases", "a non-empty list of cases");
  std::set<std::string> case_names;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string field = "cases[" + std::to_string(i) + "]";
    if (cases[i].is_object() && cases[i].contains("suite")) {
      JsonReader entry(cases[i], source, field);
      entry.Object("suite", true);  // read below; marks the key as known
      entry.RejectUnknownKeys();
      const SuiteConfig suite =
          ParseSuiteConfig(cases[i].at("suite"), source, field + ".suite", base_dir);
      std::vector<CaseConfig> generated = GenerateSuite(suite);
      CaseConfig entry_case = generated.front();
      entry_case.name = suite.name;
      s.suites[suite.name] = std::move(generated);
      s.suite_perturbations[suite.name] = suite.perturbations;
      s.cases.push_back(std::move(entry_case));
    } else {
      s.cases.push_back(ResolveCaseValue(cases[i], source, field, base_dir));
    }
    if (!case_names.insert(s.cases.back().name).second) {
      throw ConfigError(source + ": cases[" + std::to_string(i) + "] repeats the case name '" +
                        s.cases.back().name + "'; each case must have its own name");
    }
  }
  s.integrators = in.StringList("integrators", std::vector<std::string>{});
  const auto valid = models::IntegratorNames();
  for (const auto& name : s.integrators) {
    if (std::find(valid.begin(), valid.end(), name) == valid.end()) {
      std::string list;
      for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
      throw ConfigError(source + ": integrators lists \"" + name + "\"; must be one of: " + list);
    }
  }

  const nlohmann::json& list = in.Raw("solvers", "a list of solvers");
  if (!list.is_array() || list.empty()) in.Fail("solvers", "a non-empty list of solvers");
  std::set<std::string> labels;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string field = "solvers[" + std::to_string(i) + "]";
    JsonReader entry(list[i], source, field);
    StudySolver solver;
    solver.name = entry.String("name");
    solver.label = entry.String("label", solver.name);
    const double own_budget = entry.Number("budget", budget);
    if (!(own_budget >= 1 || (time_limit_s > 0 && own_budget == 0)) ||
        own_budget != std::floor(own_budget) || own_budget > 1e12) {
      entry.Fail("budget", "an integer >= 1 (objective evaluations per run)");
    }
    solver.budget = static_cast<std::int64_t>(own_budget);
    solver.time_limit_s = entry.Number("time_limit_s", time_limit_s);
    if (!(solver.time_limit_s >= 0) || !std::isfinite(solver.time_limit_s)) {
      entry.Fail("time_limit_s", "a number of seconds >= 0 (wall-clock limit per run, 0 = none)");
    }
    if (solver.budget == 0 && solver.time_limit_s == 0) {
      entry.Fail("budget", "an integer >= 1, or a time_limit_s > 0 (a run needs a budget)");
    }
    if (entry.Has("options")) {
      entry.Object("options");  // marks the key as known; read below as a free map
      solver.options = ReadOptions(list[i]["options"], field + ".options", source);
    }
    for (const char* owned : {"seed", "max_evaluations", "time_limit_s", "restarts"}) {
      if (solver.options.count(owned) != 0) {
        throw ConfigError(source + ": " + field + ".options." + owned +
                          " is set by the study (seed per run, budget, time_limit_s, restarts "
                          "beside \"options\"); remove it");
      }
    }
    if (entry.Has("restarts")) {
      const std::string restarts = entry.String("restarts");
      if (restarts != "none" && restarts != "fill_budget") {
        entry.Fail("restarts", "\"none\" or \"fill_budget\" (restarts of a local solver)");
      }
      solver.options["restarts"] = restarts;
    }
    entry.RejectUnknownKeys();
    if (!labels.insert(solver.label).second) {
      throw ConfigError(source + ": " + field + ".label = \"" + solver.label +
                        "\" is used twice; every solver entry needs its own label");
    }
    solvers::OptionMap probe = solver.options;
    probe["max_evaluations"] = static_cast<double>(solver.budget);
    probe["time_limit_s"] = solver.time_limit_s;
    std::string error;
    if (solvers::MakeSolver(solver.name, probe, &error) == nullptr) {
      if (solver.options.count("restarts") != 0 && error.find("'restarts'") != std::string::npos) {
        throw ConfigError(source + ": " + field + ".restarts: solver '" + solver.name +
                          "' has no restarts (allowed for the local solvers ceres and ipopt)");
      }
      throw ConfigError(source + ": " + field + ": " + error);
    }
    s.solvers.push_back(std::move(solver));
  }

  if (in.Has("targets")) {
    JsonReader targets = in.Object("targets");
    for (const auto& c : s.cases) {
      if (targets.Has(c.name)) {
        const double t = targets.Number(c.name);
        if (!(t > 0) || !std::isfinite(t)) targets.Fail(c.name, "a finite J > 0");
        s.targets[c.name] = t;
      }
    }
    targets.RejectUnknownKeys();
  }
  for (const auto& c : s.cases) {
    if (s.targets.count(c.name) == 0 && PaperTarget(c.name) > 0) {
      s.targets[c.name] = PaperTarget(c.name);
    }
  }
  in.RejectUnknownKeys();
  return s;
}

StudyConfig LoadStudyConfig(const std::string& path) {
  const std::optional<nlohmann::json> json = ReadJsonFile(path);
  if (!json) throw ConfigError("study file '" + path + "' cannot be opened");
  return ParseStudyConfig(*json, path, BaseDirOf(path));
}

std::vector<StudyRun> EnumerateRuns(const StudyConfig& study) {
  std::vector<StudyRun> runs;
  for (int c = 0; c < static_cast<int>(study.cases.size()); ++c) {
    std::vector<std::string> integrators = study.integrators;
    if (integrators.empty()) integrators.push_back(study.cases[c].integrator);
    for (const auto& integrator : integrators) {
      for (int s = 0; s < static_cast<int>(study.solvers.size()); ++s) {
        for (int k = 0; k < study.seeds; ++k) {
          StudyRun run;
          run.key = study.cases[c].name + "/" + integrator + "/" + study.solvers[s].label + "/" +
                    std::to_string(k);
          run.case_index = c;
          run.integrator = integrator;
          run.solver_index = s;
          run.seed_index = k;
          // Below 2^53 so that the seed survives a JSON number.
          run.seed = solvers::MixSeed(study.seed ^ Fnv1a(run.key)) >> 11;
          runs.push_back(run);
        }
      }
    }
  }
  return runs;
}

}  // namespace kinetune::toolbox

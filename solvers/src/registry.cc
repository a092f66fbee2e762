#include "kinetune/solvers/registry.h"

#include "kinetune/solvers/abc.h"
#include "kinetune/solvers/cfa_abc.h"
#include "kinetune/solvers/firefly.h"

#include <dlfcn.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <optional>

namespace kinetune::solvers {

namespace {

struct Registered {
  SolverFactory factory;
  std::vector<OptionDoc> docs;
  std::vector<std::string> budget_bound_caps;
};

std::mutex& RegistryMutex() {
  static std::mutex mutex;
  return mutex;
}

std::map<std::string, Registered>& Extensions() {
  static std::map<std::string, Registered> extensions;
  return extensions;
}

std::vector<std::string> BuiltinNames() { return {"abc", "cfa", "cfa_abc", "firefly"}; }

bool IsBuiltin(std::string_view name) {
  const auto builtin = BuiltinNames();
  return std::find(builtin.begin(), builtin.end(), name) != builtin.end();
}

struct Plugins {
  std::mutex loading;  // held while loading: a second caller waits for the solvers
  std::vector<std::string> pending;
  std::string errors;  // "path: dlerror" of the plugins that failed
};

Plugins& ThePlugins() {
  static Plugins plugins;
  return plugins;
}

// Loads the plugins added since the last call; their initialisers register their solvers
// (RegisterSolver takes the registry's own mutex, never held here).
void LoadPendingPlugins() {
  Plugins& plugins = ThePlugins();
  std::lock_guard<std::mutex> lock(plugins.loading);
  for (const std::string& path : plugins.pending) {
    if (dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL) == nullptr) {
      const char* why = dlerror();
      plugins.errors += "; plugin " + path + " did not load: " + (why != nullptr ? why : "?");
    }
  }
  plugins.pending.clear();
}

std::string PluginErrors() {
  Plugins& plugins = ThePlugins();
  std::lock_guard<std::mutex> lock(plugins.loading);
  return plugins.errors;
}

// The registered extension `name`, loading the pending plugins when it is not there yet.
std::optional<Registered> FindExtension(std::string_view name) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    {
      std::lock_guard<std::mutex> lock(RegistryMutex());
      if (auto it = Extensions().find(std::string(name)); it != Extensions().end()) {
        return it->second;
      }
    }
    if (attempt == 0) LoadPendingPlugins();
  }
  return std::nullopt;
}

}  // namespace

void AddSolverPlugin(std::string path) {
  Plugins& plugins = ThePlugins();
  std::lock_guard<std::mutex> lock(plugins.loading);
  plugins.pending.push_back(std::move(path));
}

bool HasSolver(std::string_view name) { return IsBuiltin(name) || FindExtension(name).has_value(); }

std::vector<std::string> SolverNames() {
  LoadPendingPlugins();
  std::vector<std::string> names = BuiltinNames();
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    for (const auto& [name, entry] : Extensions()) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool RegisterSolver(const std::string& name, SolverFactory factory, std::vector<OptionDoc> docs,
                    std::vector<std::string> budget_bound_caps) {
  if (!factory || IsBuiltin(name)) return false;
  std::lock_guard<std::mutex> lock(RegistryMutex());
  return Extensions()
      .emplace(name, Registered{std::move(factory), std::move(docs), std::move(budget_bound_caps)})
      .second;
}

bool HasBudget(const OptionMap& options) {
  for (const char* key : {"max_evaluations", "time_limit_s"}) {
    auto it = options.find(key);
    if (it == options.end()) continue;
    const double* v = std::get_if<double>(&it->second);
    if (v != nullptr && *v > 0) return true;
  }
  return false;
}

std::vector<std::string> BudgetBoundCaps(std::string_view name) {
  if (name == "firefly" || name == "cfa" || name == "abc") return {"max_iterations"};
  // The CFA stage's iteration cap is where the paper hands over to ABC; ABC's is the end.
  if (name == "cfa_abc") return {"abc.max_iterations"};
  if (const auto extension = FindExtension(name)) return extension->budget_bound_caps;
  return {};
}

OptionMap LiftDefaultIterationCaps(std::string_view name, OptionMap options) {
  if (!HasBudget(options)) return options;
  for (const std::string& key : BudgetBoundCaps(name)) options.try_emplace(key, 0.0);
  return options;
}
std::vector<std::string> PresetNames() { return {"kinetune", "paper"}; }

namespace {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

bool Fail(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

// Applies the map (except "preset") to `options` and validates the result.
template <class O>
bool Configure(O* options, std::string_view struct_name, const OptionMap& map,
               std::string* error) {
  OptionMap rest = map;
  rest.erase("preset");
  std::string why;
  if (!SetOptionFields(options, O::Table(), struct_name, rest, &why)) return Fail(error, why);
  if (!options->IsValid(&why)) return Fail(error, why);
  return true;
}

template <class O>
std::vector<OptionDoc> Docs(const O& defaults) {
  std::vector<OptionDoc> docs;
  for (const auto& field : O::Table()) {
    docs.push_back(OptionDoc{field.name, field.doc, field.get(defaults)});
  }
  return docs;
}

}  // namespace

std::unique_ptr<Solver> MakeSolver(std::string_view name, const OptionMap& given,
                                   std::string* error) {
  const OptionMap options = LiftDefaultIterationCaps(name, given);
  if (!IsBuiltin(name)) {
    if (const auto extension = FindExtension(name)) return extension->factory(options, error);
  }
  std::string preset = "paper";
  if (auto it = options.find("preset"); it != options.end()) {
    const std::string* s = std::get_if<std::string>(&it->second);
    if (s == nullptr || (*s != "paper" && *s != "kinetune")) {
      Fail(error, "solver '" + std::string(name) + "': preset " + FormatOptionValue(it->second) +
                      "; valid presets: " + JoinNames(PresetNames()));
      return nullptr;
    }
    preset = *s;
  }
  const bool paper = preset == "paper";
  if (name == "firefly" || name == "cfa") {
    const bool crossover = name == "cfa";
    FireflyOptions o = paper ? (crossover ? FireflyOptions::PaperCfa() : FireflyOptions::Paper())
                             : (crossover ? FireflyOptions::KinetuneCfa()
                                          : FireflyOptions::Kinetune());
    if (!Configure(&o, "FireflyOptions", options, error)) return nullptr;
    return std::make_unique<FireflySolver>(std::move(o), std::string(name));
  }
  if (name == "abc") {
    AbcOptions o = paper ? AbcOptions::Paper() : AbcOptions::Kinetune();
    if (!Configure(&o, "AbcOptions", options, error)) return nullptr;
    return std::make_unique<AbcSolver>(std::move(o));
  }
  if (name == "cfa_abc") {
    CfaAbcOptions o = paper ? CfaAbcOptions::Paper() : CfaAbcOptions::Kinetune();
    if (!Configure(&o, "CfaAbcOptions", options, error)) return nullptr;
    return std::make_unique<CfaAbcSolver>(std::move(o));
  }
  Fail(error, "unknown solver '" + std::string(name) + "'; valid solvers: " +
                  JoinNames(SolverNames()) + PluginErrors());
  return nullptr;
}

std::vector<OptionDoc> SolverOptionDocs(std::string_view name) {
  if (name == "firefly") return Docs(FireflyOptions::Paper());
  if (name == "cfa") return Docs(FireflyOptions::PaperCfa());
  if (name == "abc") return Docs(AbcOptions::Paper());
  if (name == "cfa_abc") return Docs(CfaAbcOptions::Paper());
  if (const auto extension = FindExtension(name)) return extension->docs;
  return {};
}

}  // namespace kinetune::solvers

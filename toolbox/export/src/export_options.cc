#include "kinetune/toolbox/export/export_options.h"

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

std::string ToString(ExportLanguage language) {
  return language == ExportLanguage::kCpp ? "cpp" : "c";
}

std::string ToString(ExportPrecision precision) {
  return precision == ExportPrecision::kFloat ? "float" : "double";
}

ExportLanguage ExportLanguageFromString(const std::string& name) {
  if (name == "c") return ExportLanguage::kC;
  if (name == "cpp") return ExportLanguage::kCpp;
  throw ConfigError("--language = \"" + name + "\"; must be one of: c, cpp");
}

ExportPrecision ExportPrecisionFromString(const std::string& name) {
  if (name == "double") return ExportPrecision::kDouble;
  if (name == "float") return ExportPrecision::kFloat;
  throw ConfigError("--precision = \"" + name + "\"; must be one of: double, float");
}

}  // namespace kinetune::toolbox

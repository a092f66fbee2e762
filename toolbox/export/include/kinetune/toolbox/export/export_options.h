#pragma once
// What `kinetune export` writes: the language of the exported controller (C99, or a C++17
// header) and the precision of its arithmetic.

#include <string>

namespace kinetune::toolbox {

enum class ExportLanguage {
  kC,    ///< "c": kt_controller.h and kt_controller.c, C99
  kCpp,  ///< "cpp": kt_controller.hpp, C++17, header-only
};

enum class ExportPrecision {
  kDouble,  ///< "double": the toolbox's own arithmetic; the export matches its rollout
  kFloat,   ///< "float": single precision throughout, for FPUs without double
};

struct ExportOptions {
  ExportLanguage language = ExportLanguage::kC;
  ExportPrecision precision = ExportPrecision::kDouble;
};

std::string ToString(ExportLanguage language);
std::string ToString(ExportPrecision precision);
/// Inverses of ToString; ConfigError "--language = "x"; must be one of: c, cpp" otherwise.
ExportLanguage ExportLanguageFromString(const std::string& name);
ExportPrecision ExportPrecisionFromString(const std::string& name);

}  // namespace kinetune::toolbox

#pragma once
// Reading controller parameter vectors: a bare list of numbers (whitespace- or
// comma-separated), a JSON array, or a JSON object with a flat "weights" array (the
// controller files `kinetune design` writes).

#include <string>
#include <vector>

namespace kinetune::toolbox {

/// Parses `text`; `source` names it in errors. Non-finite entries ("nan", "inf") are read as
/// such: they are legal input whose objective is +infinity. Throws ConfigError.
std::vector<double> ParseWeights(const std::string& text, const std::string& source);

/// Reads and parses a file. Throws ConfigError.
std::vector<double> LoadWeightsFile(const std::string& path);

}  // namespace kinetune::toolbox

#pragma once
// Fuzzes ParseWeights (controller parameter files: a bare list of numbers, a JSON array, or a
// controller JSON with "weights"). Promise under test: a vector or a ConfigError, nothing else;
// and a bare list written back with full precision parses to the same numbers (bit for bit,
// NaN payloads aside).

#include <cmath>
#include <cstring>
#include <exception>
#include <sstream>

#include "fuzz_contract.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/weights_io.h"

namespace kinetune::fuzz {

namespace detail {

inline bool SameNumber(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace detail

/// Throws ContractViolation when the input breaks a promise; returns otherwise.
inline void CheckWeightsInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<double> weights;
  try {
    weights = toolbox::ParseWeights(text, "fuzz");
  } catch (const toolbox::ConfigError&) {
    return;
  } catch (const std::exception& e) {
    Violation(std::string("ParseWeights threw a non-ConfigError: ") + e.what());
  }
  std::ostringstream written;
  written.precision(17);
  for (double w : weights) written << w << "\n";
  if (weights.empty()) return;  // "[]" is a legal (empty) JSON array; a bare list is not
  std::vector<double> again;
  try {
    again = toolbox::ParseWeights(written.str(), "round trip");
  } catch (const std::exception& e) {
    Violation(std::string("weights written back are refused: ") + e.what());
  }
  if (again.size() != weights.size()) Violation("round trip changes the count");
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!detail::SameNumber(again[i], weights[i])) Violation("round trip changes a number");
  }
}

}  // namespace kinetune::fuzz

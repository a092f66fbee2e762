#include "kinetune/solvers/option_table.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace kinetune::solvers {

std::string FormatOptionValue(const OptionValue& value) {
  if (const bool* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  if (const double* d = std::get_if<double>(&value)) return internal::FormatNumber(*d);
  return "\"" + std::get<std::string>(value) + "\"";
}

bool Rule::Contains(double v) const {
  if (std::isnan(v)) return false;
  if (std::isinf(v) && !allow_infinite) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Rule::DescribeFailure(double v) const {
  if (std::isinf(v) && !allow_infinite) return "must be finite";
  return Describe();
}

std::string Rule::Describe() const {
  using internal::FormatNumber;
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  std::string s = "must be ";
  if (has_lo && has_hi) {
    s += std::string("in ") + (lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
         (hi_open ? ")" : "]");
  } else if (has_lo) {
    s += (lo_open ? "> " : ">= ") + FormatNumber(lo);
  } else if (has_hi) {
    s += (hi_open ? "< " : "<= ") + FormatNumber(hi);
  } else {
    s += allow_infinite ? "a number (not NaN)" : "finite";
  }
  return s;
}

namespace internal {

std::string FormatNumber(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  // Shortest form that reads back the same value, for readable messages ("0.1" not 0.1000..1).
  for (int precision = 1; precision <= 17; ++precision) {
    char shorter[32];
    std::snprintf(shorter, sizeof(shorter), "%.*g", precision, v);
    if (std::strtod(shorter, nullptr) == v) return shorter;
  }
  return buffer;
}

std::string TypeName(const OptionValue& value) {
  if (std::holds_alternative<bool>(value)) return "a boolean";
  if (std::holds_alternative<double>(value)) return "a number";
  return "a string";
}

bool ToInteger(const OptionValue& value, double lo, double hi, double* out, std::string* error) {
  const double* d = std::get_if<double>(&value);
  if (d == nullptr) {
    *error = "expects an integer, got " + TypeName(value);
    return false;
  }
  if (!std::isfinite(*d) || std::floor(*d) != *d || *d < lo || *d > hi) {
    *error = "expects an integer in [" + FormatNumber(lo) + ", " + FormatNumber(hi) +
             "], got " + FormatNumber(*d);
    return false;
  }
  *out = *d;
  return true;
}

}  // namespace internal
}  // namespace kinetune::solvers

#pragma once
// Small validation helpers shared by the models' parameter structs (not installed).

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace kinetune::models::internal {

/// Sets *error to "<field> = <value>; must be <rule>" and returns false.
inline bool Reject(std::string* error, const std::string& field, double value,
                   const std::string& rule) {
  if (error != nullptr) {
    std::ostringstream os;
    os.precision(17);
    os << field << " = " << value << "; must be " << rule;
    *error = os.str();
  }
  return false;
}

inline bool CheckFinite(std::string* error, const std::string& field, double value) {
  return std::isfinite(value) || Reject(error, field, value, "a finite number");
}

inline bool CheckPositive(std::string* error, const std::string& field, double value) {
  return (std::isfinite(value) && value > 0) || Reject(error, field, value, "a finite number > 0");
}

/// `params` if params.IsValid(), else std::invalid_argument with its message; for
/// constructors that keep their parameters const.
template <typename Params>
const Params& ValidatedOrThrow(const Params& params) {
  std::string error;
  if (!params.IsValid(&error)) throw std::invalid_argument(error);
  return params;
}

}  // namespace kinetune::models::internal

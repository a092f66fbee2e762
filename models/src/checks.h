#pragma once
// Small validation helpers shared by the models' parameter structs (not installed).

#include <cmath>
#include <sstream>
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
  return (std::isfinite(value) && value > 0) ||
         Reject(error, field, value, "a finite number > 0");
}

}  // namespace kinetune::models::internal

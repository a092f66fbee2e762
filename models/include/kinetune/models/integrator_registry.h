#pragma once
// Integrators by name (Drake's integration-scheme names).

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "kinetune/models/euler_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"

namespace kinetune::models {

/// Names accepted by MakeIntegrator, in the order they are listed in errors.
inline std::vector<std::string> IntegratorNames() {
  return {std::string(EulerIntegrator<double>::kName),
          std::string(ExactZohIntegrator<double>::kName)};
}

/// The integrator called `name`; std::invalid_argument listing the valid names otherwise.
template <typename T>
std::shared_ptr<const Integrator<T>> MakeIntegrator(std::string_view name) {
  if (name == EulerIntegrator<T>::kName) return std::make_shared<EulerIntegrator<T>>();
  if (name == ExactZohIntegrator<T>::kName) return std::make_shared<ExactZohIntegrator<T>>();
  std::string valid;
  for (const auto& n : IntegratorNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("integrator = \"" + std::string(name) + "\"; must be one of: " +
                              valid);
}

}  // namespace kinetune::models

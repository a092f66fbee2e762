#pragma once
// Integrators by name (Drake's integration-scheme names).

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "kinetune/models/euler_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"
#ifdef KINETUNE_WITH_CVODE
#include "kinetune/models/cvode_integrator.h"
#endif

namespace kinetune::models {

/// Names accepted by MakeIntegrator, in the order they are listed in errors. "cvode" is
/// listed when the toolbox was built with SUNDIALS (KINETUNE_WITH_CVODE).
inline std::vector<std::string> IntegratorNames() {
  std::vector<std::string> names = {std::string(EulerIntegrator<double>::kName),
                                    std::string(ExactZohIntegrator<double>::kName)};
#ifdef KINETUNE_WITH_CVODE
  names.push_back(std::string(CvodeIntegrator::kName));
#endif
  return names;
}

/// The integrator called `name`; std::invalid_argument listing the valid names otherwise.
/// "cvode" uses the default CvodeOptions and exists for T = double only (std::invalid_argument
/// for other scalars: CVODE cannot carry derivative-carrying types through its solver).
template <typename T>
std::shared_ptr<const Integrator<T>> MakeIntegrator(std::string_view name) {
  if (name == EulerIntegrator<T>::kName) return std::make_shared<EulerIntegrator<T>>();
  if (name == ExactZohIntegrator<T>::kName) return std::make_shared<ExactZohIntegrator<T>>();
#ifdef KINETUNE_WITH_CVODE
  if (name == CvodeIntegrator::kName) {
    if constexpr (std::is_same_v<T, double>) {
      return std::make_shared<CvodeIntegrator>();
    } else {
      throw std::invalid_argument("the cvode integrator works on double only");
    }
  }
#endif
  std::string valid;
  for (const auto& n : IntegratorNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("integrator = \"" + std::string(name) + "\"; must be one of: " +
                              valid);
}

}  // namespace kinetune::models

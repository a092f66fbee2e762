#include "kinetune/solvers/problem.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kinetune::solvers {

bool Bounds::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (lower.size() != upper.size()) {
    std::ostringstream os;
    os << "Bounds: lower has " << lower.size() << " entries and upper " << upper.size()
       << "; they must have the same size";
    return fail(os.str());
  }
  if (lower.empty()) return fail("Bounds: dimension is 0; must be >= 1");
  for (std::size_t i = 0; i < lower.size(); ++i) {
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i]) || lower[i] > upper[i]) {
      std::ostringstream os;
      os << "Bounds: [" << lower[i] << ", " << upper[i] << "] at index " << i
         << "; must be finite with lower <= upper";
      return fail(os.str());
    }
  }
  return true;
}

void Problem::EvaluateBatch(std::span<const double* const> candidates,
                            std::span<double> values) const {
  const std::size_t n = static_cast<std::size_t>(Dimension());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    values[i] = Evaluate(std::span<const double>(candidates[i], n));
  }
}

double Problem::EvaluateWithGradient(std::span<const double>, std::span<double>) const {
  throw std::logic_error("Problem '" + Name() + "' provides no gradient");
}

bool Problem::EvaluateResiduals(std::span<const double>, std::span<double>,
                                std::span<double>) const {
  throw std::logic_error("Problem '" + Name() + "' provides no residuals");
}

bool Problem::EvaluateConstraints(std::span<const double>, std::span<double>,
                                  std::span<double>) const {
  throw std::logic_error("Problem '" + Name() + "' provides no constraints");
}

}  // namespace kinetune::solvers

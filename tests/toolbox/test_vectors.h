#pragma once
// The two weight vectors of the independent reference data (tests/data/README.md).

#include <cmath>
#include <vector>

namespace kinetune::toolbox::testing {

/// w[i] = 0.5 sin(0.37 i + 0.1), i = 0..188, in the preset's layout.
inline std::vector<double> TestVector() {
  std::vector<double> w(189);
  for (int i = 0; i < 189; ++i) w[i] = 0.5 * std::sin(0.37 * i + 0.1);
  return w;
}

inline std::vector<double> ZeroVector() { return std::vector<double>(189, 0.0); }

}  // namespace kinetune::toolbox::testing

#pragma once

#include <stdexcept>

namespace kinetune::toolbox {

/// A user's input (config file, weights file, command line) is not acceptable. The message
/// names the source, the field and what is allowed; the CLI prints it and exits non-zero.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace kinetune::toolbox

// The `kinetune` Python module: the toolbox's cases, tracking problems, solvers, designs and
// simulations, with NumPy arrays in and out. Bad input raises ValueError carrying the message
// the CLI prints for it (toolbox::ConfigError).

#include <pybind11/pybind11.h>

#include "bindings.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/version.h"

namespace py = pybind11;

PYBIND11_MODULE(kinetune, m) {
  m.doc() =
      "kinetune: design kinematic controllers of differential-drive robots. Tracking problems "
      "(J of a closed-loop rollout, its exact gradient and residuals), every kinetune solver "
      "(also on your own Python objectives), designs and simulations, with NumPy arrays.";
  m.attr("__version__") = kinetune::kVersion;

  // The optional solvers (ceres, ipopt, pagmo) registered themselves when the module was
  // loaded: linking their libraries is enough (solvers/*/CMakeLists.txt), as in the CLI.

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const kinetune::toolbox::ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  kinetune::python::BindCases(m);
  kinetune::python::BindProblems(m);
  kinetune::python::BindSolvers(m);
  kinetune::python::BindSimulate(m);
  kinetune::python::BindDesigns(m);
}

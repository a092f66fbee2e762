#pragma once
// The pieces of the kinetune Python module, one function per concept, called once from
// module.cc when the module is imported.

#include <pybind11/pybind11.h>

namespace kinetune::python {

void BindCases(pybind11::module_& m);       ///< Case, load_case, cases
void BindProblems(pybind11::module_& m);    ///< TrackingProblem
void BindSolvers(pybind11::module_& m);     ///< Summary, solvers, solver_options, minimize
void BindSimulate(pybind11::module_& m);    ///< simulate, load_weights
void BindDesigns(pybind11::module_& m);     ///< design, designs, DesignResult

}  // namespace kinetune::python

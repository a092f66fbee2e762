#pragma once
// Cases as Python users give them: a kinetune.Case, a preset name, the path of a JSON case file
// (str or os.PathLike), or a dict in the case-file format; several of them, each optionally
// paired with its weight, for a problem over a set of cases.

#include <vector>

#include <pybind11/pybind11.h>

#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/config/design_config.h"

namespace kinetune::python {

/// One case. Throws ConfigError (ValueError) for a bad name, file or field, TypeError for a
/// value that cannot be a case.
toolbox::CaseConfig CaseFromPython(pybind11::handle value);

/// A case, or a list/tuple whose entries are cases or (case, weight) pairs.
std::vector<toolbox::WeightedCase> CasesFromPython(pybind11::handle value);

}  // namespace kinetune::python

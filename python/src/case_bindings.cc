// kinetune.Case, kinetune.load_case, kinetune.cases.

#include <pybind11/stl.h>

#include "bindings.h"
#include "json_bridge.h"
#include "kinetune/toolbox/config/case_builder.h"
#include "python_cases.h"

namespace py = pybind11;

namespace kinetune::python {

namespace {

// Configs given as dicts are named so in messages; relative CSV paths in them are relative to
// the working directory.
constexpr const char* kDictSource = "<dict>";

bool IsPathLike(py::handle value) {
  return py::isinstance(value, py::module_::import("os").attr("PathLike"));
}

}  // namespace

toolbox::CaseConfig CaseFromPython(py::handle value) {
  if (py::isinstance<toolbox::CaseConfig>(value)) return value.cast<toolbox::CaseConfig>();
  if (py::isinstance<py::str>(value)) return toolbox::LoadCaseConfig(value.cast<std::string>());
  if (IsPathLike(value)) {
    return toolbox::LoadCaseConfig(py::str(py::module_::import("os").attr("fspath")(value)));
  }
  if (py::isinstance<py::dict>(value)) {
    return toolbox::ParseCaseConfig(ToJson(value, kDictSource), kDictSource, ".");
  }
  throw py::type_error("a case is a kinetune.Case, a preset name, a case file path or a dict; "
                       "got " + py::repr(value).cast<std::string>());
}

std::vector<toolbox::WeightedCase> CasesFromPython(py::handle value) {
  if (!py::isinstance<py::list>(value) && !py::isinstance<py::tuple>(value)) {
    return {{CaseFromPython(value), 1.0}};
  }
  std::vector<toolbox::WeightedCase> cases;
  for (py::handle entry : value) {
    if (py::isinstance<py::tuple>(entry) || py::isinstance<py::list>(entry)) {
      py::sequence pair = py::reinterpret_borrow<py::sequence>(entry);
      if (py::len(pair) != 2 || !PyNumber_Check(pair[1].ptr()) ||
          py::isinstance<py::str>(pair[1])) {
        throw py::type_error("cases: each entry is a case or a (case, weight) pair; got " +
                             py::repr(entry).cast<std::string>());
      }
      cases.push_back({CaseFromPython(pair[0]), pair[1].cast<double>()});
    } else {
      cases.push_back({CaseFromPython(entry), 1.0});
    }
  }
  if (cases.empty()) throw py::value_error("cases: the list is empty; give at least one case");
  return cases;
}

void BindCases(py::module_& m) {
  py::class_<toolbox::CaseConfig>(m, "Case",
                                  "A tracking case (robot, sampling, path, initial pose, "
                                  "controller structure): kinetune.load_case(...) makes one.")
      .def_readwrite("name", &toolbox::CaseConfig::name)
      .def_readwrite("integrator", &toolbox::CaseConfig::integrator,
                     "'euler' (the paper's eq. 17-19), 'exact_zoh' or 'cvode'")
      .def_property_readonly(
          "controller",
          [](const toolbox::CaseConfig& c) { return std::string(c.controller.type()); },
          "the controller's kind: 'mlp', 'linear', 'kanayama', ...")
      .def_property_readonly(
          "dimension",
          [](const toolbox::CaseConfig& c) {
            return toolbox::MakeController<double>(c)->NumParameters();
          },
          "Number of controller parameters (the decision vector's size)")
      .def("to_dict", [](const toolbox::CaseConfig& c) { return ToPython(c.ToJson()); },
           "The case as a dict in the case-file format (load_case reads it back exactly)")
      .def("copy", [](const toolbox::CaseConfig& c) { return c; })
      .def("__repr__", [](const toolbox::CaseConfig& c) {
        return "kinetune.Case('" + c.name + "', integrator='" + c.integrator +
               "', controller='" + std::string(c.controller.type()) + "')";
      });

  m.def("load_case", &CaseFromPython, py::arg("name_or_path"),
        "A built-in case by name (kinetune.cases()), a JSON case file (str or path), or a dict "
        "in the case-file format ('extends': 'paper-circle' starts from a preset). Bad input "
        "raises ValueError with the message `kinetune` prints.");
  m.def("cases", &toolbox::PresetCaseNames, "Names of the built-in cases");
}

}  // namespace kinetune::python

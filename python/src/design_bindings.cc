// kinetune.design and kinetune.designs: `kinetune design` from Python, returning the designed
// controller and, when an output folder is given, writing the same folder the CLI writes.

#include <atomic>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "arrays.h"
#include "bindings.h"
#include "interrupt_observer.h"
#include "json_bridge.h"
#include "kinetune/toolbox/config/design_config.h"
#include "kinetune/toolbox/design/design.h"
#include "kinetune/toolbox/design/design_output.h"
#include "time_series_arrays.h"

namespace py = pybind11;

namespace kinetune::python {

namespace {

// A design run and where it was written (None: nowhere).
struct DesignRun {
  toolbox::DesignResult result;
  std::optional<std::string> output;
};

toolbox::DesignConfig DesignFromPython(py::handle value, std::string* source) {
  if (py::isinstance<py::dict>(value)) {
    *source = "<dict>";
    return toolbox::ParseDesignConfig(ToJson(value, *source), *source, ".");
  }
  if (py::isinstance<py::str>(value) ||
      py::isinstance(value, py::module_::import("os").attr("PathLike"))) {
    *source = py::str(py::module_::import("os").attr("fspath")(value)).cast<std::string>();
    return toolbox::LoadDesignConfig(*source);
  }
  throw py::type_error("a design is a preset name (kinetune.designs()), a design file path or "
                       "a dict; got " + py::repr(value).cast<std::string>());
}

DesignRun Design(py::handle config_value, std::optional<std::int64_t> seed,
                 std::optional<std::int64_t> budget,
                 std::optional<std::filesystem::path> output, bool force, bool figures,
                 bool bound, bool progress) {
  std::string source;
  toolbox::DesignConfig config = DesignFromPython(config_value, &source);
  // As the CLI's --seed and --budget.
  if (seed) {
    if (*seed < 0) throw py::value_error("seed = " + std::to_string(*seed) + "; must be >= 0");
    config.seed = static_cast<std::uint64_t>(*seed);
  }
  if (budget) {
    if (*budget < 0) {
      throw py::value_error("budget = " + std::to_string(*budget) +
                            "; must be >= 0 (objective evaluations, 0 = no limit)");
    }
    config.max_evaluations = *budget;
  }
  if (seed || budget) {
    toolbox::ValidateDesignSolver(config, "design(seed=..., budget=...) with " + source);
  }
  DesignRun run;
  if (output) {
    run.output = output->string();
    toolbox::CheckOutputFolder(*run.output, force);  // refuse before the work, not after it
  }
  InterruptObserver interrupt;
  toolbox::DesignRunOptions options;
  options.progress = progress ? &std::cerr : nullptr;
  options.open_loop_bound = bound;
  options.observers = {&interrupt};
  {
    py::gil_scoped_release release;
    run.result = toolbox::RunDesign(config, options);
  }
  if (!run.result.Ok()) {
    throw std::runtime_error("design '" + config.name + "' failed: " +
                             std::string(solvers::TerminationReasonName(
                                 run.result.summary.termination)) +
                             ": " + run.result.summary.message);
  }
  if (run.output) {
    toolbox::DesignOutputOptions write;
    write.force = force;
    write.figures = figures;
    toolbox::DesignOutputSummary written;
    {
      py::gil_scoped_release release;
      written = toolbox::WriteDesignOutput(run.result, *run.output, write);
    }
    run.output = written.folder;
    for (const std::string& w : written.warnings) {
      PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 1);
    }
  }
  // Interrupted: the best controller so far was kept (and written), as in the CLI.
  interrupt.RethrowInterrupt();
  return run;
}

py::dict CaseResultDict(const toolbox::DesignCaseResult& c) {
  py::dict d;
  d["name"] = c.name;
  d["weight"] = c.weight;
  d["case"] = c.config;
  d["metrics"] = ToPython(toolbox::MetricsJson(c.metrics));
  d["open_loop_bound"] = c.open_loop_bound ? py::object(py::float_(*c.open_loop_bound))
                                           : py::object(py::none());
  d["bound_note"] = c.bound_note;
  d["series"] = TimeSeriesArrays(c.series, c.config.timing.dt_s);
  return d;
}

}  // namespace

void BindDesigns(py::module_& m) {
  py::class_<DesignRun>(m, "DesignResult", "A designed controller and what judges it")
      .def_property_readonly("name", [](const DesignRun& d) { return d.result.config.name; })
      .def_property_readonly("J", [](const DesignRun& d) { return d.result.J; },
                             "The objective of the designed controller, evaluated again")
      .def_property_readonly(
          "x", [](const DesignRun& d) { return ToArray(d.result.summary.best_x); },
          "The controller's parameters (the weights controller.json records)")
      .def_property_readonly("summary", [](const DesignRun& d) { return d.result.summary; })
      .def_property_readonly("cases",
                             [](const DesignRun& d) {
                               py::list cases;
                               for (const auto& c : d.result.cases) cases.append(CaseResultDict(c));
                               return cases;
                             },
                             "Per case: name, weight, case, metrics, open_loop_bound, "
                             "bound_note, series (the time series as simulate returns it)")
      .def_property_readonly("open_loop_bound",
                             [](const DesignRun& d) -> py::object {
                               if (!d.result.open_loop_bound) return py::none();
                               return py::float_(*d.result.open_loop_bound);
                             })
      .def_property_readonly("config",
                             [](const DesignRun& d) { return ToPython(d.result.config.ToJson()); },
                             "The design config that ran, as a dict")
      .def_property_readonly("controller",
                             [](const DesignRun& d) {
                               return ToPython(toolbox::ControllerJson(d.result));
                             },
                             "What controller.json holds, as a dict")
      .def_readonly("output", &DesignRun::output, "The folder written, or None")
      .def("__repr__", [](const DesignRun& d) {
        return "kinetune.DesignResult('" + d.result.config.name +
               "', J=" + py::repr(py::float_(d.result.J)).cast<std::string>() + ")";
      });

  m.def("design", &Design, py::arg("config"), py::arg("seed") = py::none(),
        py::arg("budget") = py::none(), py::arg("output") = py::none(), py::kw_only(),
        py::arg("force") = false, py::arg("figures") = true, py::arg("bound") = true,
        py::arg("progress") = false,
        "`kinetune design`: config is a built-in design (kinetune.designs()), a design file "
        "or a dict in the design-file format. seed and budget override the config's; with "
        "output the design folder is written (controller.json, timeseries.csv, history.csv, "
        "report.md, figures unless figures=False; an existing one only with force=True). "
        "bound=False skips the open-loop bound. Bad input raises ValueError with the CLI's "
        "message.");
  m.def("designs", &toolbox::DesignPresetNames, "Names of the built-in designs");
}

}  // namespace kinetune::python

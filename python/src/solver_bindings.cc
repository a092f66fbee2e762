// kinetune.solvers, kinetune.solver_options, kinetune.minimize and kinetune.Summary: every
// registered solver (the paper's metaheuristics, ceres, ipopt, pagmo_*) on a TrackingProblem
// or on any Python object that looks like a problem (python_problem.h).

#include <optional>
#include <string>

#include <pybind11/stl.h>

#include "arrays.h"
#include "bindings.h"
#include "interrupt_observer.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/solvers/solver.h"
#include "python_problem.h"
#include "tracking_problem_handle.h"

namespace py = pybind11;

namespace kinetune::python {

namespace {

py::object ToPython(const solvers::OptionValue& value) {
  if (const bool* b = std::get_if<bool>(&value)) return py::bool_(*b);
  if (const double* d = std::get_if<double>(&value)) return py::float_(*d);
  return py::str(std::get<std::string>(value));
}

solvers::OptionMap OptionsFromPython(py::handle options) {
  solvers::OptionMap map;
  if (options.is_none()) return map;
  if (!py::isinstance<py::dict>(options)) {
    throw py::type_error("options must be a dict of option names to values; got " +
                         py::repr(options).cast<std::string>());
  }
  for (auto [key, value] : options.cast<py::dict>()) {
    if (!py::isinstance<py::str>(key)) {
      throw py::type_error("options: keys must be strings, not " +
                           py::repr(key).cast<std::string>());
    }
    const std::string name = key.cast<std::string>();
    // NumPy scalars become Python numbers first; bool before int (Python's bool is an int).
    py::object v = py::reinterpret_borrow<py::object>(value);
    if (py::hasattr(v, "dtype") && py::hasattr(v, "item")) v = v.attr("item")();
    if (py::isinstance<py::bool_>(v)) {
      map[name] = v.cast<bool>();
    } else if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v)) {
      map[name] = v.cast<double>();
    } else if (py::isinstance<py::str>(v)) {
      map[name] = v.cast<std::string>();
    } else {
      throw py::type_error("options['" + name + "']: a " +
                           py::str(v.get_type().attr("__name__")).cast<std::string>() +
                           " is not an option value (bool, number or str)");
    }
  }
  return map;
}

solvers::Start StartFromPython(py::handle x0, int dimension) {
  if (x0.is_none()) return solvers::Start::Sample();
  const InputArray a = InputArray::ensure(x0);
  if (!a) throw py::error_already_set();
  if (a.ndim() == 1) {
    const std::span<const double> v = VectorView(a, dimension, "x0");
    return solvers::Start::Point({v.begin(), v.end()});
  }
  if (a.ndim() == 2 && a.shape(1) == dimension) {
    std::vector<std::vector<double>> points;
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      points.emplace_back(a.data() + i * dimension, a.data() + (i + 1) * dimension);
    }
    return solvers::Start::Population(std::move(points));
  }
  throw py::value_error("x0: expected a point (" + std::to_string(dimension) +
                        " numbers) or a population (one point per row); got shape " +
                        ShapeText(a));
}

bool IsInvalidInput(solvers::TerminationReason reason) {
  return reason == solvers::TerminationReason::kInvalidOptions ||
         reason == solvers::TerminationReason::kInvalidProblem ||
         reason == solvers::TerminationReason::kInvalidStart;
}

solvers::Summary Minimize(py::object problem, const std::string& solver_name, py::object options,
                          std::optional<std::int64_t> seed, std::optional<std::int64_t> budget,
                          py::object x0) {
  solvers::OptionMap map = OptionsFromPython(options);
  for (const char* key : {"seed", "max_evaluations"}) {
    if (map.count(key)) {
      throw py::value_error(std::string("options: give '") + key + "' as minimize(..., " +
                            (std::string(key) == "seed" ? "seed" : "budget") + "=...)");
    }
  }
  if (seed) {
    if (*seed < 0) throw py::value_error("seed = " + std::to_string(*seed) + "; must be >= 0");
    map["seed"] = static_cast<double>(*seed);
  }
  if (budget) {
    if (*budget < 0) {
      throw py::value_error("budget = " + std::to_string(*budget) +
                            "; must be >= 0 (objective evaluations, 0 = no limit)");
    }
    map["max_evaluations"] = static_cast<double>(*budget);
  }

  std::shared_ptr<const solvers::Problem> native;
  std::unique_ptr<PythonProblem> python_problem;
  const solvers::Problem* target = nullptr;
  if (py::isinstance<TrackingProblemHandle>(problem)) {
    const TrackingProblemHandle& handle = problem.cast<const TrackingProblemHandle&>();
    handle.RequireModel("minimize");
    native = handle.problem;
    target = native.get();
  } else {
    python_problem = std::make_unique<PythonProblem>(problem);
    target = python_problem.get();
    // Python evaluates one call at a time (the GIL) however many threads ask; a thread pool
    // would only add switching. An explicit "parallel" is honoured (and stays correct).
    if (!map.count("parallel")) map["parallel"] = false;
  }

  std::string error;
  const std::unique_ptr<solvers::Solver> solver = solvers::MakeSolver(solver_name, map, &error);
  if (!solver) throw py::value_error(error);
  const solvers::Start start = StartFromPython(x0, target->Dimension());

  InterruptObserver interrupt;
  solvers::Observer* observers[] = {&interrupt};
  solvers::Summary summary;
  {
    py::gil_scoped_release release;
    summary = solver->Minimize(*target, start, observers);
  }
  if (python_problem) python_problem->RethrowPythonError();
  interrupt.RethrowInterrupt();
  if (IsInvalidInput(summary.termination)) throw py::value_error(summary.message);
  return summary;
}

py::dict HistoryDict(const solvers::Summary& s) {
  const py::ssize_t n = static_cast<py::ssize_t>(s.history.size());
  py::array_t<int> iteration(n);
  py::array_t<std::int64_t> evaluations(n);
  py::array_t<double> best_f(n), elapsed_s(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    iteration.mutable_at(i) = s.history[i].iteration;
    evaluations.mutable_at(i) = s.history[i].evaluations;
    best_f.mutable_at(i) = s.history[i].best_f;
    elapsed_s.mutable_at(i) = s.history[i].elapsed_s;
  }
  return py::dict(py::arg("iteration") = iteration, py::arg("evaluations") = evaluations,
                  py::arg("best_f") = best_f, py::arg("elapsed_s") = elapsed_s);
}

}  // namespace

void BindSolvers(py::module_& m) {
  using solvers::Summary;
  py::class_<Summary>(m, "Summary", "What a solver run returns: the best point and its story")
      .def_property_readonly(
          "x", [](const Summary& s) { return ToArray(s.best_x); }, "The best point ever evaluated")
      .def_property_readonly(
          "J", [](const Summary& s) { return s.best_f; }, "Its objective value")
      .def_readonly("evaluations", &Summary::evaluations,
                    "Objective evaluations made, counted by the framework")
      .def_property_readonly(
          "termination",
          [](const Summary& s) {
            return std::string(solvers::TerminationReasonName(s.termination));
          },
          "Why the run ended: 'budget_exhausted', 'max_iterations', 'converged', ...")
      .def_readonly("message", &Summary::message)
      .def_property_readonly("history", &HistoryDict,
                             "Best-so-far after every iteration, as arrays: iteration, "
                             "evaluations, best_f, elapsed_s (iteration 0: the initial "
                             "population)")
      .def_property_readonly("ok", &Summary::Ok,
                             "The run happened and produced a finite best point")
      .def_readonly("solver", &Summary::solver)
      .def_readonly("problem", &Summary::problem)
      .def_readonly("dimension", &Summary::dimension)
      .def_readonly("seed", &Summary::seed)
      .def_readonly("threads", &Summary::threads)
      .def_readonly("iterations", &Summary::iterations)
      .def_readonly("max_evaluations", &Summary::max_evaluations)
      .def_readonly("initial_J", &Summary::initial_f)
      .def_readonly("wall_time_s", &Summary::wall_time_s)
      .def_readonly("counters", &Summary::counters)
      .def_readonly("stages", &Summary::stages, "Summaries of a composite solver's stages")
      .def_property_readonly(
          "population",
          [](const Summary& s) {
            const py::ssize_t rows = static_cast<py::ssize_t>(s.population.size());
            const py::ssize_t n = rows ? static_cast<py::ssize_t>(s.population[0].size()) : 0;
            py::array_t<double> a({rows, n});
            for (py::ssize_t i = 0; i < rows; ++i) {
              std::copy(s.population[i].begin(), s.population[i].end(), a.mutable_data(i, 0));
            }
            return a;
          },
          "The final population, best first (one point per row)")
      .def_property_readonly("population_J",
                             [](const Summary& s) { return ToArray(s.population_f); })
      .def("brief_report", &Summary::BriefReport)
      .def("full_report", &Summary::FullReport)
      .def("__repr__",
           [](const Summary& s) { return "kinetune.Summary(" + s.BriefReport() + ")"; });

  m.def("solvers", &solvers::SolverNames, "Names of the registered solvers");
  m.def("solver_presets", &solvers::PresetNames,
        "Names of the option presets ('paper', 'kinetune'): options={'preset': ...}");
  m.def(
      "solver_options",
      [](const std::string& name) {
        std::string error;
        if (!solvers::MakeSolver(name, {}, &error)) throw py::value_error(error);
        py::list docs;
        for (const solvers::OptionDoc& d : solvers::SolverOptionDocs(name)) {
          docs.append(py::dict(py::arg("name") = d.name, py::arg("doc") = d.doc,
                               py::arg("default") = ToPython(d.default_value)));
        }
        return docs;
      },
      py::arg("solver"), "The options a solver accepts: name, doc and default (paper preset)");
  m.def("minimize", &Minimize, py::arg("problem"), py::arg("solver") = "cfa_abc",
        py::arg("options") = py::none(), py::arg("seed") = 1, py::arg("budget") = py::none(),
        py::arg("x0") = py::none(),
        "Minimises `problem` (a TrackingProblem, or any object with `dimension`, `bounds` = "
        "(lower, upper) and `evaluate(x)`; optionally `evaluate_with_gradient(x)` and, for "
        "ceres, `residuals(x)` and `residuals_jacobian(x)`) with a registered solver. options: "
        "the solver's options (kinetune.solver_options(solver)); seed and budget (objective "
        "evaluations) are given here; x0: a start point or population (rows). Invalid options, "
        "bounds or start raise ValueError; an exception in a Python objective is raised "
        "again; Ctrl-C stops at the end of the iteration and raises KeyboardInterrupt.");
}

}  // namespace kinetune::python

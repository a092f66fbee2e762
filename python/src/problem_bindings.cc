// kinetune.TrackingProblem: J of a closed-loop rollout (eq. 38; the weighted mean over several
// cases), its exact gradient, residuals and batches, on NumPy arrays. The GIL is released while
// the C++ code runs, so Python threads evaluate in parallel (Evaluate is const and
// thread-safe).

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "arrays.h"
#include "bindings.h"
#include "json_bridge.h"
#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/design/design_output.h"
#include "kinetune/toolbox/problem/rollout_speed.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "python_cases.h"
#include "tracking_problem_handle.h"
#ifdef KINETUNE_WITH_MUJOCO
#include "kinetune/toolbox/plant/case_plant.h"
#include "kinetune/toolbox/plant/plant_rollout.h"
#endif

namespace py = pybind11;

namespace kinetune::python {

namespace {

// The cases' plants (one per case, built now: a bad plant is a ValueError here) and the
// rollout on them, as `kinetune evaluate --plant` runs it.
void AttachPlant(TrackingProblemHandle* h, const std::string& plant) {
#ifdef KINETUNE_WITH_MUJOCO
  const toolbox::PlantConfig config = toolbox::LoadPlantConfig(plant);
  auto plants = std::make_shared<std::vector<toolbox::MujocoPlant>>();
  for (const toolbox::WeightedCase& c : h->cases) {
    plants->push_back(toolbox::MakeCasePlant(c.config, config));
  }
  h->plant = config.name;
  h->on_plant = [plants, problem = h->problem](std::size_t i, std::span<const double> x) {
    const toolbox::TrackingCase& c = problem->cases()[i];
    const auto session = (*plants)[i].NewSession();
    const toolbox::PlantMetrics m = toolbox::ComputePlantMetrics(*c.loop, x, *session, c.terms);
    nlohmann::json metrics = toolbox::MetricsJson(m.tracking);
    const auto number = [](double v) {
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    };
    metrics["torque_saturated_fraction"] = number(m.torque_saturated_fraction);
    metrics["max_slip_mps"] = number(m.max_slip_mps);
    metrics["max_mean_torque_nm"] = number(m.max_mean_torque_nm);
    metrics["physics_ok"] = m.ok;
    return PlantCaseRun{m.tracking.J, m.tracking.objective, std::move(metrics)};
  };
#else
  (void)h;
  (void)plant;
  throw py::value_error("plant: this kinetune was built without MuJoCo");
#endif
}

TrackingProblemHandle MakeHandle(py::handle case_or_cases, std::optional<std::string> integrator,
                                 double wheel_speed_constraint_mps,
                                 double wheel_acceleration_constraint_mps2,
                                 std::optional<std::string> plant) {
  if (plant && integrator) {
    throw py::value_error("integrator and plant: the plant replaces the integrator");
  }
  if (plant && (wheel_speed_constraint_mps > 0 || wheel_acceleration_constraint_mps2 > 0)) {
    throw py::value_error("plant and wheel_*_constraint: constraints are for the solvers, and "
                          "a problem on the plant is evaluated only");
  }
  TrackingProblemHandle h;
  h.cases = CasesFromPython(case_or_cases);
  // As designs build it: one closed loop (and objective terms) per case, the objective their
  // weighted mean.
  std::vector<toolbox::TrackingCase> tracking;
  for (toolbox::WeightedCase& c : h.cases) {
    if (integrator) c.config.integrator = *integrator;
    tracking.push_back(toolbox::MakeTrackingCase(c.config, c.weight));
  }
  toolbox::TrackingProblemOptions options;
  options.wheel_speed_constraint_mps = wheel_speed_constraint_mps;
  options.wheel_acceleration_constraint_mps2 = wheel_acceleration_constraint_mps2;
  h.problem = std::make_shared<const toolbox::TrackingProblem>(std::move(tracking), options);
  if (plant) {
    try {
      AttachPlant(&h, *plant);
    } catch (const toolbox::ConfigError& e) {
      throw py::value_error(e.what());
    }
  }
  return h;
}

// The objective on the plant: the cases' weighted mean, in TrackingProblem's order; +inf
// where a rollout is not finite (the physics failed or the robot left), as evaluate's.
double EvaluateOnPlant(const TrackingProblemHandle& h, std::span<const double> x) {
  double sum = 0, weights = 0;
  for (std::size_t i = 0; i < h.cases.size(); ++i) {
    sum += h.cases[i].weight * h.on_plant(i, x).objective;
    weights += h.cases[i].weight;
  }
  const double objective = sum / weights;
  return std::isfinite(objective) ? objective : std::numeric_limits<double>::infinity();
}

void RequireGradient(const TrackingProblemHandle& h) {
  h.RequireModel("this method");
  const toolbox::TrackingProblem& p = *h.problem;
  if (!p.HasGradient()) {
    throw py::value_error("problem '" + p.Name() + "' has no exact derivatives: " +
                          p.GradientUnsupportedReason());
  }
}

}  // namespace

void TrackingProblemHandle::RequireModel(const char* method) const {
  if (plant.empty()) return;
  throw py::value_error(std::string(method) + ": a TrackingProblem on the plant '" + plant +
                        "' offers evaluate and metrics only (the plant has no derivatives, "
                        "residuals or batches; build it without plant= to optimise)");
}

void BindProblems(py::module_& m) {
  using Handle = TrackingProblemHandle;
  py::class_<Handle>(m, "TrackingProblem",
                     "The objective of a closed-loop rollout (the tracking error J of paper eq. "
                     "38, plus the case's optional objective terms) as a function of the "
                     "controller's parameter vector x.")
      .def(py::init(&MakeHandle), py::arg("case_or_cases"), py::kw_only(),
           py::arg("integrator") = py::none(), py::arg("wheel_speed_constraint_mps") = 0.0,
           py::arg("wheel_acceleration_constraint_mps2") = 0.0, py::arg("plant") = py::none(),
           "case_or_cases: a case (kinetune.Case, preset name, case file or dict), or a list "
           "of cases or (case, weight) pairs: the objective is then the weighted mean of "
           "theirs. integrator overrides every case's; wheel_speed_constraint_mps > 0 adds the "
           "constraints |VR[k]|, |VL[k]| <= it on the commanded wheel speeds, and "
           "wheel_acceleration_constraint_mps2 > 0 bounds their rate of change (both enforced "
           "by ipopt). plant: \"mujoco\", \"mujoco-stiff\", a plant JSON or MJCF file: "
           "evaluate and metrics run on the MuJoCo physics plant, as `kinetune evaluate "
           "--plant` (about 0.4 s a paper case); the derivative, residual, constraint and "
           "batch methods and the solvers refuse it (ValueError).")
      .def_property_readonly("name", [](const Handle& h) { return h.problem->Name(); })
      .def_property_readonly("dimension", [](const Handle& h) { return h.problem->Dimension(); })
      .def_property_readonly(
          "bounds",
          [](const Handle& h) {
            const solvers::Bounds b = h.problem->GetBounds();
            return py::make_tuple(ToArray(b.lower), ToArray(b.upper));
          },
          "(lower, upper): the box the solvers search")
      .def_property_readonly("cases",
                             [](const Handle& h) {
                               py::list cases;
                               for (const auto& c : h.cases) cases.append(c.config);
                               return cases;
                             })
      .def_property_readonly("weights",
                             [](const Handle& h) {
                               std::vector<double> w;
                               for (const auto& c : h.cases) w.push_back(c.weight);
                               return ToArray(w);
                             })
      .def_property_readonly("has_gradient",
                             [](const Handle& h) {
                               return h.plant.empty() && h.problem->HasGradient();
                             })
      .def_property_readonly("plant",
                             [](const Handle& h) -> py::object {
                               if (h.plant.empty()) return py::none();
                               return py::str(h.plant);
                             })
      .def_property_readonly("num_residuals",
                             [](const Handle& h) { return h.problem->NumResiduals(); })
      .def_property_readonly("num_constraints",
                             [](const Handle& h) { return h.problem->NumConstraints(); })
      .def(
          "evaluate",
          [](const Handle& h, py::handle x) {
            const InputArray a = AsInputArray(x);
            const std::span<const double> v = VectorView(a, h.problem->Dimension(), "x");
            py::gil_scoped_release release;
            if (h.on_plant) return EvaluateOnPlant(h, v);
            return h.problem->Evaluate(v);
          },
          py::arg("x"),
          "The objective at x: J (eq. 38) plus the case's objective terms, if it sets any "
          "(none in the paper's cases); +inf where the rollout diverges or x is not finite. "
          "What `kinetune evaluate` prints as \"objective\" (= \"J\" without terms), to the "
          "last bit.")
      .def(
          "evaluate_with_gradient",
          [](const Handle& h, py::handle x) {
            RequireGradient(h);
            const InputArray a = AsInputArray(x);
            const std::span<const double> v = VectorView(a, h.problem->Dimension(), "x");
            py::array_t<double> gradient(h.problem->Dimension());
            const std::span<double> g = MutableView(gradient);
            double J = 0;
            {
              py::gil_scoped_release release;
              J = h.problem->EvaluateWithGradient(v, g);
            }
            return py::make_tuple(J, gradient);
          },
          py::arg("x"),
          "(objective, its exact gradient): the same objective as evaluate(x), bit for bit")
      .def(
          "residuals",
          [](const Handle& h, const InputArray& x, bool jacobian) -> py::object {
            RequireGradient(h);
            const std::span<const double> v = VectorView(x, h.problem->Dimension(), "x");
            const py::ssize_t rows = h.problem->NumResiduals();
            const py::ssize_t n = h.problem->Dimension();
            py::array_t<double> r(rows);
            py::array_t<double> jac =
                jacobian ? py::array_t<double>({rows, n}) : py::array_t<double>();
            const std::span<double> rv = MutableView(r);
            const std::span<double> jv = jacobian ? MutableView(jac) : std::span<double>{};
            {
              py::gil_scoped_release release;
              h.problem->EvaluateResiduals(v, rv, jv);
            }
            if (jacobian) return py::make_tuple(r, jac);
            return r;
          },
          py::arg("x"), py::arg("jacobian") = false,
          "Residuals r (3N per case, 2N more per objective term; sum r**2 = the objective "
          "up to rounding), and with jacobian=True "
          "(r, dr/dx) with dr/dx of shape (num_residuals, dimension). Entries are +inf (and "
          "the Jacobian zero) where the rollout is not finite.")
      .def(
          "constraints",
          [](const Handle& h, const InputArray& x, bool jacobian) -> py::object {
            h.RequireModel("constraints");
            const std::span<const double> v = VectorView(x, h.problem->Dimension(), "x");
            const py::ssize_t rows = h.problem->NumConstraints();
            const py::ssize_t n = h.problem->Dimension();
            if (rows == 0) {
              throw py::value_error("problem '" + h.problem->Name() +
                                    "' has no constraints; set wheel_speed_constraint_mps");
            }
            py::array_t<double> c(rows);
            py::array_t<double> jac =
                jacobian ? py::array_t<double>({rows, n}) : py::array_t<double>();
            const std::span<double> cv = MutableView(c);
            const std::span<double> jv = jacobian ? MutableView(jac) : std::span<double>{};
            {
              py::gil_scoped_release release;
              h.problem->EvaluateConstraints(v, cv, jv);
            }
            if (jacobian) return py::make_tuple(c, jac);
            return c;
          },
          py::arg("x"), py::arg("jacobian") = false,
          "The constrained quantities of every case, in the toolbox's order (commanded wheel "
          "speeds VR[0], VL[0], VR[1], ...; see TrackingProblemOptions), and their Jacobian")
      .def(
          "evaluate_batch",
          [](const Handle& h, const InputArray& X, bool simd) {
            h.RequireModel("evaluate_batch");
            const py::ssize_t n = h.problem->Dimension();
            if (X.ndim() != 2 || X.shape(1) != n) {
              throw py::value_error("X: expected a 2-D array with " + std::to_string(n) +
                                    " columns (one candidate per row); got shape " +
                                    ShapeText(X));
            }
            const py::ssize_t rows = X.shape(0);
            py::array_t<double> J(rows);
            double* out = J.mutable_data();
            const double* data = X.data();
            {
              // The rows in SIMD lanes (TrackingProblem::EvaluateBatch), or one by one: the
              // same numbers as evaluate(X[i]) each, bit for bit, either way.
              py::gil_scoped_release release;
              std::vector<const double*> rows_of_x(static_cast<std::size_t>(rows));
              for (py::ssize_t i = 0; i < rows; ++i) rows_of_x[i] = data + i * n;
              const std::span<double> values(out, static_cast<std::size_t>(rows));
              if (simd) {
                h.problem->EvaluateBatch(rows_of_x, values);
              } else {
                h.problem->solvers::Problem::EvaluateBatch(rows_of_x, values);  // the plain loop
              }
            }
            return J;
          },
          py::arg("X"), py::arg("simd") = true,
          "J of every row of X (shape (m, dimension)) as an array of m values; simd=False "
          "evaluates the rows one by one (the same numbers, more slowly)")
      .def(
          "metrics",
          [](const Handle& h, const InputArray& x) -> py::object {
            const std::span<const double> v = VectorView(x, h.problem->Dimension(), "x");
            const auto& cases = h.problem->cases();
            auto one = [&](std::size_t i) {
              nlohmann::json metrics;
              {
                py::gil_scoped_release release;
                metrics = h.on_plant ? h.on_plant(i, v).metrics
                                     : toolbox::MetricsJson(toolbox::ComputeMetrics(
                                           *cases[i].loop, v, cases[i].terms));
              }
              return ToPython(metrics);
            };
            if (cases.size() == 1) return one(0);
            py::list list;
            for (std::size_t i = 0; i < cases.size(); ++i) {
              list.append(py::dict(py::arg("name") = cases[i].name,
                                   py::arg("weight") = cases[i].weight,
                                   py::arg("metrics") = one(i)));
            }
            return list;
          },
          py::arg("x"),
          "J and the side metrics of the rollout (as `kinetune evaluate` reports them; "
          "non-finite values as None; on a plant its torque saturation and slip too); a list "
          "of {name, weight, metrics} for several cases")
      .def("__repr__", [](const Handle& h) {
        return "kinetune.TrackingProblem('" + h.problem->Name() + "', dimension=" +
               std::to_string(h.problem->Dimension()) +
               (h.plant.empty() ? std::string() : ", plant='" + h.plant + "'") + ")";
      });

  m.def(
      "bench",
      [](py::handle case_value, std::vector<int> batch, int repetitions) {
        toolbox::RolloutSpeedOptions options;
        options.batch_sizes = std::move(batch);
        options.repetitions = repetitions;
        const toolbox::CaseConfig config = CaseFromPython(case_value);
        nlohmann::json out;
        {
          py::gil_scoped_release release;
          out = toolbox::MeasureRolloutSpeed(config, options);
        }
        return ToPython(out);
      },
      py::arg("case") = "paper-circle", py::arg("batch") = std::vector<int>{8, 16, 32},
      py::arg("repetitions") = 7,
      "How fast this machine rolls out the case, single and batched (as `kinetune bench` "
      "prints it): {'single': {'ns_per_step'}, 'batch': [{'size', "
      "'ns_per_step_per_candidate', 'speedup'}, ...], 'isa', 'lanes', ...}");
}

}  // namespace kinetune::python

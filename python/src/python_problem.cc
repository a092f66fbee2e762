#include "python_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "arrays.h"

namespace py = pybind11;

namespace kinetune::python {

namespace {

std::string TypeName(py::handle value) {
  return py::str(value.get_type().attr("__name__")).cast<std::string>();
}

// An attribute that may be a plain value or a method returning it.
py::object ValueOf(py::handle object, const char* name) {
  py::object value = object.attr(name);
  return PyCallable_Check(value.ptr()) ? value() : value;
}

py::object OptionalMethod(py::handle object, const char* name) {
  if (!py::hasattr(object, name)) return py::none();
  py::object method = object.attr(name);
  if (!PyCallable_Check(method.ptr())) {
    throw py::type_error("problem." + std::string(name) + " must be a method, not a " +
                         TypeName(method));
  }
  return method;
}

std::vector<double> BoundVector(py::handle value, int dimension, const char* which) {
  const InputArray a = InputArray::ensure(value);
  if (!a || a.ndim() != 1 || a.shape(0) != dimension) {
    if (!a) PyErr_Clear();
    throw py::value_error("problem.bounds: " + std::string(which) + " must be an array of " +
                          std::to_string(dimension) + " numbers (the dimension); got " +
                          py::repr(value).cast<std::string>());
  }
  return {a.data(), a.data() + dimension};
}

}  // namespace

PythonProblem::PythonProblem(py::object object) : object_(std::move(object)) {
  for (const char* required : {"dimension", "bounds", "evaluate"}) {
    if (!py::hasattr(object_, required)) {
      throw py::type_error("a problem needs `dimension`, `bounds` and `evaluate(x)`; a " +
                           TypeName(object_) + " has no `" + required + "`");
    }
  }
  name_ = py::hasattr(object_, "name") && py::isinstance<py::str>(object_.attr("name"))
              ? object_.attr("name").cast<std::string>()
              : TypeName(object_);
  const py::object dimension = ValueOf(object_, "dimension");
  if (!py::isinstance<py::int_>(dimension) || dimension.cast<long long>() < 1 ||
      dimension.cast<long long>() > std::numeric_limits<int>::max()) {
    throw py::value_error("problem.dimension must be a positive int; got " +
                          py::repr(dimension).cast<std::string>());
  }
  dimension_ = dimension.cast<int>();
  const py::object bounds = ValueOf(object_, "bounds");
  if (!py::isinstance<py::sequence>(bounds) || py::len(bounds) != 2) {
    throw py::value_error("problem.bounds must be a pair (lower, upper) of arrays; got " +
                          py::repr(bounds).cast<std::string>());
  }
  bounds_.lower = BoundVector(bounds[py::int_(0)], dimension_, "lower");
  bounds_.upper = BoundVector(bounds[py::int_(1)], dimension_, "upper");
  std::string why;
  if (!bounds_.IsValid(&why)) throw py::value_error("problem.bounds: " + why);

  evaluate_ = OptionalMethod(object_, "evaluate");
  evaluate_with_gradient_ = OptionalMethod(object_, "evaluate_with_gradient");
  residuals_ = OptionalMethod(object_, "residuals");
  residuals_jacobian_ = OptionalMethod(object_, "residuals_jacobian");
  if (!residuals_.is_none()) {
    // The number of residuals, from one call at the centre of the box.
    std::vector<double> centre(dimension_);
    for (int i = 0; i < dimension_; ++i) {
      centre[i] = 0.5 * (bounds_.lower[i] + bounds_.upper[i]);
    }
    const py::object r = residuals_(ToArray(centre));
    num_residuals_ = static_cast<int>(py::len(r));
    if (num_residuals_ < 1) {
      throw py::value_error("problem.residuals(x) must return at least one residual");
    }
  }
}

PythonProblem::~PythonProblem() = default;

void PythonProblem::Fail(py::error_already_set& error) const {
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (!error_) error_.emplace(error);
  }
  throw std::runtime_error(error.what());
}

void PythonProblem::RethrowPythonError() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  if (error_) {
    error_->restore();
    error_.reset();
    throw py::error_already_set();
  }
}

double PythonProblem::CallEvaluate(std::span<const double> x) const {
  try {
    const py::object f = evaluate_(ToArray(x));
    if (!PyNumber_Check(f.ptr())) {
      PyErr_SetString(PyExc_TypeError, (name_ + ".evaluate(x) returned a " + TypeName(f) +
                                        "; expected a float").c_str());
      throw py::error_already_set();
    }
    return f.cast<double>();
  } catch (py::error_already_set& e) {
    Fail(e);
  }
}

void PythonProblem::CallResiduals(std::span<const double> x, std::span<double> residuals) const {
  try {
    const py::object r = residuals_(ToArray(x));
    const InputArray a = InputArray::ensure(r);
    if (!a || a.ndim() != 1 || a.shape(0) != num_residuals_) {
      if (!a) PyErr_Clear();
      PyErr_SetString(PyExc_ValueError,
                      (name_ + ".residuals(x) returned " + py::repr(r).cast<std::string>() +
                       "; expected an array of " + std::to_string(num_residuals_) + " numbers")
                          .c_str());
      throw py::error_already_set();
    }
    std::copy(a.data(), a.data() + num_residuals_, residuals.begin());
  } catch (py::error_already_set& e) {
    Fail(e);
  }
}

std::pair<double, double> PythonProblem::Steps(std::span<const double> x, int i) const {
  // cbrt(machine epsilon), scaled: the step that balances truncation and rounding errors of a
  // central difference. Shortened on a side where the box ends (one-sided there).
  const double h = 6.0555e-6 * std::max(1.0, std::abs(x[i]));
  return {std::clamp(x[i] - bounds_.lower[i], 0.0, h), std::clamp(bounds_.upper[i] - x[i], 0.0, h)};
}

double PythonProblem::Evaluate(std::span<const double> x) const {
  py::gil_scoped_acquire gil;
  return CallEvaluate(x);
}

double PythonProblem::EvaluateWithGradient(std::span<const double> x,
                                           std::span<double> gradient) const {
  py::gil_scoped_acquire gil;
  double f = 0;
  if (!evaluate_with_gradient_.is_none()) {
    try {
      const py::object result = evaluate_with_gradient_(ToArray(x));
      if (!py::isinstance<py::tuple>(result) || py::len(result) != 2) {
        PyErr_SetString(PyExc_TypeError, (name_ + ".evaluate_with_gradient(x) must return a "
                                          "tuple (f, gradient)").c_str());
        throw py::error_already_set();
      }
      const py::tuple pair = result.cast<py::tuple>();
      f = pair[0].cast<double>();
      const InputArray g = InputArray::ensure(pair[1]);
      if (!g || g.ndim() != 1 || g.shape(0) != dimension_) {
        if (!g) PyErr_Clear();
        PyErr_SetString(PyExc_ValueError,
                        (name_ + ".evaluate_with_gradient(x): the gradient must be an array of " +
                         std::to_string(dimension_) + " numbers").c_str());
        throw py::error_already_set();
      }
      std::copy(g.data(), g.data() + dimension_, gradient.begin());
    } catch (py::error_already_set& e) {
      Fail(e);
    }
  } else {
    f = CallEvaluate(x);
    std::vector<double> probe(x.begin(), x.end());
    for (int i = 0; i < dimension_; ++i) {
      const auto [h_minus, h_plus] = Steps(x, i);
      if (h_minus + h_plus == 0.0) {
        gradient[i] = 0.0;
        continue;
      }
      probe[i] = x[i] + h_plus;
      const double f_plus = h_plus > 0 ? CallEvaluate(probe) : f;
      probe[i] = x[i] - h_minus;
      const double f_minus = h_minus > 0 ? CallEvaluate(probe) : f;
      probe[i] = x[i];
      gradient[i] = (f_plus - f_minus) / (h_minus + h_plus);
    }
  }
  // The framework's convention: an undefined objective is +inf, with a zero gradient.
  const bool finite = std::isfinite(f) && std::all_of(gradient.begin(), gradient.end(),
                                                      [](double v) { return std::isfinite(v); });
  if (!finite) {
    std::fill(gradient.begin(), gradient.end(), 0.0);
    return std::numeric_limits<double>::infinity();
  }
  return f;
}

bool PythonProblem::EvaluateResiduals(std::span<const double> x, std::span<double> residuals,
                                      std::span<double> jacobian) const {
  py::gil_scoped_acquire gil;
  CallResiduals(x, residuals);
  const int m = num_residuals_;
  const int n = dimension_;
  if (!jacobian.empty()) {
    if (!residuals_jacobian_.is_none()) {
      try {
        const py::object result = residuals_jacobian_(ToArray(x));
        const InputArray a = InputArray::ensure(result);
        if (!a || a.ndim() != 2 || a.shape(0) != m || a.shape(1) != n) {
          if (!a) PyErr_Clear();
          PyErr_SetString(PyExc_ValueError,
                          (name_ + ".residuals_jacobian(x) must return an array of shape (" +
                           std::to_string(m) + ", " + std::to_string(n) + ")").c_str());
          throw py::error_already_set();
        }
        std::copy(a.data(), a.data() + static_cast<std::size_t>(m) * n, jacobian.begin());
      } catch (py::error_already_set& e) {
        Fail(e);
      }
    } else {
      std::vector<double> probe(x.begin(), x.end());
      std::vector<double> r_plus(m), r_minus(m);
      for (int i = 0; i < n; ++i) {
        const auto [h_minus, h_plus] = Steps(x, i);
        probe[i] = x[i] + h_plus;
        CallResiduals(probe, r_plus);
        probe[i] = x[i] - h_minus;
        CallResiduals(probe, r_minus);
        probe[i] = x[i];
        const double span = h_minus + h_plus;
        for (int k = 0; k < m; ++k) {
          jacobian[static_cast<std::size_t>(k) * n + i] =
              span > 0 ? (r_plus[k] - r_minus[k]) / span : 0.0;
        }
      }
    }
  }
  const auto finite = [](double v) { return std::isfinite(v); };
  return std::all_of(residuals.begin(), residuals.end(), finite) &&
         std::all_of(jacobian.begin(), jacobian.end(), finite);
}

}  // namespace kinetune::python

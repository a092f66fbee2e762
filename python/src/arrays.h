#pragma once
// NumPy arrays in and out. An argument that already is a C-contiguous float64 array is used in
// place (forcecast copies anything else once); results are written straight into new arrays.

#include <span>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace kinetune::python {

using InputArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

inline std::string ShapeText(const InputArray& a) {
  std::string text = "(";
  for (pybind11::ssize_t i = 0; i < a.ndim(); ++i) {
    text += (i ? ", " : "") + std::to_string(a.shape(i));
  }
  return text + (a.ndim() == 1 ? ",)" : ")");
}

/// `value` as an InputArray: itself when it already is one (a type check and a reference, no
/// conversion call: this is most of a call's overhead for a rollout of ~15 us), else converted.
inline InputArray AsInputArray(pybind11::handle value) {
  if (pybind11::isinstance<InputArray>(value))
    return pybind11::reinterpret_borrow<InputArray>(value);
  InputArray a = InputArray::ensure(value);
  if (!a) throw pybind11::error_already_set();
  return a;
}

/// The entries of a 1-D array of `size` numbers; ValueError naming `what` otherwise.
inline std::span<const double> VectorView(const InputArray& a, int size, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != size) {
    throw pybind11::value_error(std::string(what) + ": expected a 1-D array of " +
                                std::to_string(size) + " numbers; got shape " + ShapeText(a));
  }
  return {a.data(), static_cast<std::size_t>(size)};
}

inline pybind11::array_t<double> ToArray(std::span<const double> values) {
  pybind11::array_t<double> a(static_cast<pybind11::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

inline std::span<double> MutableView(pybind11::array_t<double>& a) {
  return {a.mutable_data(), static_cast<std::size_t>(a.size())};
}

}  // namespace kinetune::python

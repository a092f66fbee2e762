#pragma once
// Python values <-> JSON, for configs given as dicts and for results given back as dicts.

#include <string>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

namespace kinetune::python {

/// A dict / list / tuple / str / bool / int / float / None tree (NumPy scalars and arrays
/// too, via tolist()) as JSON. `path` names the value in the ConfigError thrown for anything
/// else ("case.robot.r: a set is not a JSON value").
nlohmann::json ToJson(pybind11::handle value, const std::string& path);

/// JSON as plain Python values (dict, list, str, bool, int, float, None).
pybind11::object ToPython(const nlohmann::json& json);

}  // namespace kinetune::python

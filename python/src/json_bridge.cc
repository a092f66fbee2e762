#include "json_bridge.h"

#include <cstdint>

#include "kinetune/toolbox/io/config_error.h"

namespace py = pybind11;

namespace kinetune::python {

nlohmann::json ToJson(py::handle value, const std::string& path) {
  if (value.is_none()) return nullptr;
  // bool before int: Python's bool is an int.
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) {
    try {
      return value.cast<std::int64_t>();
    } catch (const py::cast_error&) {
      throw toolbox::ConfigError(path + ": the integer " + py::str(value).cast<std::string>() +
                                 " does not fit in 64 bits");
    }
  }
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json object = nlohmann::json::object();
    for (auto [key, item] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) {
        throw toolbox::ConfigError(path + ": keys must be strings, not " +
                                   py::repr(key).cast<std::string>());
      }
      const std::string name = key.cast<std::string>();
      object[name] = ToJson(item, path + "." + name);
    }
    return object;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json array = nlohmann::json::array();
    int i = 0;
    for (py::handle item : value) {
      array.push_back(ToJson(item, path + "[" + std::to_string(i++) + "]"));
    }
    return array;
  }
  // NumPy scalars and arrays become Python numbers and lists.
  if (py::hasattr(value, "tolist") && py::hasattr(value, "dtype")) {
    return ToJson(value.attr("tolist")(), path);
  }
  throw toolbox::ConfigError(path + ": a " +
                             py::str(value.get_type().attr("__name__")).cast<std::string>() +
                             " is not a JSON value (dict, list, str, number, bool or None)");
}

py::object ToPython(const nlohmann::json& json) {
  switch (json.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(json.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(json.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(json.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(json.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(json.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& item : json) list.append(ToPython(item));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [key, item] : json.items()) dict[py::str(key)] = ToPython(item);
      return dict;
    }
    default:  // binary, discarded: never produced by the toolbox
      return py::none();
  }
}

}  // namespace kinetune::python

// kinetune.simulate and kinetune.load_weights: what `kinetune simulate` writes, as arrays
// (with plant=..., what `kinetune simulate --plant` writes).

#include <charconv>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "arrays.h"
#include "bindings.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/io/weights_io.h"
#include "python_cases.h"
#include "time_series_arrays.h"
#ifdef KINETUNE_WITH_MUJOCO
#include "kinetune/toolbox/plant/case_plant.h"
#include "kinetune/toolbox/plant/plant_rollout.h"
#endif

namespace py = pybind11;

namespace kinetune::python {

namespace {

// The columns of a time series CSV (ToCsv's), read back from its text.
py::dict CsvArrays(const std::string& csv) {
  std::vector<std::string_view> lines;
  for (std::size_t begin = 0; begin < csv.size();) {
    const std::size_t end = csv.find('\n', begin);
    lines.emplace_back(csv.data() + begin, (end == std::string::npos ? csv.size() : end) - begin);
    begin = end == std::string::npos ? csv.size() : end + 1;
  }
  const auto split = [](std::string_view line) {
    std::vector<std::string_view> cells;
    for (std::size_t begin = 0;;) {
      const std::size_t end = line.find(',', begin);
      cells.push_back(line.substr(begin, end == std::string_view::npos ? line.npos : end - begin));
      if (end == std::string_view::npos) return cells;
      begin = end + 1;
    }
  };
  const std::vector<std::string_view> names = split(lines.at(0));
  const py::ssize_t rows = static_cast<py::ssize_t>(lines.size()) - 1;
  py::array_t<int> k(rows);
  std::vector<py::array_t<double>> columns;
  for (std::size_t c = 1; c < names.size(); ++c) columns.emplace_back(rows);
  for (py::ssize_t i = 0; i < rows; ++i) {
    const std::vector<std::string_view> cells = split(lines[i + 1]);
    if (cells.size() != names.size()) throw std::logic_error("time series CSV: ragged row");
    std::from_chars(cells[0].data(), cells[0].data() + cells[0].size(), k.mutable_at(i));
    for (std::size_t c = 1; c < cells.size(); ++c) {
      // %.17g round-trips, and from_chars reads it back exactly (and "nan", "inf");
      // an empty cell (the final row's controls) is NaN.
      double value = std::numeric_limits<double>::quiet_NaN();
      std::from_chars(cells[c].data(), cells[c].data() + cells[c].size(), value);
      columns[c - 1].mutable_at(i) = value;
    }
  }
  py::dict out;
  out[py::str(std::string(names[0]))] = k;
  for (std::size_t c = 1; c < names.size(); ++c) {
    out[py::str(std::string(names[c]))] = columns[c - 1];
  }
  return out;
}

}  // namespace

py::dict TimeSeriesArrays(const toolbox::TimeSeries& series, double dt_s) {
  return CsvArrays(toolbox::ToCsv(series, dt_s));
}

namespace {

py::dict Simulate(py::handle case_value, const InputArray& weights,
                  std::optional<std::string> integrator, std::optional<std::string> plant) {
  toolbox::CaseConfig config = CaseFromPython(case_value);
  if (integrator) config.integrator = *integrator;
  const auto loop = toolbox::BuildClosedLoop<double>(config);
  if (weights.ndim() != 1 || weights.shape(0) != loop->NumParameters()) {
    throw py::value_error("weights: expected a 1-D array of " +
                          std::to_string(loop->NumParameters()) + " numbers (the " +
                          std::string(loop->controller().Name()) + " controller of case '" +
                          config.name + "'); got shape " + ShapeText(weights));
  }
  const std::span<const double> w(weights.data(), static_cast<std::size_t>(weights.size()));
  if (plant) {
    if (integrator) {
      throw py::value_error("integrator and plant: the plant replaces the integrator");
    }
#ifdef KINETUNE_WITH_MUJOCO
    const toolbox::MujocoPlant made =
        toolbox::MakeCasePlant(config, toolbox::LoadPlantConfig(*plant));
    const auto session = made.NewSession();
    std::string csv;
    {
      py::gil_scoped_release release;
      csv = toolbox::ToCsv(toolbox::SimulateOnPlant(*loop, w, *session), config.timing.dt_s);
    }
    return CsvArrays(csv);
#else
    throw py::value_error("plant: this kinetune was built without MuJoCo");
#endif
  }
  toolbox::TimeSeries series;
  {
    py::gil_scoped_release release;
    series = toolbox::Simulate(*loop, w);
  }
  return TimeSeriesArrays(series, config.timing.dt_s);
}

}  // namespace

void BindSimulate(py::module_& m) {
  m.def("simulate", &Simulate, py::arg("case"), py::arg("weights"), py::kw_only(),
        py::arg("integrator") = py::none(), py::arg("plant") = py::none(),
        "The closed-loop rollout of `case` under controller parameters `weights`, as a dict of "
        "arrays: the columns of `kinetune simulate`'s CSV (k, t_s, x_m, ...), read back from "
        "the same text: N + 1 rows, the last the final pose, NaN where the CSV is empty. "
        "plant: run on the MuJoCo physics plant instead of the model, as `kinetune simulate "
        "--plant` (\"mujoco\", \"mujoco-stiff\", a plant JSON or MJCF file): the wheel "
        "columns are what the wheels made, and the plant's columns follow (torque_r_nm, ...).");
  m.def(
      "load_weights",
      [](const std::filesystem::path& path) {
        return ToArray(toolbox::LoadWeightsFile(path.string()));
      },
      py::arg("path"),
      "A weights file as `kinetune evaluate --weights` reads it (numbers, a JSON array, or a "
      "controller.json's \"weights\")");
}

}  // namespace kinetune::python

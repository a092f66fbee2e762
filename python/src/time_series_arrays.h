#pragma once
// A rollout's time series as a dict of NumPy arrays: the columns of the CSV that `kinetune
// simulate` writes, read back from the very text toolbox::ToCsv produces (so names, order and
// values can never drift from the CSV's). N + 1 rows: the last is the pose after the last
// step, whose other cells (empty in the CSV) are NaN; "k" is an int array.

#include <pybind11/pybind11.h>

#include "kinetune/toolbox/design/time_series.h"

namespace kinetune::python {

pybind11::dict TimeSeriesArrays(const toolbox::TimeSeries& series, double dt_s);

}  // namespace kinetune::python

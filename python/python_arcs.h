#pragma once

// (Python module) Runs and sweeps as Python objects: the hybrid arc as NumPy arrays with the
// CSV's columns, the event log as dicts, the summary as summary.json has it, a sweep's rows as
// sweep.csv's columns.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "hytrack/scenario/comparison.h"
#include "hytrack/scenario/sweep.h"

namespace hytrack::python {

/// A NumPy column.
pybind11::array_t<double> Column(const std::vector<double>& v);
/// A JSON value as the Python object json.loads gives.
pybind11::object FromJson(const nlohmann::json& j);
/// One law's run: {"controller", "arc": {t, j_r, j_x, r_q, r_v, q, v (N × n), u (N × m), lambda,
/// g_N, contact, mode, sliding_mode, e_euclid, d_eps, V}, "events": [...], "summary": its
/// summary.json entry}. Without a reference the arc has no j_r, r_q, r_v, e_euclid, d_eps, V,
/// as the CSV has none.
pybind11::dict RunToDict(const Scenario& scenario, const ControllerRun& run);
/// sweep.csv's columns (SweepCsvHeader), in its order: NumPy arrays for numbers, lists of str
/// for words.
pybind11::dict SweepColumns(const SweepGrid& grid, const std::vector<SweepRow>& rows);

}  // namespace hytrack::python

#pragma once

// (Python module) Runs as Python objects: the hybrid arc as NumPy arrays, the event log as
// dicts, the summary as summary.json has it.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "hytrack/scenario/comparison.h"
#include "hytrack/scenario/mechanical_scenario.h"

namespace hytrack::python {

/// A NumPy column.
pybind11::array_t<double> Column(const std::vector<double>& v);
/// A JSON value as the Python object json.loads gives.
pybind11::object FromJson(const nlohmann::json& j);
/// One law's run: {"controller", "arc": {t, j_r, j_x, r, x (N × 2), u, lambda, mode,
/// sliding_mode, e_euclid, d_eps, V}, "events": [...], "summary": summary.json's entry}.
pybind11::dict RunToDict(const ControllerRun& run);
/// An n-DOF scenario run (the GIL released while it runs) as {"scenario": {...}, "runs":
/// {"pd": {"arc": {t, j_r, j_x, r_q, r_v, q, v, u (N × n), lambda, g_N, contact}, "events",
/// "summary"}}}.
pybind11::dict RunMechanicalScenario(const MechanicalScenario& s);

}  // namespace hytrack::python

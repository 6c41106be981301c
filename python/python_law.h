#pragma once

// (Python module) Tracking laws written in Python: a dict of callables, for a model of any n
// (docs/guide/own-laws.md). Every call takes the GIL: the slow path.
//
//   control(t, r_q, r_v, r_a, q, v, M, h, mode[, params]) -> float or m floats   (required)
//   switching(t, r_q, r_v, q, v[, params]) -> n_switching floats                   (optional)
//   rates(t, r_q, r_v, r_a, q, v, a[, params]) -> n_switching floats: ds/dt        (optional)
//   mode(signs[, params]) -> int in [0, n_modes), signs a tuple of +1/-1           (optional)
//   watches(i, signs[, params]) -> bool: whether s_i can end the mode              (optional)
//   breakpoints: times at which control jumps in t (a list)                        (optional)
//
// r_q, r_v, r_a, q, v, h are NumPy arrays of n entries and M is n x n; without a reference r_q,
// r_v and r_a are NaN. The paper's 1-DOF plant (1), ẍ = f(t, x) + u, may use its own names
// instead: control(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode), switching(t, r1, r2, x1, x2) and
// rates(t, r1, r2, x1, x2, dr1, dr2, dx1, dx2), with f_x = −h(t, x), f_r = −h(t, r) and
// u_ff = r̈ − f_r; a callable uses that form when it has a parameter named x1 (or dx1).

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/scenario/scenario.h"

namespace hytrack::python {

/// Builds a law for a controller spec (its gains and the values set) on a scenario's setup.
using LawFactory = std::function<std::shared_ptr<const TrackingLaw>(const ControllerSpec&, const LawSetup&)>;

/// Python laws by name; `reads` gets, per law, the set of params keys its callables read.
/// @throws std::invalid_argument for a definition that is not a law or a name the registry has.
std::map<std::string, LawFactory> PythonLaws(const std::optional<pybind11::dict>& laws,
                                             pybind11::dict* reads = nullptr);

}  // namespace hytrack::python

#pragma once

// (Python module) Python callables as the library's pieces: forces, feedforwards and tracking
// laws (README "Python"), each call taking the GIL, and the probe that checks them at the
// initial state before a run.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "hytrack/models/force.h"
#include "hytrack/models/mechanical_model.h"
#include "hytrack/scenario/scenario.h"

namespace hytrack::python {

/// Builds a law for a controller spec (its gains and set values); see ControllerSpec::factory.
using LawFactory = std::function<std::shared_ptr<const TrackingController>(const ControllerSpec&)>;

/// A Python callable f(t, x1, x2) as a Force; `what` names it in messages.
std::shared_ptr<const Force> PythonForce(pybind11::function f, const std::string& what);

/// A Python callable u_ff(t) (or u_ff(t, x1, x2)) as a feedforward; errors name "feedforward=".
std::shared_ptr<const Force> PythonFeedforward(pybind11::function f);

/// Python laws by name (dicts of callables); `reads` gets, per law, the set of params keys its
/// callables read. @throws std::invalid_argument for a definition that is not a law.
std::map<std::string, LawFactory> PythonLaws(const std::optional<pybind11::dict>& laws,
                                             pybind11::dict* reads = nullptr);

/// An n-DOF model from a dict of Python callables {"n", "M": M(q) -> n x n, "h": h(t, q, v) -> n,
/// "g_N": g_N(q) -> float, "W": W(q) -> n (optional), "restitution"} (q, v NumPy arrays); errors
/// name the callable. @throws std::invalid_argument for an unknown key or a missing callable.
std::shared_ptr<const MechanicalModel> PythonMechanicalModel(const pybind11::dict& model);

/// Evaluates each Python law and force once at the start, so that a wrong definition is a
/// ValueError naming the law before anything runs, not a model_failure in the middle.
void ProbePythonPieces(const Scenario& s, bool python_force, bool python_feedforward);

}  // namespace hytrack::python

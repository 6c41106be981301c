#pragma once

// (Python module) Python callables as the library's pieces: the 1-DOF plant's force and
// feedforward, an n-DOF model, each call taking the GIL; and the probe that evaluates a
// scenario's Python pieces at its initial state before it runs.

#include <memory>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "hytrack/models/force.h"
#include "hytrack/models/mechanical_model.h"
#include "hytrack/scenario/scenario.h"

namespace hytrack::python {

/// A Python callable f(t, x1, x2) as a Force; `what` names it in messages.
std::shared_ptr<const Force> PythonForce(pybind11::function f, const std::string& what);

/// A Python callable u_ff(t) (or u_ff(t, x1, x2)) as a feedforward; errors name "feedforward=".
std::shared_ptr<const Force> PythonFeedforward(pybind11::function f);

/// Replaces the 1-DOF plant's force f (plant and reference) and/or the reference's
/// feedforward u_ff by Python callables. The closed form no longer holds: the reference is
/// integrated from r(t0) (the closed form's value at t0 when the scenario gives none).
/// @throws std::invalid_argument when the scenario's model is not the 1-DOF plant.
void ReplacePlantPieces(Scenario* s, const std::optional<pybind11::function>& force,
                        const std::optional<pybind11::function>& feedforward);

/// An n-DOF model from a dict of Python callables {"n", "M": M(q) -> n x n, "h": h(t, q, v) -> n,
/// "g_N": g_N(q) -> float, "W": W(q) -> n (optional), "restitution"} (q, v NumPy arrays); errors
/// name the callable. @throws std::invalid_argument for an unknown key or a missing callable.
std::shared_ptr<const MechanicalModel> PythonMechanicalModel(const pybind11::dict& model);

/// Evaluates the model and every law with a factory (the Python laws) once at the initial state,
/// so that a wrong definition is a ValueError naming it before anything runs, not a
/// model_failure in the middle. `python_model`: the model's own errors are ValueErrors too.
/// @throws std::invalid_argument naming the piece and the initial time.
void ProbePythonPieces(const Scenario& s, bool python_model);

}  // namespace hytrack::python

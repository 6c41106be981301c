#include "python_callables.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "hytrack/models/callable_force.h"
#include "hytrack/models/callable_mechanical_model.h"
#include "hytrack/models/one_dof_plant.h"
#include "hytrack/models/one_dof_reference.h"
#include "hytrack/models/validation.h"

namespace py = pybind11;

namespace hytrack::python {

std::shared_ptr<const Force> PythonForce(py::function f, const std::string& what) {
  auto holder = std::make_shared<py::function>(std::move(f));
  return std::make_shared<CallableForce>(
      [holder, what](double t, double x1, double x2) {
        py::gil_scoped_acquire gil;
        try {
          const py::object v = (*holder)(t, x1, x2);
          if (py::isinstance<py::str>(v)) throw py::cast_error();
          return v.cast<double>();
        } catch (py::error_already_set& e) {
          throw std::runtime_error(what + " raised " + std::string(e.what()));
        } catch (const py::cast_error&) {
          throw std::runtime_error(what + " did not return a float at t = " + FormatShortest(t));
        }
      },
      "Python callable (" + what + ")");
}

std::shared_ptr<const Force> PythonFeedforward(py::function f) {
  bool one_argument = false;
  try {
    const py::object sig = py::module_::import("inspect").attr("signature")(f);
    one_argument = py::len(sig.attr("parameters")) == 1;
  } catch (const py::error_already_set&) {
  }
  auto holder = std::make_shared<py::function>(std::move(f));
  return std::make_shared<CallableForce>(
      [holder, one_argument](double t, double x1, double x2) {
        py::gil_scoped_acquire gil;
        try {
          const py::object v = one_argument ? (*holder)(t) : (*holder)(t, x1, x2);
          if (py::isinstance<py::str>(v)) throw py::cast_error();
          return v.cast<double>();
        } catch (py::error_already_set& e) {
          throw std::runtime_error("feedforward= (a Python callable u_ff(t)) raised " + std::string(e.what()));
        } catch (const py::cast_error&) {
          throw std::runtime_error("feedforward= (a Python callable u_ff(t)) did not return a float at t = " +
                                   FormatShortest(t));
        }
      },
      "Python callable (u_ff)");
}

void ReplacePlantPieces(Scenario* s, const std::optional<py::function>& force,
                        const std::optional<py::function>& feedforward) {
  if (!force && !feedforward) return;
  const auto plant = std::dynamic_pointer_cast<const OneDofPlant>(s->model);
  if (s->model_type != "plant" || !plant) {
    throw std::invalid_argument(std::string(force ? "force=" : "feedforward=") +
                                " replaces the 1-DOF plant's f or u_ff; this scenario's model is '" + s->model_type +
                                "'. Violated constraint: a scenario with a plant: section (write the model's terms in "
                                "its model: section, or give model= for a Python model).");
  }
  std::shared_ptr<const Force> f = force ? PythonForce(*force, "force= f(t, x1, x2)") : plant->force_ptr();
  s->model = std::make_shared<OneDofPlant>(f, plant->restitution());
  if (const auto reference = std::dynamic_pointer_cast<const OneDofReference>(s->reference)) {
    std::shared_ptr<const Force> u_ff = feedforward ? PythonFeedforward(*feedforward) : reference->feedforward();
    // A user's f or u_ff has no known closed form: the reference is integrated from r(t0).
    s->reference = std::make_shared<OneDofReference>(nullptr, u_ff, f);
    s->reference_source = ReferenceSource::kIntegrated;
    s->bouncing_ball.reset();
  } else if (feedforward) {
    throw std::invalid_argument("feedforward= replaces the reference's u_ff; this scenario has reference: none.");
  }
}

std::shared_ptr<const MechanicalModel> PythonMechanicalModel(const py::dict& model) {
  const std::vector<std::string> known = {"n", "M", "h", "g_N", "W", "restitution"};
  for (const auto& [key, value] : model) {
    const std::string k = py::str(key).cast<std::string>();
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      throw std::invalid_argument("model['" + k + "']. Violated constraint: a known key (n, M, h, g_N, W, restitution).");
    }
  }
  for (const char* k : {"n", "M", "h", "g_N"}) {
    if (!model.contains(k)) throw std::invalid_argument(std::string("model['") + k + "'] is missing (n, M, h, g_N are required).");
  }
  CallableModelDefinition d;
  d.n = model["n"].cast<int>();
  d.restitution = model.contains("restitution") ? model["restitution"].cast<double>() : d.restitution;
  d.name = "python model";
  // Each call takes the GIL and names the callable when it raises or returns the wrong thing.
  auto wrap = [](py::object f, const char* what) {
    if (!PyCallable_Check(f.ptr())) throw std::invalid_argument(std::string("model['") + what + "'] is not callable.");
    return std::make_shared<py::object>(std::move(f));
  };
  auto call = [](const char* what, auto&& invoke) {
    py::gil_scoped_acquire gil;
    try {
      return invoke();
    } catch (py::error_already_set& e) {
      throw std::runtime_error(std::string("model['") + what + "'] raised " + e.what());
    } catch (const py::cast_error&) {
      throw std::runtime_error(std::string("model['") + what + "'] did not return numbers of the expected shape");
    }
  };
  auto mass = wrap(model["M"], "M");
  auto bias = wrap(model["h"], "h");
  auto gap = wrap(model["g_N"], "g_N");
  d.mass = [mass, call](const Eigen::VectorXd& q) {
    return call("M", [&] { return py::cast<Eigen::MatrixXd>(py::module_::import("numpy").attr("atleast_2d")((*mass)(q))); });
  };
  d.bias = [bias, call](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    return call("h", [&] { return py::cast<Eigen::VectorXd>(py::module_::import("numpy").attr("atleast_1d")((*bias)(t, q, v))); });
  };
  d.gap = [gap, call](const Eigen::VectorXd& q) { return call("g_N", [&] { return (*gap)(q).cast<double>(); }); };
  if (model.contains("W") && !model["W"].is_none()) {
    auto jac = wrap(model["W"], "W");
    d.gap_jacobian = [jac, call](const Eigen::VectorXd& q) {
      return call("W", [&] { return py::cast<Eigen::VectorXd>(py::module_::import("numpy").attr("atleast_1d")((*jac)(q))); });
    };
  }
  try {
    return std::make_shared<CallableMechanicalModel>(std::move(d));
  } catch (const std::runtime_error& e) {  // a callable failed while W was checked
    throw std::invalid_argument(e.what());
  }
}

namespace {

// r(t0) and r̈(t0) of the scenario's reference, as the run starts it (NaN without one).
void ReferenceAtStart(const Scenario& s, Eigen::VectorXd* r_q, Eigen::VectorXd* r_v, Eigen::VectorXd* r_a) {
  const int n = s.num_dofs();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  *r_q = *r_v = *r_a = Eigen::VectorXd::Constant(n, nan);
  if (!s.reference) return;
  if (s.r_q0.size() == n && s.r_v0.size() == n) {
    *r_q = s.r_q0;
    *r_v = s.r_v0;
  } else if (s.reference->HasClosedForm()) {
    s.reference->Evaluate(s.t0, r_q, r_v);
  }
  const int piece = s.reference->Piece(s.t0, s.t_end);
  if (s.reference->AccelerationFromTheModel()) {
    Eigen::VectorXd u_ff, h;
    Eigen::MatrixXd M;
    s.reference->CalcFeedforward(s.t0, piece, &u_ff);
    s.model->CalcMassMatrix(*r_q, &M);
    s.model->CalcBiasTerm(s.t0, *r_q, *r_v, &h);
    *r_a = M.llt().solve(u_ff - h);
  } else if (s.reference->HasClosedForm()) {
    Eigen::VectorXd q, v;
    s.reference->EvaluateOnFlight(s.t0, s.reference->FlightAt(s.t0), piece, &q, &v, r_a);
  }
}

}  // namespace

void ProbePythonPieces(const Scenario& s, bool python_model) {
  const std::string at = " (at the initial state t = " + FormatShortest(s.t0) + ")";
  Eigen::MatrixXd M;
  Eigen::VectorXd h, r_q, r_v, r_a;
  try {
    s.model->CalcMassMatrix(s.q0, &M);
    s.model->CalcBiasTerm(s.t0, s.q0, s.v0, &h);
    ReferenceAtStart(s, &r_q, &r_v, &r_a);
  } catch (const std::exception& e) {
    if (!python_model) return;  // a built-in piece's failure is the run's to report
    throw std::invalid_argument(e.what() + at);
  }
  const ImpactHistory history;
  for (const ControllerSpec& spec : s.controllers) {
    if (!spec.factory) continue;
    try {
      const std::shared_ptr<const TrackingLaw> law = MakeLaw(spec, s.SetupFor(spec));
      const LawInput in(s.t0, r_q, r_v, r_a, s.q0, s.v0, M, h, *s.model, history, s.reference != nullptr);
      Eigen::VectorXd u(s.model->num_inputs());
      law->Control(in, law->SelectMode(in), u);
    } catch (const std::exception& e) {
      throw std::invalid_argument(e.what() + at);
    }
  }
}

}  // namespace hytrack::python

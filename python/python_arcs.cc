#include "python_arcs.h"

#include <algorithm>
#include <string>
#include <vector>

#include <pybind11/functional.h>
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "hytrack/scenario/mechanical_scenario.h"
#include "comparison_report.h"

namespace py = pybind11;

namespace hytrack::python {
namespace {

// The fields every event dict has, 1-DOF and n-DOF.
py::dict EventDict(double t, EventKind kind, EventCopy copy, int j_r, int j_x, double value) {
  py::dict d;
  d["t"] = t;
  d["kind"] = ToString(kind);
  d["copy"] = ToString(copy);
  d["j_r"] = j_r;
  d["j_x"] = j_x;
  d["value"] = value;
  return d;
}

}  // namespace

py::array_t<double> Column(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A JSON value as the Python object json.loads gives.
py::object FromJson(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

py::dict RunToDict(const ControllerRun& run) {
  const std::vector<ArcSample>& s = run.result.arc.samples;
  const auto n = static_cast<py::ssize_t>(s.size());
  py::array_t<double> t(n), u(n), lambda(n), r({n, py::ssize_t{2}}), x({n, py::ssize_t{2}});
  py::array_t<int> j_r(n), j_x(n), mode(n), sliding_mode(n);
  auto rv = r.mutable_unchecked<2>();
  auto xv = x.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const ArcSample& a = s[static_cast<std::size_t>(k)];
    t.mutable_data()[k] = a.t;
    u.mutable_data()[k] = a.u;
    lambda.mutable_data()[k] = a.lambda;
    j_r.mutable_data()[k] = a.j_r;
    j_x.mutable_data()[k] = a.j_x;
    mode.mutable_data()[k] = a.mode;
    sliding_mode.mutable_data()[k] = a.sliding_mode;
    rv(k, 0) = a.r(0);
    rv(k, 1) = a.r(1);
    xv(k, 0) = a.x(0);
    xv(k, 1) = a.x(1);
  }
  py::dict arc;
  arc["t"] = t;
  arc["j_r"] = j_r;
  arc["j_x"] = j_x;
  arc["r"] = r;
  arc["x"] = x;
  arc["u"] = u;
  arc["lambda"] = lambda;
  arc["mode"] = mode;
  arc["sliding_mode"] = sliding_mode;  // the mode on the side s < 0 while sliding, else -1
  arc["e_euclid"] = Column(run.evaluation.euclidean_error);
  arc["d_eps"] = Column(run.evaluation.d_eps);
  arc["V"] = Column(run.evaluation.lyapunov);

  py::list events;
  for (const HybridEvent& e : run.result.arc.events) {
    py::dict d = EventDict(e.t, e.kind, e.copy, e.j_r, e.j_x, e.value);
    d["mode_before"] = e.mode_before;
    d["mode_after"] = e.mode_after;
    if (e.kind == EventKind::kSlidingStart || e.kind == EventKind::kSlidingEnd) {
      py::dict sl;
      sl["surface"] = e.sliding.function;
      sl["modes"] = py::make_tuple(e.sliding.mode_positive, e.sliding.mode_negative);
      sl["alpha"] = e.sliding.alpha;
      sl["rate_positive"] = e.sliding.rate_positive;
      sl["rate_negative"] = e.sliding.rate_negative;
      sl["reason"] = e.sliding.reason;
      d["sliding"] = sl;
    }
    events.append(d);
  }

  py::dict out;
  out["controller"] = run.spec.name;
  out["arc"] = arc;
  out["events"] = events;
  out["summary"] = FromJson(app::ControllerJson(run));  // the entry of summary.json
  return out;
}

// An n-DOF scenario's runs, one per law, as {"scenario": {...}, "runs": {law: {"arc": {t, j_r,
// j_x, r_q, r_v, q, v, u (N × n), lambda, g_N, contact, mode, V}, "events": [...], "summary":
// {...}}}}.
py::dict RunMechanicalScenario(const MechanicalScenario& s) {
  const py::ssize_t n = s.problem.model->num_dofs();
  py::dict runs;
  for (std::size_t law = 0; law < s.laws.size(); ++law) {
    const MechanicalProblem problem = s.ProblemFor(law);
    MechanicalResult r;
    {
      py::gil_scoped_release release;
      r = MechanicalSimulator(s.solver).Simulate(problem);
    }
    const auto rows = static_cast<py::ssize_t>(r.samples.size());
    py::array_t<double> t(rows), lambda(rows), gap(rows), lyapunov(rows);
    py::array_t<int> j_r(rows), j_x(rows), contact(rows), mode(rows);
    std::vector<py::array_t<double>> blocks;
    for (int b = 0; b < 5; ++b) blocks.emplace_back(std::vector<py::ssize_t>{rows, n});
    for (py::ssize_t k = 0; k < rows; ++k) {
      const MechanicalSample& x = r.samples[static_cast<std::size_t>(k)];
      t.mutable_data()[k] = x.t;
      lambda.mutable_data()[k] = x.lambda;
      gap.mutable_data()[k] = x.gap;
      lyapunov.mutable_data()[k] = x.lyapunov;
      j_r.mutable_data()[k] = x.j_r;
      j_x.mutable_data()[k] = x.j_x;
      contact.mutable_data()[k] = x.contact ? 1 : 0;
      mode.mutable_data()[k] = x.mode;
      const Eigen::VectorXd* parts[5] = {&x.r_q, &x.r_v, &x.x_q, &x.x_v, &x.u};
      for (int b = 0; b < 5; ++b) {
        auto v = blocks[static_cast<std::size_t>(b)].mutable_unchecked<2>();
        for (py::ssize_t i = 0; i < n; ++i) v(k, i) = (*parts[b])(i);
      }
    }
    py::dict arc;
    arc["t"] = t;
    arc["j_r"] = j_r;
    arc["j_x"] = j_x;
    const char* names[5] = {"r_q", "r_v", "q", "v", "u"};
    for (int b = 0; b < 5; ++b) arc[names[b]] = blocks[static_cast<std::size_t>(b)];
    arc["lambda"] = lambda;
    arc["g_N"] = gap;
    arc["contact"] = contact;
    arc["mode"] = mode;
    arc["V"] = lyapunov;
    py::list events;
    for (const MechanicalEvent& e : r.events) events.append(EventDict(e.t, e.kind, e.copy, e.j_r, e.j_x, e.value));
    py::dict summary;
    summary["status"] = ToString(r.status);
    summary["message"] = r.message;
    summary["end_time"] = r.end_time;
    const TrackingEvaluation m = EvaluateImpacts(r, problem.t0, problem.t_end);
    summary["reference_impacts"] = m.reference_impacts;  // as summary.json lists them
    summary["plant_impacts"] = m.plant_impacts;
    summary["missed_impacts"] = m.missed_impacts;
    summary["extra_impacts"] = m.extra_impacts;
    summary["contact_drift"] = py::make_tuple(r.contact_gap_drift, r.contact_velocity_drift);
    summary["u_requested_max"] = r.u_requested_max;
    summary["saturated_fraction"] = r.saturated_fraction;
    summary["lyapunov_rise_flow"] = r.lyapunov_rise_flow;
    summary["lyapunov_rise_jump"] = r.lyapunov_rise_jump;
    py::dict run;
    run["controller"] = s.laws[law].name;
    run["arc"] = arc;
    run["events"] = events;
    run["summary"] = summary;
    runs[py::str(s.laws[law].name)] = run;
  }
  py::dict scenario;
  scenario["name"] = s.name;
  scenario["model"] = s.problem.model->Describe();
  scenario["n"] = n;
  py::dict result;
  result["scenario"] = scenario;
  result["runs"] = runs;
  return result;
}

}  // namespace hytrack::python

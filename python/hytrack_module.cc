// The Python module `hytrack` (pybind11): run scenarios and sweeps from Python and get the
// hybrid arc as NumPy arrays. See python/README section in the top-level README.

#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/lyapunov.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/models/callable_force.h"
#include "hytrack/models/validation.h"
#include "hytrack/models/plant.h"
#include "hytrack/scenario/comparison.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep.h"
#include "comparison_report.h"

namespace py = pybind11;

namespace hytrack {
namespace {

// The document from exactly one of: a file path, YAML text, or a dict (JSON is YAML).
ScenarioDocument Document(const std::optional<std::string>& file, const std::optional<std::string>& text,
                          const std::optional<py::dict>& values) {
  const int given = file.has_value() + text.has_value() + values.has_value();
  if (given > 1) throw std::invalid_argument("give at most one of file=, text=, scenario=");
  if (file) return ScenarioDocument::FromFile(*file);
  if (text) return ScenarioDocument::FromText(*text, "<text>");
  if (values) {
    const std::string json = py::module_::import("json").attr("dumps")(*values).cast<std::string>();
    return ScenarioDocument::FromText(json, "<scenario dict>");
  }
  return ScenarioDocument::FromText("", "(embedded paper scenario)");
}

std::vector<ScenarioOverride> Overrides(const std::map<std::string, double>& set) {
  std::vector<ScenarioOverride> o;
  for (const auto& [key, value] : set) o.push_back({key, value});
  return o;
}

// A Python callable f(t, x1, x2) as a Force; the GIL is taken for each call (the slow path).
std::shared_ptr<const Force> PythonForce(py::function f, const std::string& what) {
  auto holder = std::make_shared<py::function>(std::move(f));
  return std::make_shared<CallableForce>(
      [holder](double t, double x1, double x2) {
        py::gil_scoped_acquire gil;
        return (*holder)(t, x1, x2).cast<double>();
      },
      "Python callable (" + what + ")");
}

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
    py::dict d;
    d["t"] = e.t;
    d["kind"] = ToString(e.kind);
    d["copy"] = ToString(e.copy);
    d["j_r"] = e.j_r;
    d["j_x"] = e.j_x;
    d["mode_before"] = e.mode_before;
    d["mode_after"] = e.mode_after;
    d["value"] = e.value;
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

// A tracking law defined in Python: a dict of callables
//   switching(t, r1, r2, x1, x2) -> sequence of n_switching floats   (optional)
//   mode(signs) -> int, signs a tuple of ±1                           (optional, default 0)
//   control(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode) -> float          (required)
//   rates(t, r1, r2, x1, x2, dr1, dr2, dx1, dx2) -> sequence of floats (optional: ṡ along a field)
//   watches(i, signs) -> bool: whether s_i can end the mode (optional, default True)
// Every call takes the GIL, so runs in several threads take turns: the slow path.
class PythonLaw final : public TrackingController {
 public:
  PythonLaw(std::string name, py::dict definition, const ControllerGains& gains)
      : name_(std::move(name)), restitution_(gains.restitution) {
    py::gil_scoped_acquire gil;
    auto get = [&](const char* key) {
      return definition.contains(key) ? py::object(definition[key]) : py::object(py::none());
    };
    control_ = get("control");
    if (control_.is_none()) throw std::invalid_argument("law '" + name_ + "': 'control' is required");
    switching_ = get("switching");
    mode_ = get("mode");
    rates_ = get("rates");
    watches_ = get("watches");
    n_ = definition.contains("n_switching") ? definition["n_switching"].cast<int>() : 0;
    if (n_ < 0 || (n_ > 0 && switching_.is_none())) {
      throw std::invalid_argument("law '" + name_ + "': n_switching = " + std::to_string(n_) +
                                  ". Violated constraint: >= 0, with a 'switching' callable when > 0");
    }
  }
  ~PythonLaw() override {
    py::gil_scoped_acquire gil;
    control_ = switching_ = mode_ = rates_ = watches_ = py::object();
  }

  std::string Name() const override { return name_; }
  double Restitution() const override { return restitution_; }
  int NumSwitchingFunctions() const override { return n_; }
  void SwitchingFunctions(double t, const State& r, const State& x, double* s) const override {
    py::gil_scoped_acquire gil;
    Values(Call(switching_, "switching", t, r(0), r(1), x(0), x(1)), "switching", s);
  }
  bool SwitchingRates(double t, const State& r, const State& x, const State& dr, const State& dx,
                      double* s_dot) const override {
    if (rates_.is_none()) return false;
    py::gil_scoped_acquire gil;
    Values(Call(rates_, "rates", t, r(0), r(1), x(0), x(1), dr(0), dr(1), dx(0), dx(1)), "rates", s_dot);
    return true;
  }
  bool Watches(int i, const int* signs) const override {
    if (watches_.is_none()) return true;
    py::gil_scoped_acquire gil;
    py::tuple t(n_);
    for (int k = 0; k < n_; ++k) t[k] = signs[k];
    return Call(watches_, "watches", i, t).cast<bool>();
  }
  int ModeFromSigns(const int* signs) const override {
    if (mode_.is_none()) return 0;
    py::gil_scoped_acquire gil;
    py::tuple t(n_);
    for (int i = 0; i < n_; ++i) t[i] = signs[i];
    const int mode = Call(mode_, "mode", t).cast<int>();
    if (mode < 0) throw std::runtime_error("law '" + name_ + "': mode() returned " + std::to_string(mode));
    return mode;
  }
  double Control(double t, const State& r, const State& x, const ModelTerms& m, int mode) const override {
    py::gil_scoped_acquire gil;
    const double u = Call(control_, "control", t, r(0), r(1), x(0), x(1), m.f_r, m.f_x, m.u_ff, mode).cast<double>();
    if (!std::isfinite(u)) {
      throw std::runtime_error("law '" + name_ + "': control returned " + FormatShortest(u) + " at t = " + FormatShortest(t));
    }
    return u;
  }

 private:
  template <typename... Args>
  py::object Call(const py::object& f, const char* what, Args... args) const {
    try {
      return f(args...);
    } catch (py::error_already_set& e) {
      throw std::runtime_error("law '" + name_ + "': " + what + "() raised " + e.what());
    }
  }
  void Values(const py::object& result, const char* what, double* out) const {
    const py::sequence seq = result.cast<py::sequence>();
    if (static_cast<int>(py::len(seq)) != n_) {
      throw std::runtime_error("law '" + name_ + "': " + what + "() returned " +
                               std::to_string(py::len(seq)) + " values, n_switching = " + std::to_string(n_));
    }
    for (int i = 0; i < n_; ++i) out[i] = seq[i].cast<double>();
  }

  std::string name_;
  double restitution_;
  int n_ = 0;
  py::object control_, switching_, mode_, rates_, watches_;
};

using LawFactory = std::function<std::shared_ptr<const TrackingController>(const ControllerGains&)>;

std::map<std::string, LawFactory> PythonLaws(const std::optional<py::dict>& laws) {
  std::map<std::string, LawFactory> out;
  if (!laws) return out;
  for (const auto& [key, value] : *laws) {
    const std::string name = key.cast<std::string>();
    if (ControllerRegistry::BuiltIn().Contains(name)) {
      throw std::invalid_argument("laws['" + name + "']: a Python law needs a name of its own, not one of " +
                                  ControllerRegistry::BuiltIn().NameList());
    }
    const py::dict definition = value.cast<py::dict>();
    PythonLaw check(name, definition, ControllerGains());  // refuses a bad definition now
    out[name] = [name, definition](const ControllerGains& g) {
      py::gil_scoped_acquire gil;  // copying the dict takes a reference
      return std::make_shared<PythonLaw>(name, definition, g);
    };
  }
  return out;
}

py::dict Run(const std::optional<std::string>& file, const std::optional<std::string>& text,
             const std::optional<py::dict>& scenario, const std::map<std::string, double>& set,
             const std::optional<std::vector<std::string>>& controllers,
             const std::optional<py::function>& force, const std::optional<py::function>& feedforward,
             const std::optional<py::dict>& laws) {
  Scenario s = Document(file, text, scenario).Build(Overrides(set));
  const std::map<std::string, LawFactory> python_laws = PythonLaws(laws);
  if (force) s.plant = std::make_shared<Plant>(PythonForce(*force, "f"), s.plant->restitution());
  if (feedforward) {
    s.feedforward = PythonForce(*feedforward, "u_ff");
    s.closed_form_reference = nullptr;  // a user u_ff has no known closed form
    s.reference_source = ReferenceSource::kIntegrated;
  }
  if (controllers) s.SelectControllers(*controllers);
  for (const auto& [name, factory] : python_laws) {
    bool listed = false;
    for (ControllerSpec& c : s.controllers) {
      if (c.name == name) {
        c.factory = factory;
        listed = true;
      }
    }
    if (!controllers && !listed) {  // no selection: run the Python laws after the scenario's
      ControllerSpec spec = s.SpecFor(name);
      spec.factory = factory;
      s.controllers.push_back(spec);
    }
  }
  std::string error;
  if (!s.IsValid(&error)) throw std::invalid_argument(error);
  // The arrays are returned in memory: at most 1e7 grid rows per run (about 1 GB of NumPy arrays).
  if (!CheckGridSize(s, 1e7, &error)) throw std::invalid_argument(error);
  std::vector<ControllerRun> runs;
  bool interrupted = false;
  {
    py::gil_scoped_release release;  // Python callables re-acquire it per call
    // Ctrl-C: every 4096 steps the GIL is taken and Python's signal handlers run.
    long steps = 0;
    runs = RunComparison(s, {}, [&](double) {
      if ((++steps & 4095) != 0) return true;
      py::gil_scoped_acquire gil;
      interrupted = PyErr_CheckSignals() != 0;
      return !interrupted;
    });
  }
  if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt that was set
  py::dict out;
  out["scenario"] = FromJson(app::ScenarioJson(s));  // as in summary.json
  py::dict per;
  for (const ControllerRun& r : runs) per[py::str(r.spec.name)] = RunToDict(r);
  out["runs"] = per;
  return out;
}

py::dict Sweep(const std::optional<std::string>& file, const std::optional<std::string>& text,
               const std::optional<py::dict>& scenario,
               const std::map<std::string, std::vector<double>>& axes,
               const std::vector<std::string>& controllers, int threads,
               const std::optional<py::dict>& laws) {
  const ScenarioDocument doc = Document(file, text, scenario);
  SweepOptions o;
  o.extra_laws = PythonLaws(laws);
  for (const auto& [key, range] : axes) {
    if (range.size() != 3) {
      throw std::invalid_argument("axes['" + key + "'] must be (lo, hi, n)");
    }
    SweepAxis a{key, range[0], range[1], static_cast<int>(range[2])};
    if (static_cast<double>(a.n) != range[2]) throw std::invalid_argument("axes['" + key + "']: n must be an integer");
    o.axes.push_back(a);
  }
  o.controllers = controllers;
  o.threads = threads;
  std::vector<SweepRow> rows;
  // Ctrl-C: the sink runs Python's signal handlers at each row; a KeyboardInterrupt stops the
  // sweep (the points running finish) and is raised here.
  struct Interrupted {};
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    try {
      RunSweep(doc, o, [&](const SweepRow& r) {
        {
          py::gil_scoped_acquire gil;
          if (PyErr_CheckSignals() != 0) throw Interrupted();
        }
        rows.push_back(r);
      });
    } catch (const Interrupted&) {
      interrupted = true;
    }
  }
  if (interrupted) throw py::error_already_set();
  const Scenario base = doc.Build();
  const SweepGrid grid(o, base.x0);
  py::dict out;
  for (std::size_t a = 0; a < grid.axes().size(); ++a) {
    std::vector<double> v;
    for (const SweepRow& r : rows) v.push_back(r.values[a]);
    out[py::str(grid.axes()[a].key)] = Column(v);
  }
  std::vector<std::string> names, statuses, theorem_two;
  std::vector<double> d_final, d_initial, max_mismatch;
  std::vector<bool> converged;
  std::vector<int> impacts;
  for (const SweepRow& r : rows) {
    names.push_back(r.controller);
    statuses.push_back(r.status);
    theorem_two.push_back(r.theorem_two);
    converged.push_back(r.converged);
    d_final.push_back(r.d_eps_final);
    d_initial.push_back(r.d_eps_initial);
    impacts.push_back(r.plant_impacts);
    max_mismatch.push_back(r.max_impact_mismatch);
  }
  out["controller"] = names;
  out["status"] = statuses;
  out["theorem_two"] = theorem_two;
  out["converged"] = py::array(py::cast(converged));
  out["d_eps_final"] = Column(d_final);
  out["d_eps_initial"] = Column(d_initial);
  out["plant_impacts"] = py::array(py::cast(impacts));
  out["max_impact_mismatch"] = Column(max_mismatch);
  return out;
}

}  // namespace
}  // namespace hytrack

PYBIND11_MODULE(hytrack, m) {
  using namespace hytrack;
  m.doc() =
      "hytrack: tracking control of mechanical systems with a unilateral constraint and "
      "dissipative impacts (Biemond et al.). run() simulates a scenario, sweep() runs grids.";
  py::register_exception<ScenarioFileError>(m, "ScenarioError", PyExc_ValueError);

  m.def("run", &Run, py::kw_only(), py::arg("file") = py::none(), py::arg("text") = py::none(),
        py::arg("scenario") = py::none(), py::arg("set") = std::map<std::string, double>{},
        py::arg("controllers") = py::none(), py::arg("force") = py::none(),
        py::arg("feedforward") = py::none(), py::arg("laws") = py::none(),
        R"doc(Run every controller of a scenario.

The scenario is a YAML file (file=), YAML text (text=), a dict with the scenario-file keys
(scenario=), or the paper's Section V example when none is given; set= overrides numeric keys
({"gains.kp": 0.3}); controllers= selects laws. force= and feedforward= replace f(t, x1, x2) and
u_ff(t) by Python callables t, x1, x2 -> float: the slow path (one Python call per evaluation).
laws= adds tracking laws defined in Python, {name: {"control": f(t, r1, r2, x1, x2, f_r, f_x,
u_ff, mode), "n_switching": n, "switching": g(t, r1, r2, x1, x2) -> n values, "mode": h(signs),
"rates": k(t, r1, r2, x1, x2, dr1, dr2, dx1, dx2) -> n values (optional)}}; they run after the
scenario's laws unless controllers= names them.

Returns {"scenario": {...}, "runs": {name: {"arc": {t, j_r, j_x, r (N x 2), x (N x 2), u, lambda,
mode, e_euclid, d_eps, V}, "events": [...], "summary": {...}}}}.
Raises ValueError (hytrack.ScenarioError) for bad input, naming the key, value and rule.
Ctrl-C during a run raises KeyboardInterrupt (checked every 4096 integrator steps).)doc");

  m.def("sweep", &Sweep, py::kw_only(), py::arg("file") = py::none(), py::arg("text") = py::none(),
        py::arg("scenario") = py::none(),
        py::arg("axes") = std::map<std::string, std::vector<double>>{},
        py::arg("controllers") = std::vector<std::string>{}, py::arg("threads") = 1,
        py::arg("laws") = py::none(),
        R"doc(Run a sweep: axes maps "x1_0", "x2_0" or any numeric scenario key to (lo, hi, n)
(inclusive). Returns columns as NumPy arrays (one entry per point and controller, in grid order):
the axis values, controller, status, theorem_two ("1", "0" or "n/a"), converged, d_eps_final,
d_eps_initial, plant_impacts, max_impact_mismatch. Only summaries are kept. laws= as in run();
name them in controllers= to sweep them.
Ctrl-C raises KeyboardInterrupt once the points running finish.)doc");

  m.def("lyapunov_functions",
        [](double r1, double r2, double x1, double x2, const std::vector<std::vector<double>>& P,
           double eps) {
          if (P.size() != 2 || P[0].size() != 2 || P[1].size() != 2) {
            throw std::invalid_argument("P must be 2 x 2");
          }
          Eigen::Matrix2d p;
          p << P[0][0], P[0][1], P[1][0], P[1][1];
          const State r(r1, r2), x(x1, x2);
          return py::make_tuple(LyapunovA(r, x, p), LyapunovB(r, x, p, eps), LyapunovC(r, x, p, eps));
        },
        py::arg("r1"), py::arg("r2"), py::arg("x1"), py::arg("x2"), py::arg("P"), py::arg("eps"),
        "(V_a, V_b, V_c) of (11), computed as the built-in laws compute them.");
  m.def("lyapunov_rates",
        [](double r1, double r2, double x1, double x2, double dr1, double dr2, double dx1,
           double dx2, const std::vector<std::vector<double>>& P, double eps) {
          if (P.size() != 2 || P[0].size() != 2 || P[1].size() != 2) {
            throw std::invalid_argument("P must be 2 x 2");
          }
          Eigen::Matrix2d p;
          p << P[0][0], P[0][1], P[1][0], P[1][1];
          const State r(r1, r2), x(x1, x2), r_dot(dr1, dr2), x_dot(dx1, dx2);
          return py::make_tuple(2.0 * (x - r).dot(p * (x_dot - r_dot)),
                                2.0 * (x + r / eps).dot(p * (x_dot + r_dot / eps)),
                                2.0 * (x / eps + r).dot(p * (x_dot / eps + r_dot)));
        },
        py::arg("r1"), py::arg("r2"), py::arg("x1"), py::arg("x2"), py::arg("dr1"), py::arg("dr2"),
        py::arg("dx1"), py::arg("dx2"), py::arg("P"), py::arg("eps"),
        "(dV_a/dt, dV_b/dt, dV_c/dt) along the field (dr, dx), as law (12)'s SwitchingRates computes them.");
  m.def("controllers", [] { return ControllerRegistry::BuiltIn().Names(); },
        "The registered control laws.");
  m.def("check_theorem_two",
        [](const std::vector<std::vector<double>>& P, double kp, double kd) {
          if (P.size() != 2 || P[0].size() != 2 || P[1].size() != 2) {
            throw std::invalid_argument("P must be 2 x 2");
          }
          Eigen::Matrix2d p;
          p << P[0][0], P[0][1], P[1][0], P[1][1];
          const LmiReport r = CheckTheoremTwo(p, kp, kd);
          py::dict d;
          d["holds"] = r.Holds();
          d["p_symmetric"] = r.p_symmetric;
          d["p_positive_definite"] = r.p_positive_definite;
          d["lmi_max_eigenvalue"] = r.lmi_max_eigenvalue;
          d["decay_rate"] = r.decay_rate;
          return d;
        },
        py::arg("P"), py::arg("kp"), py::arg("kd"),
        "Theorem 2's conditions: P = P^T > 0 and the LMI (13) for gains kp, kd.");
}

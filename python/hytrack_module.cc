// The Python module `hytrack` (pybind11): run scenarios and sweeps from Python and get the
// hybrid arc as NumPy arrays (docs/guide/python.md).

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <functional>
#include <map>
#include <set>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/functional.h>
#include <pybind11/eigen.h>
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/impact_linearization.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/models/one_dof_plant.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/comparison.h"
#include "hytrack/models/impact_configuration.h"
#include "hytrack/models/multi_contact_force.h"
#include "hytrack/models/multi_contact_impact.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep.h"
#include "comparison_output.h"
#include "comparison_report.h"
#include "python_arcs.h"
#include "python_callables.h"
#include "python_law.h"
#include "staged_directory.h"
#include "sweep_output.h"

namespace py = pybind11;

namespace hytrack {
namespace {

using namespace python;  // the module's pieces (python_law.h, python_callables.h, python_arcs.h)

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

// A scenario message about an override as Python wrote it: set['KEY'], not --set KEY.
std::string AsSetKeyword(std::string message) {
  const auto replace = [&message](const std::string& from, const std::string& to) {
    for (std::size_t at = message.find(from); at != std::string::npos; at = message.find(from, at + to.size())) {
      message.replace(at, from.size(), to);
    }
  };
  replace("(set on the command line)", "(set in set=)");
  replace(": --set ", ": set= ");
  return message;
}

// set= values: what the scenario file takes at the key. Numbers; words ("synthesize", "bdf");
// booleans; lists, tuples, dicts and NumPy arrays as the YAML (JSON) of their values.
std::vector<ScenarioOverride> Overrides(const std::map<std::string, py::object>& set) {
  std::vector<ScenarioOverride> o;
  for (const auto& [key, value] : set) {
    if (py::isinstance<py::str>(value)) {
      o.emplace_back(key, value.cast<std::string>());
    } else if (py::isinstance<py::bool_>(value)) {
      o.emplace_back(key, std::string(value.cast<bool>() ? "true" : "false"));
    } else if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)) {
      o.emplace_back(key, value.cast<double>());
    } else if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) ||
               py::isinstance<py::dict>(value) || py::hasattr(value, "tolist")) {
      const py::object plain = py::hasattr(value, "tolist") ? value.attr("tolist")() : value;
      try {
        o.emplace_back(key, py::module_::import("json").attr("dumps")(plain).cast<std::string>());
      } catch (const py::error_already_set&) {
        throw std::invalid_argument("set['" + key + "'] = " + py::repr(value).cast<std::string>() +
                                    ". Violated constraint: a list or map of numbers and words.");
      }
    } else {
      throw std::invalid_argument("set['" + key + "'] = " + py::repr(value).cast<std::string>() +
                                  ". Violated constraint: a number, a word, a boolean, or a list or map of them.");
    }
  }
  return o;
}

std::map<std::string, double> NumericValues(const std::vector<ScenarioOverride>& overrides) {
  std::map<std::string, double> values;
  for (const ScenarioOverride& o : overrides) {
    if (o.text.empty()) values[o.key] = o.value;
  }
  return values;
}

// controllers=: law names, or maps {"name": law, option: value, ...} as a scenario file's
// `controllers:` entries are (the spreading laws' options). `names` lists every law in order;
// when an entry is a map, `entries` is the list of the built-in laws' entries as YAML (JSON) text,
// for the override "controllers" that replaces the scenario's list. Python laws (`python_laws`)
// are named by a string and take their parameters through params.
struct LawSelection {
  std::vector<std::string> names;
  std::optional<std::string> entries;
};

LawSelection SelectionOf(const py::object& controllers, const std::set<std::string>& python_laws = {}) {
  LawSelection selection;
  if (controllers.is_none()) return selection;
  if (!py::isinstance<py::list>(controllers) && !py::isinstance<py::tuple>(controllers)) {
    throw std::invalid_argument("controllers = " + py::repr(controllers).cast<std::string>() +
                                ". Violated constraint: a list of law names or {\"name\": law, option: value} dicts.");
  }
  py::list builtin;
  bool maps = false;
  const py::sequence items = controllers.cast<py::sequence>();
  for (std::size_t i = 0; i < items.size(); ++i) {
    const py::object entry = items[i];
    const std::string where = "controllers[" + std::to_string(i) + "]";
    if (py::isinstance<py::str>(entry)) {
      const std::string name = entry.cast<std::string>();
      selection.names.push_back(name);
      if (!python_laws.count(name)) builtin.append(entry);
      continue;
    }
    if (!py::isinstance<py::dict>(entry)) {
      throw std::invalid_argument(where + " = " + py::repr(entry).cast<std::string>() +
                                  ". Violated constraint: a law's name or a dict with \"name\".");
    }
    const py::dict d = entry.cast<py::dict>();
    if (!d.contains("name") || !py::isinstance<py::str>(d["name"])) {
      throw std::invalid_argument(where + " = " + py::repr(entry).cast<std::string>() +
                                  ". Violated constraint: a dict with \"name\": the law's name.");
    }
    const std::string name = d["name"].cast<std::string>();
    if (python_laws.count(name)) {
      throw std::invalid_argument(where + ".name = '" + name +
                                  "'. Violated constraint: a built-in law; a Python law is named by a string and reads its parameters from params.");
    }
    for (const auto& kv : d) {
      const py::handle v = kv.second;
      const bool scalar = py::isinstance<py::str>(v) || py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v);
      if (!scalar) {
        throw std::invalid_argument(where + "." + py::str(kv.first).cast<std::string>() + " = " +
                                    py::repr(v).cast<std::string>() + ". Violated constraint: a number, a bool or a word.");
      }
    }
    selection.names.push_back(name);
    builtin.append(entry);
    maps = true;
  }
  if (maps) selection.entries = py::module_::import("json").attr("dumps")(builtin).cast<std::string>();
  return selection;
}

// The document of file=/text=/scenario=, with the Python model when model= is given.
ScenarioDocument DocumentWithModel(const std::optional<std::string>& file, const std::optional<std::string>& text,
                                   const std::optional<py::dict>& values, const std::optional<py::dict>& model) {
  ScenarioDocument doc = Document(file, text, values);
  if (model) doc.GiveModel(PythonMechanicalModel(*model));
  return doc;
}

std::set<std::string> NamesOf(const std::map<std::string, LawFactory>& laws) {
  std::set<std::string> names;
  for (const auto& [name, factory] : laws) names.insert(name);
  return names;
}

// Attaches the Python laws' factories to the scenario's controllers: those it lists by name,
// and — when the caller selected none — the Python laws after the scenario's.
void AttachPythonLaws(Scenario* s, const std::map<std::string, LawFactory>& laws, bool selected) {
  for (const auto& [name, factory] : laws) {
    bool listed = false;
    for (ControllerSpec& c : s->controllers) {
      if (c.name == name) {
        c.factory = factory;
        listed = true;
      }
    }
    if (!selected && !listed) {
      ControllerSpec spec = s->SpecFor(name);
      spec.factory = factory;
      if (s->controllers.size() == 1 && s->controllers.front().name == kNoLaw) s->controllers.clear();
      s->controllers.push_back(spec);
    }
  }
}

py::dict Run(const std::optional<std::string>& file, const std::optional<std::string>& text,
             const std::optional<py::dict>& scenario, const std::map<std::string, py::object>& set,
             const py::object& controllers, const std::optional<py::function>& force,
             const std::optional<py::function>& feedforward, const std::optional<py::dict>& laws,
             const std::optional<std::string>& out, const std::vector<std::string>& format, bool plots,
             const std::optional<py::dict>& model) {
  for (const std::string& f : format) {
    if (f != "csv" && f != "mat") throw std::invalid_argument("format = '" + f + "'. Violated constraint: csv or mat.");
  }
  const std::map<std::string, LawFactory> python_laws = PythonLaws(laws);
  const LawSelection selection = SelectionOf(controllers, NamesOf(python_laws));
  const std::vector<ScenarioOverride> overrides = Overrides(set);
  std::vector<ScenarioOverride> with_list = overrides;
  if (selection.entries) with_list.emplace_back("controllers", *selection.entries);
  Scenario s = DocumentWithModel(file, text, scenario, model).Build(with_list);
  ReplacePlantPieces(&s, force, feedforward);
  if (!controllers.is_none()) s.SelectControllers(selection.names);
  AttachPythonLaws(&s, python_laws, !controllers.is_none());
  for (ControllerSpec& c : s.controllers) c.parameters = NumericValues(overrides);
  std::string error;
  if (!s.IsValid(&error)) throw std::invalid_argument(error);
  // The arrays are returned in memory: at most 1e7 grid rows per run (about 1 GB of NumPy arrays).
  if (!CheckGridSize(s, 1e7, &error)) throw std::invalid_argument(error);
  ProbePythonPieces(s, model.has_value() || force.has_value() || feedforward.has_value());
  // out=: opened before the runs, so that an unusable directory fails at once.
  std::unique_ptr<app::StagedDirectory> staged;
  if (out) staged = std::make_unique<app::StagedDirectory>(*out);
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
  if (staged) {  // what `hytrack compare --out DIR` writes
    for (const ControllerRun& r : runs) app::WriteRunFiles(staged->path(), s, r);
    app::ComparisonOutput output;
    output.render = plots;
    output.mat = std::find(format.begin(), format.end(), "mat") != format.end();
    const std::string note = output.Write(staged->path(), s, runs);
    staged->Commit();
    if (!note.empty()) py::module_::import("warnings").attr("warn")(note);
  }
  py::dict result;
  result["scenario"] = FromJson(app::ScenarioJson(s));  // as in summary.json
  py::dict per;
  for (const ControllerRun& r : runs) per[py::str(r.spec.name)] = RunToDict(s, r);
  result["runs"] = per;
  return result;
}

// Runs a sweep with the GIL released and collects its rows. Ctrl-C: the sink runs Python's
// signal handlers at each row; a KeyboardInterrupt stops the sweep (the points running finish)
// and is raised here.
std::vector<SweepRow> CollectRows(const ScenarioDocument& doc, const SweepOptions& o) {
  std::vector<SweepRow> rows;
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
  return rows;
}

py::dict Sweep(const std::optional<std::string>& file, const std::optional<std::string>& text,
               const std::optional<py::dict>& scenario, const std::map<std::string, std::vector<double>>& axes,
               const py::object& controllers, int threads, const std::optional<py::dict>& laws,
               const std::map<std::string, py::object>& set, const std::optional<py::dict>& model,
               const std::optional<std::string>& out, bool plots) {
  ScenarioDocument doc = DocumentWithModel(file, text, scenario, model);
  SweepOptions o;
  py::dict reads;
  o.extra_laws = PythonLaws(laws, &reads);
  const LawSelection selection = SelectionOf(controllers, NamesOf(o.extra_laws));
  std::vector<ScenarioOverride> fixed = Overrides(set);
  if (selection.entries) fixed.emplace_back("controllers", *selection.entries);
  doc.Fix(fixed);
  for (const auto& [key, range] : axes) {
    if (range.size() != 3 || static_cast<double>(static_cast<int>(range[2])) != range[2]) {
      throw std::invalid_argument("axes['" + key + "'] must be (lo, hi, n) with an integer n");
    }
    o.axes.push_back(SweepAxis{key, range[0], range[1], static_cast<int>(range[2])});
  }
  o.controllers = selection.names;
  o.threads = threads;
  const SweepGrid grid(o);
  // The base scenario, with the Python laws swept, is probed before the grid runs.
  Scenario base = doc.Build();
  if (!o.controllers.empty()) base.SelectControllers(o.controllers);
  std::vector<std::string> python_swept;
  for (ControllerSpec& c : base.controllers) {
    const auto law = o.extra_laws.find(c.name);
    if (law == o.extra_laws.end()) continue;
    c.factory = law->second;
    python_swept.push_back(c.name);
  }
  ProbePythonPieces(base, model.has_value());
  const py::object warn = py::module_::import("warnings").attr("warn");
  // Each call of a Python law or model takes the GIL: threads would only take turns at it, and
  // contend for it (measured 70x slower on 2 threads, bench/python_law_threads.py).
  if ((!python_swept.empty() || model) && o.threads > 1) {
    const std::string what = model ? "the Python model" : "the Python law '" + python_swept.front() + "'";
    warn("sweep(threads=" + std::to_string(o.threads) + "): " + what +
         " holds the GIL at every call, so the sweep runs on one thread (more would be slower, not faster)");
    o.threads = 1;
  }
  const std::vector<SweepRow> rows = CollectRows(doc, o);
  // A swept gain that a Python law never read changes nothing in its rows: say so.
  for (const SweepAxis& a : grid.axes()) {
    bool velocity = false;
    int index = 0;
    if (a.n < 2 || InitialStateKey(a.key, &velocity, &index)) continue;
    const std::string field = a.key.substr(a.key.rfind('.') + 1);
    const bool law_key = a.key.rfind("gains.", 0) == 0 || a.key.rfind("controllers.", 0) == 0;
    if (!law_key) continue;
    const std::string name_read = field == "restitution" ? "eps" : field;
    for (const std::string& name : python_swept) {
      const py::set read = reads[py::str(name)].cast<py::set>();
      if (read.contains(py::str(a.key)) || read.contains(py::str(name_read))) continue;
      warn("sweep: the Python law '" + name + "' never read params['" + name_read + "'] (nor params['" + a.key +
           "']), so its rows do not change along the swept key " + a.key +
           ": give its callables a `params` argument and use it");
    }
  }
  if (out) {  // what `hytrack sweep --out DIR` writes: sweep.csv and the heat maps
    SweepDefinition definition;
    definition.axes = grid.axes();
    for (const ControllerSpec& c : base.controllers) definition.controllers.push_back(c.name);
    std::vector<std::string> units;
    for (int i = 0; i < base.num_dofs(); ++i) units.push_back(base.model->CoordinateUnit(i));
    app::StagedDirectory staged(*out);
    app::SweepOutput output(staged.path(), definition, true, units);
    const std::size_t per_point = definition.controllers.size();
    std::string point;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      point += SweepCsvLine(rows[i]);
      if ((i + 1) % per_point == 0) {
        output.Add(point);
        point.clear();
      }
    }
    const std::string note = output.Finish(plots);
    staged.Commit();
    if (!note.empty()) warn(note);
  }
  return SweepColumns(grid, rows);
}

// A law (12) for the paper's plant with P and ε, whose V_a, V_b, V_c the helpers return
// exactly as the built-in law computes them.
DissipativeTrackingLaw PaperLaw(const std::vector<std::vector<double>>& P, double eps) {
  if (P.size() != 2 || P[0].size() != 2 || P[1].size() != 2) throw std::invalid_argument("P must be 2 x 2");
  Eigen::MatrixXd p(2, 2);
  p << P[0][0], P[0][1], P[1][0], P[1][1];
  const OneDofPlant plant(std::make_shared<StandardForce>(StandardForce::Gravity(10.0)), eps);
  const Eigen::MatrixXd gain = Eigen::MatrixXd::Constant(1, 1, 1.0);
  return DissipativeTrackingLaw(gain, gain, p, eps, ImpactLinearization::At(plant, Eigen::VectorXd::Zero(1)));
}

}  // namespace
}  // namespace hytrack

PYBIND11_MODULE(hytrack, m) {
  using namespace hytrack;
  m.doc() =
      "hytrack: tracking control of mechanical systems with a unilateral constraint and "
      "dissipative impacts (Biemond et al.). run() simulates a scenario, sweep() runs grids.";
  // ScenarioError: a scenario's refusal, with the set= values named as such.
  static py::exception<ScenarioFileError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioFileError& e) {
      scenario_error(AsSetKeyword(e.what()).c_str());
    }
  });

  m.def("run", &Run, py::kw_only(), py::arg("file") = py::none(), py::arg("text") = py::none(),
        py::arg("scenario") = py::none(), py::arg("set") = std::map<std::string, py::object>{},
        py::arg("controllers") = py::none(), py::arg("force") = py::none(),
        py::arg("feedforward") = py::none(), py::arg("laws") = py::none(), py::arg("out") = py::none(),
        py::arg("format") = std::vector<std::string>{"csv"}, py::arg("plots") = true,
        py::arg("model") = py::none(),
        R"doc(Run every law of a scenario, for a model of any n (or the plant alone).

The scenario is a YAML file (file=), YAML text (text=), a dict with the scenario-file keys
(scenario=), or the paper's Section V example when none is given; set= overrides keys with
numbers or words ({"gains.kp": 0.3, "gains.P": "synthesize", "x0.q.0": 0.6}); controllers=
selects laws, by name or as a scenario file's entries with options: ["pd", {"name":
"hybrid-pd", "detection_delay": 0.01}] (a dict replaces the scenario's controllers: list).

laws= adds tracking laws written in Python, {name: {"control": ..., "n_switching": k,
"switching": ..., "mode": ..., "n_modes": m, "watches": ..., "rates": ..., "breakpoints": [...]}}
(only control is required; any other key is refused)::

  control(t, r_q, r_v, r_a, q, v, M, h, mode) -> float, or one float per input
  switching(t, r_q, r_v, q, v) -> k floats
  rates(t, r_q, r_v, r_a, q, v, a) -> k floats (ds_i/dt along the field, a the plant's q'')
  mode(signs) -> int in [0, n_modes), signs a tuple of +1/-1
  watches(i, signs) -> bool (whether s_i can end the current mode)

with NumPy arrays r_q, r_v, r_a, q, v, h (n entries; r NaN without a reference) and M (n x n).
The paper's plant (1) may use its names: control(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode),
switching(t, r1, r2, x1, x2), rates(t, r1, r2, x1, x2, dr1, dr2, dx1, dx2) (a callable with a
parameter x1 or dx1). A callable that takes `params` also gets {"kp", "kd", "eps", "P", "n"} of
the law (floats for n = 1, arrays otherwise) and every value set= (or a sweep point) gives, by
key. The laws run after the scenario's unless controllers= names them; each is evaluated once
at the initial state, so a wrong definition raises ValueError naming it.

model= gives the model of a `model: {type: python}` scenario: {"n", "M": M(q) -> n x n,
"h": h(t, q, v) -> n, "g_N": g_N(q) -> float, "W": W(q) -> n (optional: central differences of
g_N otherwise, a given W is checked against them), "restitution"}. force= and feedforward=
replace the 1-DOF plant's f(t, x1, x2) and the reference's u_ff(t) by Python callables.
out= writes what `hytrack compare --out DIR` writes (summary.json, the CSVs, the event logs,
the figures unless plots=False, and results.mat when "mat" is in format=).

Returns {"scenario": {...}, "runs": {name: {"arc": {t, j_r, j_x, r_q, r_v, q, v (N x n),
u (N x m), lambda, g_N, contact, mode, sliding_mode, e_euclid, d_eps, V}, "events": [...],
"summary": {...}}}}, the arc's columns those of <law>.csv (no reference columns, j_r or errors
without a reference) and the summary its summary.json entry.
Raises ValueError (hytrack.ScenarioError) for bad input, naming the key, value and rule.
Ctrl-C during a run raises KeyboardInterrupt (checked every 4096 integrator steps).)doc");

  m.def("sweep", &Sweep, py::kw_only(), py::arg("file") = py::none(), py::arg("text") = py::none(),
        py::arg("scenario") = py::none(), py::arg("axes") = std::map<std::string, std::vector<double>>{},
        py::arg("controllers") = py::none(), py::arg("threads") = 1, py::arg("laws") = py::none(),
        py::arg("set") = std::map<std::string, py::object>{}, py::arg("model") = py::none(),
        py::arg("out") = py::none(), py::arg("plots") = true,
        R"doc(Run a sweep: axes maps an initial state (q1_0, v1_0, ...; x1_0 and x2_0 for the
paper's plant; x0.q.K) or any numeric scenario key to (lo, hi, n), inclusive; set= fixes keys at
every point (numbers or words: {"gains.P": "synthesize"}). Returns sweep.csv's columns in its
order, one entry per point and law in grid order (first axis slowest): the axis values,
controller, status, converged, verdict, d_eps_initial, d_eps_final, d_eps_ultimate,
time_to_converge, e_euclid_initial, e_euclid_final, reference_impact_count,
plant_impact_count, missed_impacts, extra_impacts, max_impact_mismatch, last_impact_mismatch,
contacts, sliding, end_time, theorem_two ("1", "0" or "n/a"), u_requested_max,
saturated_fraction, message. controllers=, laws= and model= as in run(); a Python law's
callables get each point's values in params, and a swept gain a Python law never reads is
warned about. A sweep of a Python law or model runs on one thread (each call holds the GIL),
with a warning when threads > 1. Ctrl-C raises KeyboardInterrupt once the points running
finish. out=DIR writes what `hytrack sweep --out DIR` writes (sweep.csv, and over two axes the
heat maps roa_<law> or map_<law>, drawn unless plots=False).)doc");

  m.def("lyapunov_functions",
        [](double r1, double r2, double x1, double x2, const std::vector<std::vector<double>>& P, double eps) {
          const Eigen::Vector3d v = PaperLaw(P, eps).LyapunovFunctions(Eigen::VectorXd::Constant(1, r1),
                                                                         Eigen::VectorXd::Constant(1, r2),
                                                                         Eigen::VectorXd::Constant(1, x1),
                                                                         Eigen::VectorXd::Constant(1, x2));
          return py::make_tuple(v(0), v(1), v(2));
        },
        py::arg("r1"), py::arg("r2"), py::arg("x1"), py::arg("x2"), py::arg("P"), py::arg("eps"),
        "(V_a, V_b, V_c) of (11) on the paper's plant, computed as the built-in law (12) computes them.");
  m.def("lyapunov_rates",
        [](double r1, double r2, double x1, double x2, double dr1, double dr2, double dx1, double dx2,
           const std::vector<std::vector<double>>& P, double eps) {
          // V̇ = 2 eᵀ P ė of each error, in the order of operations law (12)'s rates use, so that
          // their differences are its switching rates exactly.
          const DissipativeTrackingLaw law = PaperLaw(P, eps);
          const Eigen::MatrixXd& p = law.P();
          const double m = law.impact().Pi(1.0 / eps)(0, 0);  // G_ε⁻¹ = −1/ε on the paper's plant
          auto rate = [&](double e0, double e1, double d0, double d1) {
            return 2.0 * (e0 * (p(0, 0) * d0 + p(0, 1) * d1) + e1 * (p(1, 0) * d0 + p(1, 1) * d1));
          };
          return py::make_tuple(rate(x1 - r1, x2 - r2, dx1 - dr1, dx2 - dr2),
                                rate(x1 - m * r1, x2 - m * r2, dx1 - m * dr1, dx2 - m * dr2),
                                rate(m * x1 - r1, m * x2 - r2, m * dx1 - dr1, m * dx2 - dr2));
        },
        py::arg("r1"), py::arg("r2"), py::arg("x1"), py::arg("x2"), py::arg("dr1"), py::arg("dr2"),
        py::arg("dx1"), py::arg("dx2"), py::arg("P"), py::arg("eps"),
        "(dV_a/dt, dV_b/dt, dV_c/dt) along the field (dr, dx) on the paper's plant.");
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
  m.def("impact_configuration",
        [](const std::vector<double>& guess, const std::optional<std::string>& file, const std::optional<std::string>& text,
           const std::optional<py::dict>& scenario, const std::map<std::string, py::object>& set) {
          // The model alone: the scenario's reference (its q_impact may be what is sought) and
          // laws are not built.
          const Scenario s = Document(file, text, scenario).BuildModelAlone(Overrides(set));
          const ImpactConfiguration c = SolveImpactConfiguration(
              *s.model, Eigen::Map<const Eigen::VectorXd>(guess.data(), static_cast<Eigen::Index>(guess.size())));
          const auto array = [](const double* x, Eigen::Index n) {
            return py::array_t<double>(static_cast<py::ssize_t>(n), x);
          };
          py::dict d;
          d["q"] = array(c.q.data(), c.q.size());
          d["gap"] = c.gap;
          d["W"] = array(c.W.data(), c.W.size());
          d["iterations"] = c.iterations;
          d["converged"] = c.converged;
          return d;
        },
        py::arg("guess"), py::kw_only(), py::arg("file") = py::none(), py::arg("text") = py::none(),
        py::arg("scenario") = py::none(), py::arg("set") = std::map<std::string, py::object>{},
        "q* on the constraint, g_N(q*) = 0, near `guess` for the scenario's model (Newton's minimum-norm "
        "steps; the reference is not needed): {q, gap, W, iterations, converged}. As `hytrack check "
        "--solve-impact-configuration`; q* is a reference's q_impact.");
  m.def("multi_contact_impact",
        [](const Eigen::MatrixXd& M, const Eigen::MatrixXd& W, const Eigen::VectorXd& gaps, const Eigen::VectorXd& v,
           const Eigen::VectorXd& restitution) {
          const MultiContactImpactOutcome o = ApplyMultiContactImpact(M, W, gaps, v, restitution);
          py::dict d;
          d["solved"] = o.solved;
          d["message"] = o.message;
          d["involved"] = o.involved;
          d["impulse"] = o.impulse;
          d["v_post"] = o.v_post;
          d["normal_velocity_pre"] = o.normal_velocity_pre;
          d["normal_velocity_post"] = o.normal_velocity_post;
          d["energy_loss"] = o.energy_loss;
          d["rank"] = o.rank;
          return d;
        },
        py::arg("M"), py::arg("W"), py::arg("gaps"), py::arg("v"), py::arg("restitution"),
        "The simultaneous impact of several frictionless constraints (the generalised Newton law as an LCP "
        "in the impulses, solved exactly): M (n x n), W (m x n), the gaps g and restitutions (m), the "
        "velocity v before (n). Returns {solved, message, involved, impulse, v_post, normal_velocity_pre, "
        "normal_velocity_post, energy_loss, rank}. The simulator's models have one constraint; this is "
        "the law alone.");
  m.def("multi_contact_forces",
        [](const Eigen::MatrixXd& M, const Eigen::MatrixXd& W, const Eigen::VectorXd& gaps,
           const Eigen::VectorXd& normal_velocity, const Eigen::VectorXd& bias, const Eigen::VectorXd& force,
           const std::vector<int>& in_contact, double stabilization) {
          const MultiContactForceOutcome o =
              SolveMultiContactForces(M, W, gaps, normal_velocity, bias, force, in_contact, stabilization);
          py::dict d;
          d["solved"] = o.solved;
          d["message"] = o.message;
          d["in_contact"] = o.in_contact;
          d["lambda"] = o.lambda;
          d["acceleration"] = o.acceleration;
          d["normal_acceleration"] = o.normal_acceleration;
          d["lifting"] = o.lifting;
          d["rank"] = o.rank;
          return d;
        },
        py::arg("M"), py::arg("W"), py::arg("gaps"), py::arg("normal_velocity"), py::arg("bias"), py::arg("force"),
        py::arg("in_contact"), py::arg("stabilization") = 0.0,
        "The contact forces of the constraints in_contact under the applied force f = B u - h (the LCP at "
        "the acceleration level, solved exactly): M (n x n), W (m x n), the gaps, normal velocities W v "
        "and biases (dW/dt) v (m). Returns {solved, message, in_contact, lambda, acceleration, "
        "normal_acceleration, lifting, rank}; `lifting` holds the contacts that lift off.");
}

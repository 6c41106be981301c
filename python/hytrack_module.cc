// The Python module `hytrack` (pybind11): run scenarios and sweeps from Python and get the
// hybrid arc as NumPy arrays. See python/README section in the top-level README.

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
#include <pybind11/eval.h>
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
#include "hytrack/scenario/mechanical_scenario.h"
#include "hytrack/scenario/mechanical_sweep.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep.h"
#include "comparison_output.h"
#include "python_arcs.h"
#include "python_callables.h"
#include "comparison_report.h"
#include "staged_directory.h"

namespace py = pybind11;

namespace hytrack {
namespace {

using namespace python;  // the module's pieces (python_callables.h, python_arcs.h)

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

// set= values: numbers, or words where the scenario file takes one ("synthesize", "bdf").
std::vector<ScenarioOverride> Overrides(const std::map<std::string, py::object>& set) {
  std::vector<ScenarioOverride> o;
  for (const auto& [key, value] : set) {
    if (py::isinstance<py::str>(value)) {
      o.emplace_back(key, value.cast<std::string>());
    } else if (py::isinstance<py::float_>(value) || (py::isinstance<py::int_>(value) && !py::isinstance<py::bool_>(value))) {
      o.emplace_back(key, value.cast<double>());
    } else {
      throw std::invalid_argument("set['" + key + "'] = " + py::repr(value).cast<std::string>() +
                                  ". Violated constraint: a number or a word.");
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

py::dict Run(const std::optional<std::string>& file, const std::optional<std::string>& text,
             const std::optional<py::dict>& scenario, const std::map<std::string, py::object>& set,
             const py::object& controllers,
             const std::optional<py::function>& force, const std::optional<py::function>& feedforward,
             const std::optional<py::dict>& laws, const std::optional<std::string>& out,
             const std::vector<std::string>& format, bool plots, const std::optional<py::dict>& model) {
  // An n-DOF scenario (a top-level `model:` key): the MechanicalSimulator.
  {
    std::string yaml, source;
    if (file) {
      std::ifstream in(*file);
      if (!in) throw ScenarioFileError(*file + ": cannot be read (missing or not permitted)", "", 0);
      yaml.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      source = *file;
    } else if (text) {
      yaml = *text;
      source = "<text>";
    } else if (scenario) {
      yaml = py::module_::import("json").attr("dumps")(*scenario).cast<std::string>();
      source = "<scenario dict>";
    }
    if (!yaml.empty() && IsMechanicalScenario(yaml)) {
      if (force || feedforward || laws || out) {
        throw std::invalid_argument("an n-DOF scenario (model:) takes set=, model= and controllers= only");
      }
      const LawSelection selection = SelectionOf(controllers);
      std::vector<ScenarioOverride> overrides = Overrides(set);
      if (selection.entries) overrides.emplace_back("controllers", *selection.entries);
      MechanicalScenario s = LoadMechanicalScenario(yaml, source, overrides, model ? PythonMechanicalModel(*model) : nullptr);
      if (!controllers.is_none()) s.SelectLaws(selection.names);
      return RunMechanicalScenario(s);
    }
  }
  for (const std::string& f : format) {
    if (f != "csv" && f != "mat") {
      throw std::invalid_argument("format = '" + f + "'. Violated constraint: csv or mat.");
    }
  }
  const std::map<std::string, LawFactory> python_laws = PythonLaws(laws);
  std::set<std::string> python_names;
  for (const auto& [name, factory] : python_laws) python_names.insert(name);
  const LawSelection selection = SelectionOf(controllers, python_names);
  std::vector<ScenarioOverride> overrides = Overrides(set);
  std::vector<ScenarioOverride> with_list = overrides;
  if (selection.entries) with_list.emplace_back("controllers", *selection.entries);
  Scenario s = Document(file, text, scenario).Build(with_list);
  if (force) s.plant = std::make_shared<Plant>(PythonForce(*force, "force= f(t, x1, x2)"), s.plant->restitution());
  if (feedforward) {
    s.feedforward = PythonFeedforward(*feedforward);
    s.closed_form_reference = nullptr;  // a user u_ff has no known closed form
    s.reference_source = ReferenceSource::kIntegrated;
  }
  if (!controllers.is_none()) s.SelectControllers(selection.names);
  for (const auto& [name, factory] : python_laws) {
    bool listed = false;
    for (ControllerSpec& c : s.controllers) {
      if (c.name == name) {
        c.factory = factory;
        listed = true;
      }
    }
    if (controllers.is_none() && !listed) {  // no selection: run the Python laws after the scenario's
      ControllerSpec spec = s.SpecFor(name);
      spec.factory = factory;
      s.controllers.push_back(spec);
    }
  }
  for (ControllerSpec& c : s.controllers) c.parameters = NumericValues(overrides);
  std::string error;
  if (!s.IsValid(&error)) throw std::invalid_argument(error);
  // The arrays are returned in memory: at most 1e7 grid rows per run (about 1 GB of NumPy arrays).
  if (!CheckGridSize(s, 1e7, &error)) throw std::invalid_argument(error);
  ProbePythonPieces(s, force.has_value(), feedforward.has_value());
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
  for (const ControllerRun& r : runs) per[py::str(r.spec.name)] = RunToDict(r);
  result["runs"] = per;
  return result;
}

// Runs a sweep with the GIL released and collects its rows. Ctrl-C: the sink runs Python's
// signal handlers at each row; a KeyboardInterrupt stops the sweep (the points running finish)
// and is raised here.
template <typename Row>
std::vector<Row> CollectRows(const std::function<void(const std::function<void(const Row&)>&)>& sweep) {
  std::vector<Row> rows;
  struct Interrupted {};
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    try {
      sweep([&](const Row& r) {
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

// An n-DOF sweep as columns, as sweep.csv has them (MechanicalSweepCsvHeader).
py::dict MechanicalSweepColumns(const std::string& yaml, const std::string& source,
                                const std::map<std::string, std::vector<double>>& axes,
                                const py::object& controllers, int threads,
                                const std::map<std::string, py::object>& set) {
  MechanicalSweepOptions o;
  const LawSelection selection = SelectionOf(controllers);
  o.controllers = selection.names;
  o.fixed = Overrides(set);
  if (selection.entries) o.fixed.emplace_back("controllers", *selection.entries);
  for (const auto& [key, range] : axes) {
    if (range.size() != 3 || static_cast<double>(static_cast<int>(range[2])) != range[2]) {
      throw std::invalid_argument("axes['" + key + "'] must be (lo, hi, n) with an integer n");
    }
    o.axes.push_back(SweepAxis{key, range[0], range[1], static_cast<int>(range[2])});
  }
  o.threads = threads;
  const std::vector<MechanicalSweepRow> rows = CollectRows<MechanicalSweepRow>(
      [&](const std::function<void(const MechanicalSweepRow&)>& sink) { RunMechanicalSweep(yaml, source, o, sink); });
  py::dict result;
  for (std::size_t a = 0; a < o.axes.size(); ++a) {
    std::vector<double> v;
    for (const MechanicalSweepRow& r : rows) v.push_back(r.values[a]);
    result[py::str(o.axes[a].key)] = Column(v);
  }
  auto doubles = [&](double MechanicalSweepRow::*field) {
    std::vector<double> v;
    for (const MechanicalSweepRow& r : rows) v.push_back(r.*field);
    return Column(v);
  };
  auto longs = [&](long MechanicalSweepRow::*field) {
    std::vector<long> v;
    for (const MechanicalSweepRow& r : rows) v.push_back(r.*field);
    return py::array(py::cast(v));
  };
  std::vector<std::string> statuses, messages, laws;
  std::vector<bool> converged;
  for (const MechanicalSweepRow& r : rows) {
    laws.push_back(r.controller);
    statuses.push_back(r.status);
    messages.push_back(r.message);
    converged.push_back(r.converged);
  }
  result["controller"] = laws;
  result["status"] = statuses;
  result["converged"] = py::array(py::cast(converged));
  result["d_eps_final"] = doubles(&MechanicalSweepRow::d_eps_final);
  result["d_eps_initial"] = doubles(&MechanicalSweepRow::d_eps_initial);
  result["e_euclid_final"] = doubles(&MechanicalSweepRow::e_final);
  result["e_euclid_initial"] = doubles(&MechanicalSweepRow::e_initial);
  result["reference_impacts"] = longs(&MechanicalSweepRow::reference_impacts);
  result["plant_impacts"] = longs(&MechanicalSweepRow::plant_impacts);
  result["missed_impacts"] = longs(&MechanicalSweepRow::missed_impacts);
  result["extra_impacts"] = longs(&MechanicalSweepRow::extra_impacts);
  result["last_impact_mismatch"] = doubles(&MechanicalSweepRow::last_impact_mismatch);
  result["max_impact_mismatch"] = doubles(&MechanicalSweepRow::max_impact_mismatch);
  result["contacts"] = longs(&MechanicalSweepRow::contacts);
  result["sliding"] = longs(&MechanicalSweepRow::sliding);
  result["end_time"] = doubles(&MechanicalSweepRow::end_time);
  result["u_requested_max"] = doubles(&MechanicalSweepRow::u_requested_max);
  result["saturated_fraction"] = doubles(&MechanicalSweepRow::saturated_fraction);
  result["message"] = messages;
  return result;
}

py::dict Sweep(const std::optional<std::string>& file, const std::optional<std::string>& text,
               const std::optional<py::dict>& scenario,
               const std::map<std::string, std::vector<double>>& axes,
               const py::object& controllers, int threads,
               const std::optional<py::dict>& laws, const std::map<std::string, py::object>& set) {
  {
    // An n-DOF scenario (a top-level `model:` key): RunMechanicalSweep, computed-torque PD.
    std::string yaml, source;
    if (file) {
      std::ifstream in(*file);
      yaml.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      source = *file;
    } else if (text) {
      yaml = *text;
      source = "<text>";
    }
    if (!yaml.empty() && IsMechanicalScenario(yaml)) {
      if (laws) throw std::invalid_argument("an n-DOF sweep takes axes=, set=, controllers= and threads= (laws= are 1-DOF)");
      return MechanicalSweepColumns(yaml, source, axes, controllers, threads, set);
    }
  }
  ScenarioDocument doc = Document(file, text, scenario);
  SweepOptions o;
  py::dict reads;
  o.extra_laws = PythonLaws(laws, &reads);
  std::set<std::string> python_names;
  for (const auto& [name, factory] : o.extra_laws) python_names.insert(name);
  const LawSelection selection = SelectionOf(controllers, python_names);
  std::vector<ScenarioOverride> fixed = Overrides(set);
  if (selection.entries) fixed.emplace_back("controllers", *selection.entries);
  doc.Fix(fixed);
  for (const auto& [key, range] : axes) {
    if (range.size() != 3) {
      throw std::invalid_argument("axes['" + key + "'] must be (lo, hi, n)");
    }
    SweepAxis a{key, range[0], range[1], static_cast<int>(range[2])};
    if (static_cast<double>(a.n) != range[2]) throw std::invalid_argument("axes['" + key + "']: n must be an integer");
    o.axes.push_back(a);
  }
  o.controllers = selection.names;
  o.threads = threads;
  const Scenario base = doc.Build();
  std::vector<std::string> swept = selection.names;
  if (swept.empty()) {
    for (const ControllerSpec& c : base.controllers) swept.push_back(c.name);
  }
  std::vector<std::string> python_swept;
  for (const std::string& name : swept) {
    if (o.extra_laws.count(name)) python_swept.push_back(name);
  }
  const py::object warn = py::module_::import("warnings").attr("warn");
  // Each call of a Python law takes the GIL: threads would only take turns at it, and contend
  // for it (measured 70x slower on 2 threads, bench/python_law_threads.py).
  if (!python_swept.empty() && o.threads > 1) {
    warn("sweep(threads=" + std::to_string(o.threads) + "): the Python law '" + python_swept.front() +
         "' holds the GIL at every call, so the sweep runs on one thread (more would be slower, not faster)");
    o.threads = 1;
  }
  const std::vector<SweepRow> rows = CollectRows<SweepRow>(
      [&](const std::function<void(const SweepRow&)>& sink) { RunSweep(doc, o, sink); });
  const SweepGrid grid(o, base.x0);
  // A swept gain that a Python law never read changes nothing in its rows: say so.
  for (const SweepAxis& a : grid.axes()) {
    if (a.n < 2 || a.key == "x1_0" || a.key == "x2_0") continue;
    const std::string field = a.key.substr(a.key.rfind('.') + 1);
    const bool law_key = a.key.rfind("gains.", 0) == 0 || a.key.rfind("controllers.", 0) == 0;
    for (const std::string& name : python_swept) {
      const py::set read = reads[py::str(name)].cast<py::set>();
      const bool used = read.contains(py::str(a.key)) ||
                        (law_key && (read.contains(py::str(field == "restitution" ? "eps" : field))));
      if (law_key && !used) {
        warn("sweep: the Python law '" + name + "' never read params['" + (field == "restitution" ? "eps" : field) +
             "'] (nor params['" + a.key + "']), so its rows do not change along the swept key " + a.key +
             ": give its callables a `params` argument and use it");
      }
    }
  }
  py::dict result;
  for (std::size_t a = 0; a < grid.axes().size(); ++a) {
    std::vector<double> v;
    for (const SweepRow& r : rows) v.push_back(r.values[a]);
    result[py::str(grid.axes()[a].key)] = Column(v);
  }
  // Every column of the command line's sweep.csv, in its order, plus the message.
  std::vector<std::string> names, statuses, theorem_two, messages;
  std::vector<double> d_final, d_initial, max_mismatch, final_mismatch, end_time, ultimate, u_max, saturated;
  std::vector<bool> converged;
  std::vector<int> impacts, ref_impacts, missed, extra;
  for (const SweepRow& r : rows) {
    names.push_back(r.controller);
    statuses.push_back(r.status);
    converged.push_back(r.converged);
    d_final.push_back(r.d_eps_final);
    impacts.push_back(r.plant_impacts);
    max_mismatch.push_back(r.max_impact_mismatch);
    d_initial.push_back(r.d_eps_initial);
    ref_impacts.push_back(r.reference_impacts);
    missed.push_back(r.missed_impacts);
    extra.push_back(r.extra_impacts);
    final_mismatch.push_back(r.final_impact_mismatch);
    end_time.push_back(r.end_time);
    theorem_two.push_back(r.theorem_two);
    ultimate.push_back(r.d_eps_ultimate);
    u_max.push_back(r.u_requested_max);
    saturated.push_back(r.saturated_fraction);
    messages.push_back(r.message);
  }
  result["controller"] = names;
  result["status"] = statuses;
  result["converged"] = py::array(py::cast(converged));
  result["d_eps_final"] = Column(d_final);
  result["plant_impacts"] = py::array(py::cast(impacts));
  result["max_impact_mismatch"] = Column(max_mismatch);
  result["d_eps_initial"] = Column(d_initial);
  result["reference_impacts"] = py::array(py::cast(ref_impacts));
  result["missed_impacts"] = py::array(py::cast(missed));
  result["extra_impacts"] = py::array(py::cast(extra));
  result["final_impact_mismatch"] = Column(final_mismatch);
  result["end_time"] = Column(end_time);
  result["theorem_two"] = theorem_two;
  result["d_eps_ultimate"] = Column(ultimate);
  result["u_requested_max"] = Column(u_max);
  result["saturated_fraction"] = Column(saturated);
  std::vector<std::string> verdicts;
  std::vector<double> to_converge;
  for (const SweepRow& r : rows) {
    verdicts.push_back(r.verdict);
    to_converge.push_back(r.time_to_converge);
  }
  result["verdict"] = verdicts;
  result["time_to_converge"] = Column(to_converge);
  result["message"] = messages;
  return result;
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
        py::arg("scenario") = py::none(), py::arg("set") = std::map<std::string, py::object>{},
        py::arg("controllers") = py::none(), py::arg("force") = py::none(),
        py::arg("feedforward") = py::none(), py::arg("laws") = py::none(), py::arg("out") = py::none(),
        py::arg("format") = std::vector<std::string>{"csv"}, py::arg("plots") = true,
        py::arg("model") = py::none(),
        R"doc(Run every controller of a scenario.

The scenario is a YAML file (file=), YAML text (text=), a dict with the scenario-file keys
(scenario=), or the paper's Section V example when none is given; set= overrides keys with
numbers or words ({"gains.kp": 0.3, "gains.P": "synthesize"}); controllers= selects laws, by
name or as a scenario file's entries with options: ["pd", {"name": "hybrid-pd",
"detection_delay": 0.01}] (a dict replaces the scenario's controllers: list with these entries).
force= replaces f by a Python callable f(t, x1, x2) -> float and feedforward= u_ff by a callable
u_ff(t) -> float (or u_ff(t, x1, x2)): the slow path (one Python call per evaluation).
laws= adds tracking laws defined in Python, {name: {"control": ..., "n_switching": n,
"switching": ..., "mode": ..., "n_modes": m, "watches": ..., "rates": ...}} (only control is
required; any other key is refused):
  control(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode) -> float
  switching(t, r1, r2, x1, x2) -> n_switching floats
  mode(signs) -> int in [0, n_modes), signs a tuple of +1/-1 (the sign of each switching
    function, 0 counting as +1); called for every combination when the law is defined
  rates(t, r1, r2, x1, x2, dr1, dr2, dx1, dx2) -> n_switching floats (ds_i/dt along the field)
  watches(i, signs) -> bool (whether s_i can end the current mode)
A callable that takes a `params` argument also gets params: {"kp", "kd", "eps", "P"} of the law
and every value set= (or a sweep point) gives, by key ("gains.kp", "x1_0", ...). The laws run after
the scenario's unless controllers= names them. Each is evaluated once at the initial state before
the run, so a wrong definition raises ValueError naming the law.
out= writes what `hytrack compare --out DIR` writes (summary.json, the CSVs, the event logs,
the figures unless plots=False, and results.mat when "mat" is in format=).

An n-DOF scenario (a top-level model: key) whose model is {type: python} takes model= {"n",
"M": M(q) -> n x n, "h": h(t, q, v) -> n, "g_N": g_N(q) -> float, "W": W(q) -> n (optional:
central differences of g_N otherwise, and a given W is checked against them), "restitution"},
q and v NumPy arrays; its arc has N x n arrays r_q, r_v, q, v, u.

Returns {"scenario": {...}, "runs": {name: {"arc": {t, j_r, j_x, r (N x 2), x (N x 2), u, lambda,
mode, sliding_mode, e_euclid, d_eps, V}, "events": [...], "summary": {...}}}}.
Raises ValueError (hytrack.ScenarioError) for bad input, naming the key, value and rule.
Ctrl-C during a run raises KeyboardInterrupt (checked every 4096 integrator steps).)doc");

  m.def("sweep", &Sweep, py::kw_only(), py::arg("file") = py::none(), py::arg("text") = py::none(),
        py::arg("scenario") = py::none(),
        py::arg("axes") = std::map<std::string, std::vector<double>>{},
        py::arg("controllers") = py::none(), py::arg("threads") = 1,
        py::arg("laws") = py::none(), py::arg("set") = std::map<std::string, py::object>{},
        R"doc(Run a sweep: axes maps "x1_0", "x2_0" or any numeric scenario key to (lo, hi, n)
(inclusive); set= fixes keys at every point (numbers or words: {"gains.P": "synthesize"}).
Returns every column of the command line's sweep.csv as NumPy arrays or lists (one entry per
point and controller, in grid order): the axis values, controller, status, converged,
d_eps_final, plant_impacts, max_impact_mismatch, d_eps_initial, reference_impacts,
missed_impacts, extra_impacts, final_impact_mismatch, end_time, theorem_two ("1", "0" or
"n/a"), d_eps_ultimate, u_requested_max, saturated_fraction, verdict, time_to_converge, and the
message. For an n-DOF scenario (a top-level model: key; axes over any numeric key, e.g.
"x0.q.0") the columns are those of its sweep.csv: the axis values, controller, status,
converged, d_eps_final, d_eps_initial, e_euclid_final, e_euclid_initial, reference_impacts, plant_impacts, missed_impacts,
extra_impacts, last_impact_mismatch, max_impact_mismatch, contacts, sliding, end_time, u_requested_max,
saturated_fraction, message; set= fixes keys at every point there too. controllers= as in run()
(names, or dicts with a law's options). laws= as in run(); name them in controllers= to sweep them. A Python law's callables get
each point's values in params; a swept gain that a Python law never reads is warned about. A
sweep of a Python law runs on one thread (each call holds the GIL), with a warning when
threads > 1. Ctrl-C raises KeyboardInterrupt once the points running finish.)doc");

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

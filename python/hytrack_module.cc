// The Python module `hytrack` (pybind11): run scenarios and sweeps from Python and get the
// hybrid arc as NumPy arrays. See python/README section in the top-level README.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <functional>
#include <map>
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
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep.h"
#include "comparison_output.h"
#include "comparison_report.h"
#include "staged_directory.h"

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

// The `params` a Python law's callables get (when they take a `params` argument): a dict that
// records which keys were read, so that a sweep can say when its axis is read by no law.
py::object ParamsClass() {
  static py::object cls;
  if (!cls) {
    py::dict scope;
    py::exec(R"(
class Params(dict):
    """The law's gains and the values set for this run; reads are recorded in .read."""
    def __init__(self, values, read):
        super().__init__(values)
        self.read = read
    def __getitem__(self, key):
        self.read.add(key)
        return super().__getitem__(key)
    def get(self, key, default=None):
        self.read.add(key)
        return super().get(key, default)
)", scope);
    cls = scope["Params"];
  }
  return cls;
}

// Whether callable `f` takes a keyword argument `params` (or **kwargs).
bool TakesParams(const py::object& f) {
  if (f.is_none()) return false;
  try {
    const py::object sig = py::module_::import("inspect").attr("signature")(f);
    for (const auto& item : sig.attr("parameters").attr("values")()) {
      const std::string name = item.attr("name").cast<std::string>();
      const std::string kind = py::str(item.attr("kind")).cast<std::string>();
      if (name == "params" || kind == "VAR_KEYWORD") return true;
    }
  } catch (const py::error_already_set&) {
    return false;  // a builtin without a signature: called without params
  }
  return false;
}

// A tracking law defined in Python: a dict of callables (README "Python", your own law)
//   control(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode[, params]) -> float   (required)
//   switching(t, r1, r2, x1, x2[, params]) -> n_switching floats           (optional)
//   mode(signs[, params]) -> int in [0, n_modes), signs a tuple of ±1       (optional, default 0)
//   rates(t, r1, r2, x1, x2, dr1, dr2, dx1, dx2[, params]) -> n floats      (optional: ṡ along a field)
//   watches(i, signs[, params]) -> bool: whether s_i can end the mode       (optional, default True)
// `params` is {"kp", "kd", "eps", "P", and every key set for the run or the sweep point}.
// Every call takes the GIL: the slow path.
class PythonLaw final : public TrackingController {
 public:
  PythonLaw(std::string name, py::dict definition, const ControllerSpec& spec, py::object reads)
      : name_(std::move(name)), restitution_(spec.gains.restitution) {
    py::gil_scoped_acquire gil;
    static const std::vector<std::string> kKeys = {"control", "switching", "n_switching", "mode",
                                                   "n_modes", "watches", "rates"};
    std::string known;
    for (const std::string& k : kKeys) known += (known.empty() ? "" : ", ") + k;
    for (const auto& [key, value] : definition) {
      const std::string k = py::str(key).cast<std::string>();
      if (std::find(kKeys.begin(), kKeys.end(), k) == kKeys.end()) {
        Refuse("['" + k + "']", "a known key: " + known);
      }
    }
    auto callable = [&](const char* key) {
      if (!definition.contains(key)) return py::object(py::none());
      py::object f = definition[key];
      if (!PyCallable_Check(f.ptr())) Refuse(std::string("['") + key + "'] = " + Repr(f), "a callable");
      return f;
    };
    auto integer = [&](const char* key, long fallback) {
      if (!definition.contains(key)) return fallback;
      py::object v = definition[key];
      if (!py::isinstance<py::int_>(v) || py::isinstance<py::bool_>(v)) {
        Refuse(std::string("['") + key + "'] = " + Repr(v), "an integer");
      }
      return v.cast<long>();
    };
    control_ = callable("control");
    if (control_.is_none()) Refuse("['control']", "given (control(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode) -> float)");
    switching_ = callable("switching");
    mode_ = callable("mode");
    rates_ = callable("rates");
    watches_ = callable("watches");
    const long n = integer("n_switching", 0);
    if (n < 0 || n > 16 || (n > 0 && switching_.is_none())) {
      Refuse("['n_switching'] = " + std::to_string(n), "0 <= n_switching <= 16, with a 'switching' callable when > 0");
    }
    n_ = static_cast<int>(n);
    const long modes = integer("n_modes", mode_.is_none() ? 1 : (1L << n_));
    if (modes < 1) Refuse("['n_modes'] = " + std::to_string(modes), "n_modes >= 1");
    n_modes_ = static_cast<int>(modes);
    // params: the law's gains and the values set for this run.
    py::dict values;
    values["kp"] = spec.gains.kp;
    values["kd"] = spec.gains.kd;
    values["eps"] = spec.gains.restitution;
    values["P"] = py::make_tuple(py::make_tuple(spec.gains.P(0, 0), spec.gains.P(0, 1)),
                                 py::make_tuple(spec.gains.P(1, 0), spec.gains.P(1, 1)));
    for (const auto& [key, value] : spec.parameters) values[py::str(key)] = value;
    params_ = ParamsClass()(values, reads.is_none() ? py::object(py::set()) : reads);
    for (const py::object* f : {&control_, &switching_, &mode_, &rates_, &watches_}) takes_params_.push_back(TakesParams(*f));
    // Every sign combination must have a mode, as a YAML law's must.
    if (!mode_.is_none()) {
      std::vector<int> signs(static_cast<std::size_t>(n_));
      for (long combo = 0; combo < (1L << n_); ++combo) {
        for (int i = 0; i < n_; ++i) signs[static_cast<std::size_t>(i)] = (combo >> i) & 1 ? -1 : 1;
        ModeFromSignsLocked(signs.data(), true);
      }
    }
  }
  ~PythonLaw() override {
    py::gil_scoped_acquire gil;
    control_ = switching_ = mode_ = rates_ = watches_ = params_ = py::object();
  }

  std::string Name() const override { return name_; }
  double Restitution() const override { return restitution_; }
  int NumSwitchingFunctions() const override { return n_; }
  void SwitchingFunctions(double t, const State& r, const State& x, double* s) const override {
    py::gil_scoped_acquire gil;
    Values(Call(switching_, 1, "switching", t, r(0), r(1), x(0), x(1)), "switching", s);
  }
  bool SwitchingRates(double t, const State& r, const State& x, const State& dr, const State& dx,
                      double* s_dot) const override {
    if (rates_.is_none()) return false;
    py::gil_scoped_acquire gil;
    Values(Call(rates_, 3, "rates", t, r(0), r(1), x(0), x(1), dr(0), dr(1), dx(0), dx(1)), "rates", s_dot);
    return true;
  }
  bool Watches(int i, const int* signs) const override {
    if (watches_.is_none()) return true;
    py::gil_scoped_acquire gil;
    const py::object w = Call(watches_, 4, "watches", i, Signs(signs));
    try {
      return w.cast<bool>();
    } catch (const py::cast_error&) {
      throw std::runtime_error(Where("watches") + " returned " + Repr(w) + ", not a bool");
    }
  }
  int ModeFromSigns(const int* signs) const override {
    if (mode_.is_none()) return 0;
    py::gil_scoped_acquire gil;
    return ModeFromSignsLocked(signs, false);
  }
  double Control(double t, const State& r, const State& x, const ModelTerms& m, int mode) const override {
    py::gil_scoped_acquire gil;
    const py::object value = Call(control_, 0, "control", t, r(0), r(1), x(0), x(1), m.f_r, m.f_x, m.u_ff, mode);
    double u = 0.0;
    try {
      if (py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value)) throw py::cast_error();
      u = value.cast<double>();
    } catch (const py::cast_error&) {
      throw std::runtime_error(Where("control") + " returned " + Repr(value) + " at t = " + FormatShortest(t) +
                               ", not a float");
    }
    if (!std::isfinite(u)) {
      throw std::runtime_error(Where("control") + " returned " + FormatShortest(u) + " at t = " + FormatShortest(t));
    }
    return u;
  }

 private:
  [[noreturn]] void Refuse(const std::string& field, const std::string& rule) const {
    throw std::invalid_argument("laws['" + name_ + "']" + field + ". Violated constraint: " + rule + ".");
  }
  std::string Where(const char* what) const { return "law '" + name_ + "': " + what + "()"; }
  static std::string Repr(const py::handle& v) { return py::repr(v).cast<std::string>(); }
  py::tuple Signs(const int* signs) const {
    py::tuple t(n_);
    for (int k = 0; k < n_; ++k) t[k] = signs[k];
    return t;
  }
  // With the GIL held. `refuse` set: a bad mode is a bad definition (std::invalid_argument).
  int ModeFromSignsLocked(const int* signs, bool refuse) const {
    const py::tuple t = Signs(signs);
    const py::object m = Call(mode_, 2, "mode", t);
    const bool integer = py::isinstance<py::int_>(m) && !py::isinstance<py::bool_>(m);
    const long mode = integer ? m.cast<long>() : -1;
    if (!integer || mode < 0 || mode >= n_modes_) {
      const std::string message = Where("mode") + " returned " + Repr(m) + " for the signs " + Repr(t) +
                                  ". Violated constraint: an integer in [0, n_modes = " + std::to_string(n_modes_) +
                                  ") (give 'n_modes' for more modes).";
      if (refuse) throw std::invalid_argument(message);
      throw std::runtime_error(message);
    }
    return static_cast<int>(mode);
  }
  template <typename... Args>
  py::object Call(const py::object& f, int which, const char* what, Args... args) const {
    try {
      if (takes_params_[static_cast<std::size_t>(which)]) return f(args..., py::arg("params") = params_);
      return f(args...);
    } catch (py::error_already_set& e) {
      throw std::runtime_error(Where(what) + " raised " + e.what());
    }
  }
  void Values(const py::object& result, const char* what, double* out) const {
    py::sequence seq;
    try {
      if (py::isinstance<py::str>(result)) throw py::cast_error();
      seq = result.cast<py::sequence>();
    } catch (const py::cast_error&) {
      throw std::runtime_error(Where(what) + " returned " + Repr(result) + ", not a sequence of " +
                               std::to_string(n_) + " floats");
    }
    if (static_cast<int>(py::len(seq)) != n_) {
      throw std::runtime_error(Where(what) + " returned " + std::to_string(py::len(seq)) +
                               " values. Violated constraint: n_switching = " + std::to_string(n_) + " values.");
    }
    for (int i = 0; i < n_; ++i) {
      try {
        out[i] = seq[i].cast<double>();
      } catch (const py::cast_error&) {
        throw std::runtime_error(Where(what) + " returned " + Repr(seq[i]) + " as value " + std::to_string(i) +
                                 ", not a float");
      }
    }
  }

  std::string name_;
  double restitution_;
  int n_ = 0;
  int n_modes_ = 1;
  py::object control_, switching_, mode_, rates_, watches_, params_;
  std::vector<bool> takes_params_;  // control, switching, mode, rates, watches
};

using LawFactory = std::function<std::shared_ptr<const TrackingController>(const ControllerSpec&)>;

// Python laws by name; `reads` gets, per law, the set of params keys its callables read.
std::map<std::string, LawFactory> PythonLaws(const std::optional<py::dict>& laws, py::dict* reads = nullptr) {
  std::map<std::string, LawFactory> out;
  if (!laws) return out;
  for (const auto& [key, value] : *laws) {
    const std::string name = key.cast<std::string>();
    if (ControllerRegistry::BuiltIn().Contains(name)) {
      throw std::invalid_argument("laws['" + name + "']: a Python law needs a name of its own, not one of " +
                                  ControllerRegistry::BuiltIn().NameList());
    }
    if (!py::isinstance<py::dict>(value)) {
      throw std::invalid_argument("laws['" + name + "'] = " + py::repr(value).cast<std::string>() +
                                  ". Violated constraint: a dict {control, switching, n_switching, mode, ...}.");
    }
    const py::dict definition = value.cast<py::dict>();
    py::set read;
    if (reads != nullptr) (*reads)[py::str(name)] = read;
    ControllerSpec defaults;
    PythonLaw check(name, definition, defaults, py::set());  // refuses a bad definition now
    py::object shared = read;
    auto holder = std::make_shared<py::object>(shared);
    out[name] = [name, definition, holder](const ControllerSpec& spec) {
      py::gil_scoped_acquire gil;  // copying the dict takes a reference
      return std::make_shared<PythonLaw>(name, definition, spec, *holder);
    };
  }
  return out;
}

// A Python callable u_ff(t) (or u_ff(t, x1, x2)) as a feedforward; errors name "feedforward".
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

// Evaluates each Python law and force once at the start, so that a wrong definition is a
// ValueError naming the law before anything runs, not a model_failure in the middle.
void ProbePythonPieces(const Scenario& s, bool python_force, bool python_feedforward) {
  auto value_error = [](const std::string& what) { throw std::invalid_argument(what); };
  double f_r = 0.0, f_x = 0.0, u_ff = 0.0;
  try {
    f_r = s.plant->force().Value(s.t0, s.r0(0), s.r0(1), s.plant->force().Piece(s.t0, s.t_end));
    f_x = s.plant->force().Value(s.t0, s.x0(0), s.x0(1), s.plant->force().Piece(s.t0, s.t_end));
    if (s.feedforward) u_ff = s.feedforward->Value(s.t0, s.r0(0), s.r0(1), s.feedforward->Piece(s.t0, s.t_end));
  } catch (const std::exception& e) {
    if (python_force || python_feedforward) value_error(e.what());
  }
  for (const ControllerSpec& spec : s.controllers) {
    if (!spec.factory) continue;
    try {
      const std::shared_ptr<const TrackingController> law = spec.factory(spec);
      std::vector<double> sw(static_cast<std::size_t>(law->NumSwitchingFunctions()));
      if (!sw.empty()) law->SwitchingFunctions(s.t0, s.r0, s.x0, sw.data());
      const int mode = law->SelectMode(s.t0, s.r0, s.x0);
      law->Control(s.t0, s.r0, s.x0, ModelTerms{f_r, f_x, u_ff}, mode);
    } catch (const std::exception& e) {
      value_error(e.what() + std::string(" (at the initial state t = ") + FormatShortest(s.t0) + ")");
    }
  }
}

// An n-DOF scenario's run as {"scenario": {...}, "runs": {"pd": {"arc": {t, j_r, j_x, r_q, r_v,
// q, v, u (N × n), lambda, g_N, contact}, "events": [...], "summary": {...}}}}.
py::dict RunMechanicalScenario(const MechanicalScenario& s) {
  MechanicalResult r;
  {
    py::gil_scoped_release release;
    r = MechanicalSimulator(s.solver).Simulate(s.problem);
  }
  const auto rows = static_cast<py::ssize_t>(r.samples.size());
  const py::ssize_t n = s.problem.model->num_dofs();
  py::array_t<double> t(rows), lambda(rows), gap(rows);
  py::array_t<int> j_r(rows), j_x(rows), contact(rows);
  std::vector<py::array_t<double>> blocks;
  for (int b = 0; b < 5; ++b) blocks.emplace_back(std::vector<py::ssize_t>{rows, n});
  for (py::ssize_t k = 0; k < rows; ++k) {
    const MechanicalSample& x = r.samples[static_cast<std::size_t>(k)];
    t.mutable_data()[k] = x.t;
    lambda.mutable_data()[k] = x.lambda;
    gap.mutable_data()[k] = x.gap;
    j_r.mutable_data()[k] = x.j_r;
    j_x.mutable_data()[k] = x.j_x;
    contact.mutable_data()[k] = x.contact ? 1 : 0;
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
  py::list events;
  for (const MechanicalEvent& e : r.events) {
    py::dict d;
    d["t"] = e.t;
    d["kind"] = ToString(e.kind);
    d["copy"] = ToString(e.copy);
    d["j_r"] = e.j_r;
    d["j_x"] = e.j_x;
    d["value"] = e.value;
    events.append(d);
  }
  py::dict summary;
  summary["status"] = ToString(r.status);
  summary["message"] = r.message;
  summary["end_time"] = r.end_time;
  const TrackingEvaluation m = EvaluateImpacts(r, s.problem.t0, s.problem.t_end);
  summary["reference_impacts"] = m.reference_impacts;  // as summary.json lists them
  summary["plant_impacts"] = m.plant_impacts;
  summary["missed_impacts"] = m.missed_impacts;
  summary["extra_impacts"] = m.extra_impacts;
  summary["contact_drift"] = py::make_tuple(r.contact_gap_drift, r.contact_velocity_drift);
  summary["u_requested_max"] = r.u_requested_max;
  summary["saturated_fraction"] = r.saturated_fraction;
  py::dict run;
  run["controller"] = "pd";
  run["arc"] = arc;
  run["events"] = events;
  run["summary"] = summary;
  py::dict scenario;
  scenario["name"] = s.name;
  scenario["model"] = s.problem.model->Describe();
  scenario["n"] = n;
  py::dict runs;
  runs["pd"] = run;
  py::dict result;
  result["scenario"] = scenario;
  result["runs"] = runs;
  return result;
}

py::dict Run(const std::optional<std::string>& file, const std::optional<std::string>& text,
             const std::optional<py::dict>& scenario, const std::map<std::string, py::object>& set,
             const std::optional<std::vector<std::string>>& controllers,
             const std::optional<py::function>& force, const std::optional<py::function>& feedforward,
             const std::optional<py::dict>& laws, const std::optional<std::string>& out,
             const std::vector<std::string>& format, bool plots) {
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
        throw std::invalid_argument("an n-DOF scenario (model:) takes set= and controllers=['pd'] only so far");
      }
      return RunMechanicalScenario(LoadMechanicalScenario(yaml, source, Overrides(set)));
    }
  }
  for (const std::string& f : format) {
    if (f != "csv" && f != "mat") {
      throw std::invalid_argument("format = '" + f + "'. Violated constraint: csv or mat.");
    }
  }
  const std::vector<ScenarioOverride> overrides = Overrides(set);
  Scenario s = Document(file, text, scenario).Build(overrides);
  const std::map<std::string, LawFactory> python_laws = PythonLaws(laws);
  if (force) s.plant = std::make_shared<Plant>(PythonForce(*force, "force= f(t, x1, x2)"), s.plant->restitution());
  if (feedforward) {
    s.feedforward = PythonFeedforward(*feedforward);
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

py::dict Sweep(const std::optional<std::string>& file, const std::optional<std::string>& text,
               const std::optional<py::dict>& scenario,
               const std::map<std::string, std::vector<double>>& axes,
               const std::vector<std::string>& controllers, int threads,
               const std::optional<py::dict>& laws, const std::map<std::string, py::object>& set) {
  ScenarioDocument doc = Document(file, text, scenario);
  doc.Fix(Overrides(set));
  SweepOptions o;
  py::dict reads;
  o.extra_laws = PythonLaws(laws, &reads);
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
  const Scenario base = doc.Build();
  std::vector<std::string> swept = controllers;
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
        R"doc(Run every controller of a scenario.

The scenario is a YAML file (file=), YAML text (text=), a dict with the scenario-file keys
(scenario=), or the paper's Section V example when none is given; set= overrides keys with
numbers or words ({"gains.kp": 0.3, "gains.P": "synthesize"}); controllers= selects laws.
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

Returns {"scenario": {...}, "runs": {name: {"arc": {t, j_r, j_x, r (N x 2), x (N x 2), u, lambda,
mode, sliding_mode, e_euclid, d_eps, V}, "events": [...], "summary": {...}}}}.
Raises ValueError (hytrack.ScenarioError) for bad input, naming the key, value and rule.
Ctrl-C during a run raises KeyboardInterrupt (checked every 4096 integrator steps).)doc");

  m.def("sweep", &Sweep, py::kw_only(), py::arg("file") = py::none(), py::arg("text") = py::none(),
        py::arg("scenario") = py::none(),
        py::arg("axes") = std::map<std::string, std::vector<double>>{},
        py::arg("controllers") = std::vector<std::string>{}, py::arg("threads") = 1,
        py::arg("laws") = py::none(), py::arg("set") = std::map<std::string, py::object>{},
        R"doc(Run a sweep: axes maps "x1_0", "x2_0" or any numeric scenario key to (lo, hi, n)
(inclusive); set= fixes keys at every point (numbers or words: {"gains.P": "synthesize"}).
Returns every column of the command line's sweep.csv as NumPy arrays or lists (one entry per
point and controller, in grid order): the axis values, controller, status, converged,
d_eps_final, plant_impacts, max_impact_mismatch, d_eps_initial, reference_impacts,
missed_impacts, extra_impacts, final_impact_mismatch, end_time, theorem_two ("1", "0" or
"n/a"), d_eps_ultimate, u_requested_max, saturated_fraction, verdict, time_to_converge, and the
message. laws= as in run(); name them in controllers= to sweep them. A Python law's callables get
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

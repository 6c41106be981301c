#include "python_callables.h"

#include <algorithm>
#include <cmath>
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
#include <pybind11/eigen.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/models/callable_force.h"
#include "hytrack/models/callable_mechanical_model.h"
#include "hytrack/models/validation.h"

namespace py = pybind11;

namespace hytrack::python {
namespace {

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

}  // namespace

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

// Python laws by name; `reads` gets, per law, the set of params keys its callables read.
std::map<std::string, LawFactory> PythonLaws(const std::optional<py::dict>& laws, py::dict* reads) {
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

}  // namespace hytrack::python

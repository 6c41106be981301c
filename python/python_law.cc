#include "python_law.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "hytrack/models/expression_force.h"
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

std::string Repr(const py::handle& v) { return py::repr(v).cast<std::string>(); }

// A callable of the definition: whether it takes `params` and which form its arguments have.
struct Callable {
  py::object f;
  bool params = false;
  bool one_dof = false;  // the paper plant's names (x1, x2, …)
  bool given() const { return f && !f.is_none(); }
};

Callable Inspect(py::object f, const char* one_dof_name) {
  Callable c;
  c.f = std::move(f);
  if (!c.given()) return c;
  try {
    const py::object sig = py::module_::import("inspect").attr("signature")(c.f);
    for (const auto& item : sig.attr("parameters").attr("values")()) {
      const std::string name = item.attr("name").cast<std::string>();
      const std::string kind = py::str(item.attr("kind")).cast<std::string>();
      if (name == "params" || kind == "VAR_KEYWORD") c.params = true;
      if (name == one_dof_name) c.one_dof = true;
    }
  } catch (const py::error_already_set&) {
    // a builtin without a signature: called without params, in the general form
  }
  return c;
}

const std::vector<std::string>& Keys() {
  static const std::vector<std::string> keys = {"control", "switching", "n_switching", "mode",
                                                "n_modes", "watches", "rates", "breakpoints"};
  return keys;
}

// The definition, checked: its callables, counts and breakpoints. Refuse() throws
// std::invalid_argument naming laws['NAME']['KEY'], the value and the rule.
struct Definition {
  std::string name;
  Callable control, switching, mode, rates, watches;
  int n_switching = 0;
  int n_modes = 1;
  BreakpointSchedule breakpoints;

  [[noreturn]] void Refuse(const std::string& field, const std::string& rule) const {
    throw std::invalid_argument("laws['" + name + "']" + field + ". Violated constraint: " + rule + ".");
  }

  Definition(std::string law, const py::dict& d) : name(std::move(law)) {
    std::string known;
    for (const std::string& k : Keys()) known += (known.empty() ? "" : ", ") + k;
    for (const auto& [key, value] : d) {
      const std::string k = py::str(key).cast<std::string>();
      if (std::find(Keys().begin(), Keys().end(), k) == Keys().end()) Refuse("['" + k + "']", "a known key: " + known);
    }
    auto callable = [&](const char* key, const char* one_dof_name) {
      if (!d.contains(key) || d[key].is_none()) return Callable();
      py::object f = d[key];
      if (!PyCallable_Check(f.ptr())) Refuse(std::string("['") + key + "'] = " + Repr(f), "a callable");
      return Inspect(f, one_dof_name);
    };
    auto integer = [&](const char* key, long fallback) {
      if (!d.contains(key)) return fallback;
      py::object v = d[key];
      if (!py::isinstance<py::int_>(v) || py::isinstance<py::bool_>(v)) {
        Refuse(std::string("['") + key + "'] = " + Repr(v), "an integer");
      }
      return v.cast<long>();
    };
    control = callable("control", "x1");
    if (!control.given()) {
      Refuse("['control']", "given (control(t, r_q, r_v, r_a, q, v, M, h, mode) -> float or m floats)");
    }
    switching = callable("switching", "x1");
    mode = callable("mode", "");
    rates = callable("rates", "dx1");
    watches = callable("watches", "");
    const long n = integer("n_switching", 0);
    if (n < 0 || n > 16 || (n > 0 && !switching.given())) {
      Refuse("['n_switching'] = " + std::to_string(n), "0 <= n_switching <= 16, with a 'switching' callable when > 0");
    }
    n_switching = static_cast<int>(n);
    const long modes = integer("n_modes", mode.given() ? (1L << n_switching) : 1);
    if (modes < 1) Refuse("['n_modes'] = " + std::to_string(modes), "n_modes >= 1");
    n_modes = static_cast<int>(modes);
    if (d.contains("breakpoints")) {
      try {
        breakpoints.times = d["breakpoints"].cast<std::vector<double>>();
      } catch (const py::cast_error&) {
        Refuse("['breakpoints'] = " + Repr(d["breakpoints"]), "a list of times [s]");
      }
      std::string error;
      if (!breakpoints.IsValid(&error)) Refuse("['breakpoints'] = " + Repr(d["breakpoints"]), error);
    }
  }
};

// A law defined in Python (python_law.h). Stateless from the simulator's view; each call takes
// the GIL.
class PythonLaw final : public TrackingLaw {
 public:
  PythonLaw(const Definition& definition, const ControllerSpec& spec, const LawSetup& setup, py::object reads)
      : d_(definition), restitution_(spec.gains.restitution), n_(setup.model ? setup.model->num_dofs() : 1),
        m_(setup.model ? setup.model->num_inputs() : 1) {
    py::gil_scoped_acquire gil;
    if (setup.model && (n_ != 1 || !UnitMass(*setup.model))) {
      for (const auto& [key, c] : {std::pair<const char*, const Callable*>{"control", &d_.control},
                                   {"switching", &d_.switching}, {"rates", &d_.rates}}) {
        if (c->one_dof) {
          d_.Refuse(std::string("['") + key + "']",
                    "the general form (t, r_q, r_v, r_a, q, v, M, h, mode) on this model (n = " + std::to_string(n_) +
                        "): the names x1, x2, f_r, f_x, u_ff belong to the 1-DOF plant (1) with unit mass");
        }
      }
    }
    py::dict values;
    if (n_ == 1) {
      values["kp"] = spec.gains.kp(0, 0);
      values["kd"] = spec.gains.kd(0, 0);
      const Eigen::MatrixXd& P = spec.gains.P;
      if (P.rows() == 2 && P.cols() == 2) {
        values["P"] = py::make_tuple(py::make_tuple(P(0, 0), P(0, 1)), py::make_tuple(P(1, 0), P(1, 1)));
      }
    } else {
      values["kp"] = py::cast(spec.gains.kp);
      values["kd"] = py::cast(spec.gains.kd);
      values["P"] = py::cast(spec.gains.P);
    }
    values["eps"] = spec.gains.restitution;
    values["n"] = n_;
    for (const auto& [key, value] : spec.parameters) values[py::str(key)] = value;
    params_ = ParamsClass()(values, reads.is_none() ? py::object(py::set()) : reads);
    // Every sign combination must have a mode, as an expression law's must.
    if (d_.mode.given()) {
      std::vector<int> signs(static_cast<std::size_t>(d_.n_switching));
      for (long combo = 0; combo < (1L << d_.n_switching); ++combo) {
        for (int i = 0; i < d_.n_switching; ++i) signs[static_cast<std::size_t>(i)] = (combo >> i) & 1 ? -1 : 1;
        ModeLocked(signs.data(), true);
      }
    }
  }
  ~PythonLaw() override {
    py::gil_scoped_acquire gil;
    for (Callable* c : {&d_.control, &d_.switching, &d_.mode, &d_.rates, &d_.watches}) c->f = py::object();
    params_ = py::object();
  }

  std::string Name() const override { return d_.name; }
  double Restitution() const override { return restitution_; }
  /// The callables get NaN for r without a reference; a law that uses it returns NaN, which
  /// the run reports naming the law.
  bool NeedsReference() const override { return false; }
  int NumSwitchingFunctions() const override { return d_.n_switching; }
  double NextBreakpoint(double t) const override { return d_.breakpoints.Next(t); }

  void SwitchingFunctions(const LawInput& in, double* s) const override {
    py::gil_scoped_acquire gil;
    const py::object r = d_.switching.one_dof
                             ? Call(d_.switching, "switching", in.t, in.r_q(0), in.r_v(0), in.q(0), in.v(0))
                             : Call(d_.switching, "switching", in.t, Array(in.r_q), Array(in.r_v), Array(in.q),
                                    Array(in.v));
    Values(r, "switching", d_.n_switching, s);
  }
  bool SwitchingRates(const LawInput& in, const ConstVectorRef& a, double* s_dot) const override {
    if (!d_.rates.given()) return false;
    py::gil_scoped_acquire gil;
    const py::object r =
        d_.rates.one_dof ? Call(d_.rates, "rates", in.t, in.r_q(0), in.r_v(0), in.q(0), in.v(0), in.r_v(0),
                                in.r_a(0), in.v(0), a(0))
                         : Call(d_.rates, "rates", in.t, Array(in.r_q), Array(in.r_v), Array(in.r_a), Array(in.q),
                                Array(in.v), Array(a));
    Values(r, "rates", d_.n_switching, s_dot);
    return true;
  }
  bool Watches(int i, const int* signs) const override {
    if (!d_.watches.given()) return true;
    py::gil_scoped_acquire gil;
    const py::object w = Call(d_.watches, "watches", i, Signs(signs));
    if (!py::isinstance<py::bool_>(w) && !py::isinstance<py::int_>(w)) {
      throw std::runtime_error(Where("watches") + " returned " + Repr(w) + ", not a bool");
    }
    return w.cast<bool>();
  }
  int ModeFromSigns(const int* signs) const override {
    if (!d_.mode.given()) return 0;
    py::gil_scoped_acquire gil;
    return ModeLocked(signs, false);
  }

  void Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const override {
    py::gil_scoped_acquire gil;
    py::object value;
    if (d_.control.one_dof) {
      // The paper's plant (1): f = −h (unit mass), f_r at the reference, u_ff = r̈ − f(t, r).
      const double f_x = -in.h(0);
      double f_r = std::numeric_limits<double>::quiet_NaN(), u_ff = f_r;
      if (in.has_reference) {
        Eigen::VectorXd h_r(1);
        in.model.CalcBiasTerm(in.t, in.r_q, in.r_v, &h_r);
        f_r = -h_r(0);
        u_ff = in.r_a(0) - f_r;
      }
      value = Call(d_.control, "control", in.t, in.r_q(0), in.r_v(0), in.q(0), in.v(0), f_r, f_x, u_ff, mode);
    } else {
      value = Call(d_.control, "control", in.t, Array(in.r_q), Array(in.r_v), Array(in.r_a), Array(in.q),
                   Array(in.v), py::cast(Eigen::MatrixXd(in.M)), Array(in.h), mode);
    }
    Input(value, in, u);
  }

 private:
  static bool UnitMass(const MechanicalModel& model) {
    if (!model.HasConstantMassMatrix()) return false;
    Eigen::MatrixXd M;
    model.CalcMassMatrix(Eigen::VectorXd::Zero(1), &M);
    return M.size() == 1 && M(0, 0) == 1.0;
  }
  static py::array_t<double> Array(const ConstVectorRef& x) {
    py::array_t<double> a(x.size());
    std::copy(x.data(), x.data() + x.size(), a.mutable_data());
    return a;
  }
  std::string Where(const char* what) const { return "law '" + d_.name + "': " + what + "()"; }
  py::tuple Signs(const int* signs) const {
    py::tuple t(d_.n_switching);
    for (int k = 0; k < d_.n_switching; ++k) t[static_cast<std::size_t>(k)] = signs[k];
    return t;
  }
  // With the GIL held. `refuse` set: a bad mode is a bad definition (std::invalid_argument).
  int ModeLocked(const int* signs, bool refuse) const {
    const py::tuple t = Signs(signs);
    const py::object m = Call(d_.mode, "mode", t);
    const bool integer = py::isinstance<py::int_>(m) && !py::isinstance<py::bool_>(m);
    const long mode = integer ? m.cast<long>() : -1;
    if (!integer || mode < 0 || mode >= d_.n_modes) {
      const std::string message = Where("mode") + " returned " + Repr(m) + " for the signs " + Repr(t) +
                                  ". Violated constraint: an integer in [0, n_modes = " + std::to_string(d_.n_modes) +
                                  ") (give 'n_modes' for more modes).";
      if (refuse) throw std::invalid_argument(message);
      throw std::runtime_error(message);
    }
    return static_cast<int>(mode);
  }
  template <typename... Args>
  py::object Call(const Callable& c, const char* what, Args&&... args) const {
    try {
      if (c.params) return c.f(std::forward<Args>(args)..., py::arg("params") = params_);
      return c.f(std::forward<Args>(args)...);
    } catch (py::error_already_set& e) {
      throw std::runtime_error(Where(what) + " raised " + e.what());
    }
  }
  // n floats from a sequence (or one float when n == 1 and `scalar_ok`).
  void Values(const py::object& result, const char* what, int n, double* out, bool scalar_ok = false,
              double t = 0.0) const {
    const auto not_float = [&](const py::handle& v) {
      return Where(what) + " returned " + Repr(v) + " at t = " + FormatShortest(t) + ", not a float";
    };
    if (scalar_ok && n == 1 && !py::isinstance<py::str>(result) && !py::isinstance<py::bytes>(result) &&
        !py::hasattr(result, "__len__")) {
      try {
        out[0] = result.cast<double>();
        return;
      } catch (const py::cast_error&) {
        throw std::runtime_error(not_float(result));
      }
    }
    py::sequence seq;
    try {
      if (py::isinstance<py::str>(result) || py::isinstance<py::bytes>(result)) throw py::cast_error();
      seq = result.cast<py::sequence>();
    } catch (const py::cast_error&) {
      if (scalar_ok && n == 1) throw std::runtime_error(not_float(result));
      throw std::runtime_error(Where(what) + " returned " + Repr(result) + ", not a sequence of " + std::to_string(n) +
                               " floats");
    }
    if (static_cast<int>(py::len(seq)) != n) {
      throw std::runtime_error(Where(what) + " returned " + std::to_string(py::len(seq)) + " values. Violated constraint: " +
                               std::to_string(n) + (scalar_ok ? " values, one per input." : " values (n_switching)."));
    }
    for (int i = 0; i < n; ++i) {
      try {
        out[i] = seq[static_cast<std::size_t>(i)].cast<double>();
      } catch (const py::cast_error&) {
        throw std::runtime_error(Where(what) + " returned " + Repr(seq[static_cast<std::size_t>(i)]) + " as value " +
                                 std::to_string(i) + ", not a float");
      }
    }
  }
  void Input(const py::object& value, const LawInput& in, Eigen::Ref<Eigen::VectorXd> u) const {
    Values(value, "control", m_, u.data(), true, in.t);
    for (int i = 0; i < m_; ++i) {
      if (std::isfinite(u(i))) continue;
      std::string message = Where("control") + " returned " + FormatShortest(u(i)) +
                            (m_ > 1 ? " as u_" + std::to_string(i + 1) : std::string()) + " at t = " + FormatShortest(in.t);
      if (!in.has_reference) message += " (the run has no reference: r_q, r_v, r_a are NaN)";
      throw std::runtime_error(message);
    }
  }

  Definition d_;
  double restitution_;
  int n_, m_;
  py::object params_;
};

}  // namespace

std::map<std::string, LawFactory> PythonLaws(const std::optional<py::dict>& laws, py::dict* reads) {
  std::map<std::string, LawFactory> out;
  if (!laws) return out;
  for (const auto& [key, value] : *laws) {
    const std::string name = py::str(key).cast<std::string>();
    if (ControllerRegistry::BuiltIn().Contains(name) || name == kNoLaw) {
      throw std::invalid_argument("laws['" + name + "']: a Python law needs a name of its own, not one of " +
                                  ControllerRegistry::BuiltIn().NameList() + ", " + kNoLaw);
    }
    if (!py::isinstance<py::dict>(value)) {
      throw std::invalid_argument("laws['" + name + "'] = " + Repr(value) +
                                  ". Violated constraint: a dict {control, switching, n_switching, mode, ...}.");
    }
    auto definition = std::make_shared<const Definition>(name, value.cast<py::dict>());
    py::set read;
    if (reads != nullptr) (*reads)[py::str(name)] = read;
    {
      // Refuses a bad mode() now, with the default gains on the 1-DOF plant's setup.
      LawSetup none;
      PythonLaw check(*definition, ControllerSpec(), none, py::set());
    }
    auto holder = std::make_shared<py::object>(read);
    out[name] = [definition, holder](const ControllerSpec& spec, const LawSetup& setup) {
      py::gil_scoped_acquire gil;  // copying the callables takes references
      return std::make_shared<PythonLaw>(*definition, spec, setup, *holder);
    };
  }
  return out;
}

}  // namespace hytrack::python

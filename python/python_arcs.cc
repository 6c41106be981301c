#include "python_arcs.h"

#include <algorithm>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "comparison_report.h"

namespace py = pybind11;

namespace hytrack::python {
namespace {

// An N × k block of the arc, one row per sample.
py::array_t<double> Block(const std::vector<ArcSample>& samples, Eigen::Index k,
                          const std::function<ConstVectorRef(const ArcSample&)>& part) {
  const auto rows = static_cast<py::ssize_t>(samples.size());
  py::array_t<double> a({rows, static_cast<py::ssize_t>(k)});
  auto view = a.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < rows; ++r) {
    const ConstVectorRef x = part(samples[static_cast<std::size_t>(r)]);
    for (Eigen::Index i = 0; i < k; ++i) view(r, i) = i < x.size() ? x(i) : 0.0;
  }
  return a;
}

template <typename T>
py::array_t<T> Per(const std::vector<ArcSample>& samples, const std::function<T(const ArcSample&)>& field) {
  py::array_t<T> a(static_cast<py::ssize_t>(samples.size()));
  for (std::size_t k = 0; k < samples.size(); ++k) a.mutable_data()[k] = field(samples[k]);
  return a;
}

py::list List(const ConstVectorRef& x) {
  py::list l;
  for (Eigen::Index i = 0; i < x.size(); ++i) l.append(x(i));
  return l;
}

py::dict CopiesDict(const ExtendedState& s, bool reference) {
  py::dict d;
  if (reference) {
    d["r_q"] = List(s.r_q);
    d["r_v"] = List(s.r_v);
  }
  d["q"] = List(s.q);
  d["v"] = List(s.v);
  return d;
}

}  // namespace

py::array_t<double> Column(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::object FromJson(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::dict RunToDict(const Scenario& scenario, const ControllerRun& run) {
  const app::ArcLayout layout = app::ArcLayout::Of(scenario);
  const std::vector<ArcSample>& s = run.result.arc.samples;
  py::dict arc;
  arc["t"] = Per<double>(s, [](const ArcSample& a) { return a.t; });
  if (layout.reference) arc["j_r"] = Per<int>(s, [](const ArcSample& a) { return a.j_r; });
  arc["j_x"] = Per<int>(s, [](const ArcSample& a) { return a.j_x; });
  if (layout.reference) {
    arc["r_q"] = Block(s, layout.n, [](const ArcSample& a) -> ConstVectorRef { return a.r_q; });
    arc["r_v"] = Block(s, layout.n, [](const ArcSample& a) -> ConstVectorRef { return a.r_v; });
  }
  arc["q"] = Block(s, layout.n, [](const ArcSample& a) -> ConstVectorRef { return a.q; });
  arc["v"] = Block(s, layout.n, [](const ArcSample& a) -> ConstVectorRef { return a.v; });
  arc["u"] = Block(s, layout.m, [](const ArcSample& a) -> ConstVectorRef { return a.u; });
  arc["lambda"] = Per<double>(s, [](const ArcSample& a) { return a.lambda; });
  arc["g_N"] = Per<double>(s, [](const ArcSample& a) { return a.gap; });
  arc["contact"] = Per<int>(s, [](const ArcSample& a) { return a.contact ? 1 : 0; });
  arc["mode"] = Per<int>(s, [](const ArcSample& a) { return a.mode; });
  arc["sliding_mode"] = Per<int>(s, [](const ArcSample& a) { return a.sliding_mode; });
  if (layout.reference) {
    arc["e_euclid"] = Column(run.evaluation.euclidean_error);
    arc["d_eps"] = Column(run.evaluation.d_eps);
    arc["V"] = Column(run.evaluation.lyapunov);
  }

  py::list events;
  for (const HybridEvent& e : run.result.arc.events) {
    py::dict d;
    d["t"] = e.t;
    d["kind"] = ToString(e.kind);
    d["copy"] = ToString(e.copy);
    if (layout.reference) d["j_r"] = e.j_r;
    d["j_x"] = e.j_x;
    d["mode_before"] = e.mode_before;
    d["mode_after"] = e.mode_after;
    d["pre"] = CopiesDict(e.pre, layout.reference);
    d["post"] = CopiesDict(e.post, layout.reference);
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
  out["summary"] = FromJson(app::ControllerJson(scenario, run));  // the entry of summary.json
  return out;
}

py::dict SweepColumns(const SweepGrid& grid, const std::vector<SweepRow>& rows) {
  using Number = std::function<double(const SweepRow&)>;
  using Count = std::function<long(const SweepRow&)>;
  using Word = std::function<std::string(const SweepRow&)>;
  const std::map<std::string, Number> numbers = {
      {"d_eps_initial", [](const SweepRow& r) { return r.d_eps_initial; }},
      {"d_eps_final", [](const SweepRow& r) { return r.d_eps_final; }},
      {"d_eps_ultimate", [](const SweepRow& r) { return r.d_eps_ultimate; }},
      {"time_to_converge", [](const SweepRow& r) { return r.time_to_converge; }},
      {"e_euclid_initial", [](const SweepRow& r) { return r.e_euclid_initial; }},
      {"e_euclid_final", [](const SweepRow& r) { return r.e_euclid_final; }},
      {"max_impact_mismatch", [](const SweepRow& r) { return r.max_impact_mismatch; }},
      {"last_impact_mismatch", [](const SweepRow& r) { return r.last_impact_mismatch; }},
      {"end_time", [](const SweepRow& r) { return r.end_time; }},
      {"u_requested_max", [](const SweepRow& r) { return r.u_requested_max; }},
      {"saturated_fraction", [](const SweepRow& r) { return r.saturated_fraction; }},
  };
  const std::map<std::string, Count> counts = {
      {"converged", [](const SweepRow& r) { return r.converged ? 1L : 0L; }},
      {"reference_impact_count", [](const SweepRow& r) { return r.reference_impact_count; }},
      {"plant_impact_count", [](const SweepRow& r) { return r.plant_impact_count; }},
      {"missed_impacts", [](const SweepRow& r) { return r.missed_impacts; }},
      {"extra_impacts", [](const SweepRow& r) { return r.extra_impacts; }},
      {"contacts", [](const SweepRow& r) { return r.contacts; }},
      {"sliding", [](const SweepRow& r) { return r.sliding; }},
  };
  const std::map<std::string, Word> words = {
      {"controller", [](const SweepRow& r) { return r.controller; }},
      {"status", [](const SweepRow& r) { return r.status; }},
      {"verdict", [](const SweepRow& r) { return r.verdict; }},
      {"theorem_two", [](const SweepRow& r) { return r.theorem_two; }},
      {"message", [](const SweepRow& r) { return r.message; }},
  };
  py::dict result;
  std::stringstream header(SweepCsvHeader(grid));
  std::string column;
  std::size_t axis = 0;
  while (std::getline(header, column, ',')) {
    if (!column.empty() && column.back() == '\n') column.pop_back();
    if (axis < grid.axes().size()) {
      std::vector<double> v;
      for (const SweepRow& r : rows) v.push_back(r.values[axis]);
      result[py::str(column)] = Column(v);
      ++axis;
    } else if (const auto n = numbers.find(column); n != numbers.end()) {
      std::vector<double> v;
      for (const SweepRow& r : rows) v.push_back(n->second(r));
      result[py::str(column)] = Column(v);
    } else if (const auto c = counts.find(column); c != counts.end()) {
      std::vector<long> v;
      for (const SweepRow& r : rows) v.push_back(c->second(r));
      result[py::str(column)] = column == "converged" ? py::array(py::cast(std::vector<bool>(v.begin(), v.end())))
                                                      : py::array(py::cast(v));
    } else if (const auto w = words.find(column); w != words.end()) {
      std::vector<std::string> v;
      for (const SweepRow& r : rows) v.push_back(w->second(r));
      result[py::str(column)] = v;
    } else {
      throw std::logic_error("SweepColumns: no field for sweep.csv's column '" + column + "'");
    }
  }
  return result;
}

}  // namespace hytrack::python

#include "hytrack/scenario/sweep.h"

#include "hytrack/scenario/comparison.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/extended_reference_builder.h"
#include "hytrack/solver/simulator.h"

namespace hytrack {
namespace {

// A point's refusal in the scenario's keys: the initial state a sweep writes into the problem
// is x0.q and x0.v, its method solver.method.
std::string InScenarioKeys(std::string message) {
  for (const auto& [from, to] : {std::pair<const char*, const char*>{"HybridProblem::q0", "x0.q"},
                                 {"HybridProblem::v0", "x0.v"},
                                 {"SweepOptions::method", "solver.method"}}) {
    for (std::size_t at = message.find(from); at != std::string::npos; at = message.find(from, at)) {
      message.replace(at, std::strlen(from), to);
    }
  }
  return message;
}

// One worker's scenario, rebuilt only when the point's overrides (the axes that are not the
// initial state) differ from the last point's.
struct PointRunner {
  ScenarioDocument document;
  const SweepGrid& grid;
  const SweepOptions& options;
  std::vector<std::string> controllers;
  std::optional<std::vector<ScenarioOverride>> cached_overrides;
  std::optional<Scenario> cached;
  std::string cached_error;
  std::map<std::string, std::string> theorem_two;  // per law, for the cached scenario's gains
  // Per law, the extended references of the cached scenario's reference (reference spreading):
  // they do not depend on x0, so every point of an x0 map shares one table.
  std::map<std::string, std::shared_ptr<const ExtendedReference>> extensions;

  ControllerSpec Spec(const std::string& name) const {
    ControllerSpec spec = cached->SpecFor(name);
    const auto extra = options.extra_laws.find(name);
    if (extra != options.extra_laws.end()) spec.factory = extra->second;
    return spec;
  }

  void Rebuild(const std::vector<ScenarioOverride>& overrides) {
    cached_overrides = overrides;
    cached.reset();
    cached_error.clear();
    theorem_two.clear();
    extensions.clear();
    try {
      cached = document.Build(overrides);
      if (options.method) cached->solver.method = *options.method;
      for (const std::string& name : controllers) {
        const std::optional<TheoremTwoReport> report = TheoremTwoConditions(*cached, Spec(name));
        theorem_two[name] = !report ? "n/a" : report->Holds() ? "1" : "0";
      }
    } catch (const std::exception& e) {
      cached.reset();
      cached_error = e.what();
    }
  }

  std::vector<SweepRow> Run(long point) {
    const std::vector<double> values = grid.Values(point);
    std::vector<ScenarioOverride> overrides;
    for (std::size_t a = 0; a < values.size(); ++a) {
      bool velocity = false;
      int index = 0;
      if (!InitialStateKey(grid.axes()[a].key, &velocity, &index)) overrides.push_back({grid.axes()[a].key, values[a]});
    }
    const bool same = cached_overrides && cached_overrides->size() == overrides.size() &&
                      std::equal(overrides.begin(), overrides.end(), cached_overrides->begin(),
                                 [](const ScenarioOverride& a, const ScenarioOverride& b) {
                                   return a.key == b.key && a.value == b.value;
                                 });
    if (!same) Rebuild(overrides);
    std::vector<SweepRow> rows;
    for (const std::string& name : controllers) {
      SweepRow row;
      row.point = point;
      row.values = values;
      row.controller = name;
      if (!cached) {
        row.status = "invalid_input";
        row.verdict = "invalid_input";
        row.message = cached_error;
        rows.push_back(std::move(row));
        continue;
      }
      try {
        Scenario& s = *cached;
        for (std::size_t a = 0; a < values.size(); ++a) {
          bool velocity = false;
          int index = 0;
          if (!InitialStateKey(grid.axes()[a].key, &velocity, &index)) continue;
          if (index >= s.num_dofs()) {
            throw std::invalid_argument("sweep key " + grid.axes()[a].key + ": the model has n = " +
                                        std::to_string(s.num_dofs()) + " coordinates");
          }
          (velocity ? s.v0 : s.q0)(index) = values[a];
        }
        SimulatorOptions solver = s.solver;
        solver.output_dt = options.output_dt;
        ControllerSpec spec = Spec(name);
        // d_eps_ultimate needs d_ε over the last window (300 rows); the rate fit reads the rows at
        // the jumps, which come without a grid.
        TrackingEvaluationOptions streamed;
        streamed.keep_series = false;
        streamed.lyapunov = false;         // no rise of V is in a sweep row
        streamed.always_fit_rate = false;  // nor a rate: fitted only when the verdict needs it
        const TrackingEvaluationOptions evaluation = EvaluationOptionsFor(s, spec, streamed);
        if (solver.output_dt <= 0.0) {
          solver.output_dt = evaluation.ultimate_window / 300.0;
          solver.output_from = s.t_end - evaluation.ultimate_window;
        }
        solver.record_inputs = false;  // the rows serve d_ε only
        for (std::size_t a = 0; a < values.size(); ++a) spec.parameters[grid.axes()[a].key] = values[a];
        // Each point has its own noise stream, whatever thread or MPI rank runs it.
        spec.implementation.seed = PointSeed(spec.implementation.seed, static_cast<std::uint64_t>(point));
        row.theorem_two = theorem_two.at(name);
        // Streamed through the evaluator: nothing of the arc is kept, whatever the horizon.
        TrackingEvaluator evaluator(s.Yardstick(), evaluation, s.t0, s.t_end);
        HybridProblem problem = s.MakeProblem(spec);
        std::string error;
        if (!CheckMethodApplies(problem, solver.method, "SweepOptions", "method", &error)) {
          throw std::invalid_argument(error);
        }
        if (const ExtensionRequest* request = problem.law ? problem.law->ExtendedReferenceRequest() : nullptr) {
          std::shared_ptr<const ExtendedReference>& table = extensions[name];
          if (!table) table = BuildExtendedReference(problem, solver, *request);
          problem.extended_reference = table;
        }
        const SimulationResult result = Simulator(solver).Simulate(problem, &evaluator);
        const TrackingEvaluation e = evaluator.Finish(result);
        row.status = ToString(result.status);
        row.converged = e.converged;
        row.verdict = e.verdict;
        row.d_eps_initial = e.d_eps_initial;
        row.d_eps_final = e.d_eps_final;
        row.d_eps_ultimate = e.d_eps_ultimate;
        row.time_to_converge = e.time_to_converge;
        row.e_euclid_initial = e.e_euclid_initial;
        row.e_euclid_final = e.e_euclid_final;
        row.reference_impact_count = e.reference_impact_count;
        row.plant_impact_count = e.plant_impact_count;
        row.missed_impacts = e.missed_impacts;
        row.extra_impacts = e.extra_impacts;
        // NaN while no pair is matched.
        row.max_impact_mismatch = e.max_matched_mismatch;
        row.last_impact_mismatch = e.last_matched.empty() ? std::nan("") : std::fabs(e.last_matched.back().mismatch);
        row.contacts = e.sticking_count;
        row.sliding = e.sliding_count;
        row.end_time = result.end_time;
        row.u_requested_max = result.u_requested_max;
        row.saturated_fraction = result.saturated_fraction;
        if (!result.ReachedEnd()) row.message = result.message;
      } catch (const std::exception& e) {
        row.status = "invalid_input";
        row.verdict = "invalid_input";
        row.message = InScenarioKeys(e.what());
      }
      rows.push_back(std::move(row));
    }
    return rows;
  }
};

}  // namespace

bool InitialStateKey(const std::string& key, bool* velocity, int* index) {
  if (key == "x1_0" || key == "x2_0") {
    *velocity = key == "x2_0";
    *index = 0;
    return true;
  }
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 3 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (key.size() >= 4 && (key[0] == 'q' || key[0] == 'v') && key.compare(key.size() - 2, 2, "_0") == 0) {
    const std::string number = key.substr(1, key.size() - 3);
    if (!digits(number) || number[0] == '0') return false;
    *velocity = key[0] == 'v';
    *index = std::stoi(number) - 1;
    return true;
  }
  if (key.rfind("x0.q.", 0) == 0 || key.rfind("x0.v.", 0) == 0) {
    const std::string number = key.substr(5);
    if (!digits(number)) return false;
    *velocity = key[3] == 'v';
    *index = std::stoi(number);
    return true;
  }
  return false;
}

std::string CanonicalSweepKey(const std::string& key) {
  bool velocity = false;
  int index = 0;
  if (!InitialStateKey(key, &velocity, &index)) return key;
  return std::string(velocity ? "v" : "q") + std::to_string(index + 1) + "_0";
}

double SweepAxis::Value(int i) const {
  if (n <= 1) return lo;
  if (i == n - 1) return hi;
  return lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
}

bool SweepAxis::IsValid(std::string* error) const {
  if (key.empty()) return Violation("SweepAxis", "key", "''", "a key", error);
  if (!CheckFinite("SweepAxis", "lo", lo, error) || !CheckFinite("SweepAxis", "hi", hi, error)) {
    return false;
  }
  if (n < 1) return Violation("SweepAxis", "n", std::to_string(n), "n >= 1", error);
  if (n == 1 && lo != hi) {
    return Violation("SweepAxis", "n", "1", "n >= 2 when lo != hi", error);
  }
  return true;
}

SweepAxis SweepAxis::Parse(const std::string& text) {
  SweepAxis axis;
  const std::size_t eq = text.find('=');
  std::string range = text;
  if (eq != std::string::npos) {
    axis.key = text.substr(0, eq);
    range = text.substr(eq + 1);
  }
  auto fail = [&](const std::string& rule) {
    throw std::invalid_argument("'" + text + "'. Violated constraint: " + rule + ".");
  };
  std::vector<std::string> parts;
  std::stringstream ss(range);
  for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
  if (parts.size() != 1 && parts.size() != 3) fail("LO:HI:N or a single VALUE");
  auto number = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      fail("'" + s + "' is a number");
    }
    if (used != s.size()) fail("'" + s + "' is a number");
    return v;
  };
  axis.lo = number(parts[0]);
  axis.hi = parts.size() == 3 ? number(parts[1]) : axis.lo;
  if (parts.size() == 3) {
    const double n = number(parts[2]);
    if (n != std::floor(n) || n < 1 || n > 1e7) fail("N is an integer in [1, 10^7]");
    axis.n = static_cast<int>(n);
  }
  std::string error;
  if (!axis.IsValid(&error) && !(axis.key.empty() && eq == std::string::npos)) {
    fail(error.substr(error.find("Violated constraint: ") + 21));
  }
  return axis;
}

bool SweepOptions::IsValid(std::string* error) const {
  if (threads < 1) return Violation("SweepOptions", "threads", std::to_string(threads), "threads >= 1", error);
  if (!CheckNonNegative("SweepOptions", "output_dt", output_dt, error)) return false;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    if (!axes[i].IsValid(error)) return false;
    for (std::size_t j = 0; j < i; ++j) {
      if (CanonicalSweepKey(axes[j].key) == CanonicalSweepKey(axes[i].key)) {
        return Violation("SweepOptions", "axes", axes[i].key, "each key once (" + CanonicalSweepKey(axes[i].key) + " is given twice)",
                         error);
      }
    }
  }
  // Law names are checked against the scenario (its expression laws and the registry) when the
  // sweep builds its first point.
  return true;
}

SweepGrid::SweepGrid(const SweepOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<SweepAxis> state, rest;
  for (SweepAxis a : options.axes) {
    a.key = CanonicalSweepKey(a.key);
    bool velocity = false;
    int index = 0;
    (InitialStateKey(a.key, &velocity, &index) ? state : rest).push_back(a);
  }
  // q1_0 … qn_0, then v1_0 … vn_0: the order of the CSV's q and v columns.
  std::stable_sort(state.begin(), state.end(), [](const SweepAxis& a, const SweepAxis& b) {
    bool va = false, vb = false;
    int ia = 0, ib = 0;
    InitialStateKey(a.key, &va, &ia);
    InitialStateKey(b.key, &vb, &ib);
    return std::make_pair(va, ia) < std::make_pair(vb, ib);
  });
  axes_ = state;
  axes_.insert(axes_.end(), rest.begin(), rest.end());
  for (const SweepAxis& a : axes_) {
    if (size_ > (1L << 40) / a.n) throw std::invalid_argument("the sweep grid has more than 2^40 points");
    size_ *= a.n;
  }
}

std::vector<double> GridValues(const std::vector<SweepAxis>& axes, long point) {
  std::vector<double> values(axes.size());
  for (std::size_t a = axes.size(); a-- > 0;) {
    values[a] = axes[a].Value(static_cast<int>(point % axes[a].n));
    point /= axes[a].n;
  }
  return values;
}

std::vector<double> SweepGrid::Values(long point) const { return GridValues(axes_, point); }

std::string SweepCsvHeader(const SweepGrid& grid) {
  std::string h;
  for (const SweepAxis& a : grid.axes()) h += a.key + ",";
  return h +
         "controller,status,converged,verdict,d_eps_initial,d_eps_final,d_eps_ultimate,time_to_converge,"
         "e_euclid_initial,e_euclid_final,reference_impact_count,plant_impact_count,missed_impacts,extra_impacts,"
         "max_impact_mismatch,last_impact_mismatch,contacts,sliding,end_time,theorem_two,u_requested_max,"
         "saturated_fraction,message\n";
}

namespace {

// A CSV field: as is, or quoted (quotes doubled) when it holds a comma, a quote or a newline.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return quoted + "\"";
}

}  // namespace

std::string SweepCsvLine(const SweepRow& r) {
  std::string line;
  for (double v : r.values) line += FormatShortest(v) + ",";
  auto number = [&](double v) { line += FormatShortest(v) + ","; };
  auto count = [&](long v) { line += std::to_string(v) + ","; };
  line += r.controller + "," + r.status + "," + (r.converged ? "1" : "0") + "," + r.verdict + ",";
  number(r.d_eps_initial);
  number(r.d_eps_final);
  number(r.d_eps_ultimate);
  number(r.time_to_converge);
  number(r.e_euclid_initial);
  number(r.e_euclid_final);
  count(r.reference_impact_count);
  count(r.plant_impact_count);
  count(r.missed_impacts);
  count(r.extra_impacts);
  number(r.max_impact_mismatch);
  number(r.last_impact_mismatch);
  count(r.contacts);
  count(r.sliding);
  number(r.end_time);
  line += r.theorem_two + ",";
  number(r.u_requested_max);
  number(r.saturated_fraction);
  return line + CsvField(r.message) + "\n";
}

void RunSweep(const ScenarioDocument& document, const SweepOptions& options,
              const std::function<void(const SweepRow&)>& sink, const std::function<void(long, long)>& progress,
              long first, long stride, const std::function<bool()>& keep_going) {
  if (first < 0 || stride < 1) throw std::invalid_argument("RunSweep: first >= 0 and stride >= 1");
  const SweepGrid grid(options);
  std::vector<long> points;
  for (long p = first; p < grid.size(); p += stride) points.push_back(p);
  RunSweep(document, options, points, sink, progress, keep_going);
}

void RunSweep(const ScenarioDocument& document, const SweepOptions& options, const std::vector<long>& points,
              const std::function<void(const SweepRow&)>& sink, const std::function<void(long, long)>& progress,
              const std::function<bool()>& keep_going) {
  const Scenario base = document.Build();  // valid by construction
  const SweepGrid grid(options);
  for (const SweepAxis& a : grid.axes()) {
    bool velocity = false;
    int index = 0;
    if (InitialStateKey(a.key, &velocity, &index) && index >= base.num_dofs()) {
      throw std::invalid_argument("sweep key " + a.key + ". Violated constraint: a coordinate of the model (n = " +
                                  std::to_string(base.num_dofs()) + ").");
    }
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (points[k] < 0 || points[k] >= grid.size() || (k > 0 && points[k] <= points[k - 1])) {
      throw std::invalid_argument("RunSweep: points[" + std::to_string(k) + "] = " + std::to_string(points[k]) +
                                  ". Violated constraint: increasing, in [0, " + std::to_string(grid.size()) + ").");
    }
  }
  std::vector<std::string> controllers = options.controllers;
  if (controllers.empty()) {
    for (const ControllerSpec& c : base.controllers) controllers.push_back(c.name);
  }
  // Every name is a registered law or one the scenario defines (an expression law).
  const ControllerRegistry& registry = ControllerRegistry::BuiltIn();
  for (const std::string& name : controllers) {
    bool defined = name == kNoLaw;
    for (const ControllerSpec& c : base.controllers) defined = defined || (c.name == name && c.expression);
    defined = defined || options.extra_laws.count(name) > 0;
    std::string error;
    if (!defined && !registry.CheckName(name, "SweepOptions", "controllers", &error)) {
      throw std::invalid_argument(error);
    }
  }
  const long count = static_cast<long>(points.size());
  const int threads = static_cast<int>(std::max(1L, std::min<long>(options.threads, count)));

  std::mutex mutex;
  std::map<long, std::vector<SweepRow>> ready;  // finished slots waiting for their turn
  long next_slot = 0;
  std::atomic<long> next_task{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  auto worker = [&]() {
    PointRunner runner{document.Copy(), grid, options, controllers, {}, {}, {}, {}, {}};
    // A point is taken only while the sweep goes on, and every point taken is run: the points
    // run are contiguous, so every one of them is delivered after a stop.
    while (!stop) {
      const long k = next_task++;
      if (k >= count) break;
      std::vector<SweepRow> rows = runner.Run(points[static_cast<std::size_t>(k)]);
      const std::lock_guard<std::mutex> lock(mutex);
      ready.emplace(k, std::move(rows));
      while (!failure && !ready.empty() && ready.begin()->first == next_slot) {
        try {
          for (const SweepRow& row : ready.begin()->second) sink(row);
        } catch (...) {
          failure = std::current_exception();
          next_task = count;
          break;
        }
        ready.erase(ready.begin());
        ++next_slot;
        if (progress) progress(next_slot, count);
        if (keep_going && !keep_going()) stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace hytrack

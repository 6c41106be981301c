#include "hytrack/scenario/sweep.h"

#include "hytrack/scenario/comparison.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/extended_reference_builder.h"
#include "hytrack/solver/hybrid_simulator.h"

namespace hytrack {
namespace {

// One worker's scenario, rebuilt only when the point's overrides differ from the last point's.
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

  std::vector<SweepRow> Run(long point) {
    const std::vector<double> values = grid.Values(point);
    std::vector<ScenarioOverride> overrides;
    for (std::size_t a = 2; a < values.size(); ++a) overrides.push_back({grid.axes()[a].key, values[a]});
    const bool same = cached_overrides && cached_overrides->size() == overrides.size() &&
                      std::equal(overrides.begin(), overrides.end(), cached_overrides->begin(),
                                 [](const ScenarioOverride& a, const ScenarioOverride& b) {
                                   return a.key == b.key && a.value == b.value;
                                 });
    if (!same) {
      cached_overrides = overrides;
      cached.reset();
      cached_error.clear();
      theorem_two.clear();
      extensions.clear();
      try {
        cached = document.Build(overrides);
        if (options.method) {
          cached->solver.method = *options.method;
          std::string error;
          if (!cached->IsValid(&error)) throw std::invalid_argument(error);
        }
        for (const std::string& name : controllers) {
          ControllerSpec spec = cached->SpecFor(name);
          const auto extra = options.extra_laws.find(name);
          if (extra != options.extra_laws.end()) spec.factory = extra->second;
          const std::optional<LmiReport> report = TheoremTwoConditions(spec);
          theorem_two[name] = !report ? "n/a" : report->Holds() ? "1" : "0";
        }
      } catch (const std::exception& e) {
        cached.reset();
        cached_error = e.what();
      }
    }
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
        s.x0 = State(values[0], values[1]);
        SimulatorOptions solver = s.solver;
        solver.output_dt = options.output_dt;
        ControllerSpec spec = s.SpecFor(name);
        // d_eps_ultimate needs d_ε over the last window: a grid there only (300 rows).
        TrackingEvaluationOptions streamed;
        streamed.keep_series = false;
        streamed.lyapunov = false;  // no rise of V is in a sweep row
        streamed.always_fit_rate = false;  // nor a rate: fitted only when the verdict needs it
        const TrackingEvaluationOptions evaluation = EvaluationOptionsFor(s, spec, streamed);
        if (solver.output_dt <= 0.0) {
          solver.output_dt = evaluation.ultimate_window / 300.0;
          solver.output_from = s.t_end - evaluation.ultimate_window;
        }
        solver.record_inputs = false;  // the rows serve d_ε only
        // Each point has its own noise stream, whatever thread or MPI rank runs it.
        const auto extra = options.extra_laws.find(name);
        if (extra != options.extra_laws.end()) spec.factory = extra->second;
        for (std::size_t a = 0; a < values.size(); ++a) spec.parameters[grid.axes()[a].key] = values[a];
        spec.implementation.seed = PointSeed(spec.implementation.seed, static_cast<std::uint64_t>(point));
        row.theorem_two = theorem_two.at(name);
        // Streamed through the evaluator: nothing of the arc is kept, whatever the horizon.
        TrackingEvaluator evaluator(s.plant->restitution(), s.evaluation_P, evaluation, s.t0, s.t_end);
        HybridProblem problem = s.MakeProblem(spec);
        if (const ExtensionRequest* request = problem.controller->ExtendedReferenceRequest()) {
          std::shared_ptr<const ExtendedReference>& table = extensions[name];
          if (!table) table = BuildExtendedReference(problem, solver, *request);
          problem.extended_reference = table;
        }
        const SimulationResult result = HybridSimulator(solver).Simulate(problem, &evaluator);
        const TrackingEvaluation e = evaluator.Finish(result);
        row.status = ToString(result.status);
        row.converged = e.converged;
        row.d_eps_initial = e.d_eps_initial;
        row.d_eps_final = e.d_eps_final;
        row.plant_impacts = static_cast<int>(e.plant_impact_count);
        row.reference_impacts = static_cast<int>(e.reference_impact_count);
        row.missed_impacts = static_cast<int>(e.missed_impacts);
        row.extra_impacts = static_cast<int>(e.extra_impacts);
        // NaN while no pair is matched.
        row.max_impact_mismatch = e.max_matched_mismatch;
        row.final_impact_mismatch =
            e.last_matched.empty() ? std::nan("") : std::fabs(e.last_matched.back().mismatch);
        row.end_time = result.end_time;
        row.d_eps_ultimate = e.d_eps_ultimate;
        row.u_requested_max = result.u_requested_max;
        row.saturated_fraction = result.saturated_fraction;
        row.verdict = e.verdict;
        row.time_to_converge = e.time_to_converge;
        if (!result.ReachedEnd()) row.message = result.message;
      } catch (const std::exception& e) {
        row.status = "invalid_input";
        row.verdict = "invalid_input";
        row.message = e.what();
      }
      rows.push_back(std::move(row));
    }
    return rows;
  }
};

}  // namespace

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
  for (const SweepAxis& a : axes) {
    if (!a.IsValid(error)) return false;
  }
  // Controller names are checked against the scenario (its expression laws and the registry)
  // when the sweep builds its first point.
  return true;
}

SweepGrid::SweepGrid(const SweepOptions& options, const State& x0) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  SweepAxis x1{"x1_0", x0(0), x0(0), 1}, x2{"x2_0", x0(1), x0(1), 1};
  std::vector<SweepAxis> rest;
  for (const SweepAxis& a : options.axes) {
    if (a.key == "x1_0") {
      x1 = a;
    } else if (a.key == "x2_0") {
      x2 = a;
    } else {
      for (const SweepAxis& b : rest) {
        if (b.key == a.key) throw std::invalid_argument("sweep key '" + a.key + "' is given twice");
      }
      rest.push_back(a);
    }
  }
  axes_ = {x1, x2};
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
         "controller,status,converged,d_eps_final,plant_impacts,max_impact_mismatch,"
         "d_eps_initial,reference_impacts,missed_impacts,extra_impacts,final_impact_mismatch,"
         "end_time,theorem_two,d_eps_ultimate,u_requested_max,saturated_fraction,verdict,time_to_converge\n";
}

std::string SweepCsvLine(const SweepRow& r) {
  std::string line;
  for (double v : r.values) line += FormatShortest(v) + ",";
  line += r.controller + "," + r.status + "," + (r.converged ? "1" : "0") + "," +
          FormatShortest(r.d_eps_final) + "," + std::to_string(r.plant_impacts) + "," +
          FormatShortest(r.max_impact_mismatch) + "," + FormatShortest(r.d_eps_initial) + "," +
          std::to_string(r.reference_impacts) + "," + std::to_string(r.missed_impacts) + "," +
          std::to_string(r.extra_impacts) + "," + FormatShortest(r.final_impact_mismatch) + "," +
          FormatShortest(r.end_time) + "," + r.theorem_two + "," +
          FormatShortest(r.d_eps_ultimate) + "," + FormatShortest(r.u_requested_max) + "," +
          FormatShortest(r.saturated_fraction) + "," + r.verdict + "," + FormatShortest(r.time_to_converge) + "\n";
  return line;
}

void RunSweep(const ScenarioDocument& document, const SweepOptions& options,
              const std::function<void(const SweepRow&)>& sink,
              const std::function<void(long, long)>& progress, long first, long stride) {
  if (first < 0 || stride < 1) throw std::invalid_argument("RunSweep: first >= 0 and stride >= 1");
  const SweepGrid grid(options, document.Build().x0);
  std::vector<long> points;
  for (long p = first; p < grid.size(); p += stride) points.push_back(p);
  RunSweep(document, options, points, sink, progress);
}

void RunSweep(const ScenarioDocument& document, const SweepOptions& options, const std::vector<long>& points,
              const std::function<void(const SweepRow&)>& sink,
              const std::function<void(long, long)>& progress) {
  const Scenario base = document.Build();  // valid by construction
  const SweepGrid grid(options, base.x0);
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
    bool defined = false;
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
  std::exception_ptr failure;
  auto worker = [&]() {
    PointRunner runner{document.Copy(), grid, options, controllers, {}, {}, {}, {}, {}};
    for (long k = next_task++; k < count; k = next_task++) {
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

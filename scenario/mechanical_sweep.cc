#include "hytrack/scenario/mechanical_sweep.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <condition_variable>
#include <map>
#include <optional>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hytrack/models/validation.h"
#include "hytrack/scenario/mechanical_scenario.h"
#include "hytrack/solver/implementation_options.h"

namespace hytrack {
namespace {

MechanicalSweepRow RunLaw(const MechanicalScenario* built, const std::string& error, std::size_t k, const std::string& name,
                          const MechanicalSweepOptions& o, long point, const std::vector<double>& values) {
  MechanicalSweepRow row;
  row.point = point;
  row.values = values;
  row.controller = name;
  try {
    if (built == nullptr) throw std::invalid_argument(error);
    MechanicalScenario scenario = *built;
    // Every point has its own noise stream, whatever the threads or ranks that run it (as 1-DOF).
    scenario.problem.implementation.seed = PointSeed(scenario.problem.implementation.seed, static_cast<std::uint64_t>(point));
    scenario.problem.law = scenario.laws.at(k).law;
    SimulatorOptions solver = scenario.solver;
    solver.output_dt = 0.0;  // the summary needs the start, the events and the end only
    if (o.method) solver.method = *o.method;
    const MechanicalResult r = MechanicalSimulator(solver).Simulate(scenario.problem);
    const TrackingEvaluation m = EvaluateImpacts(r, scenario.problem.t0, scenario.problem.t_end);
    row.status = ToString(r.status);
    row.e_initial = r.samples.front().EuclideanError();
    row.e_final = r.samples.back().EuclideanError();
    const MechanicalDistance d = DistanceOf(scenario);
    const MechanicalSample& first = r.samples.front();
    const MechanicalSample& last = r.samples.back();
    row.d_eps_initial = d.Distance(first.r_q, first.r_v, first.x_q, first.x_v);
    row.d_eps_final = d.Distance(last.r_q, last.r_v, last.x_q, last.x_v);
    row.reference_impacts = m.reference_impact_count;
    row.plant_impacts = m.plant_impact_count;
    row.missed_impacts = m.missed_impacts;
    row.extra_impacts = m.extra_impacts;
    row.last_impact_mismatch = m.last_matched.empty() ? std::nan("") : m.last_matched.back().mismatch;
    row.max_impact_mismatch = m.max_matched_mismatch;
    for (const MechanicalEvent& e : r.events) {
      row.contacts += e.kind == EventKind::kStick;
      row.sliding += e.kind == EventKind::kSlidingStart;
    }
    row.end_time = r.end_time;
    row.u_requested_max = r.u_requested_max;
    row.saturated_fraction = r.saturated_fraction;
    row.converged = r.ReachedEnd() && !last.contact && row.d_eps_final <= 1e-3 * std::max(1.0, row.d_eps_initial);
    row.message = r.message;
  } catch (const std::exception& e) {
    row.status = "invalid_input";
    row.e_final = row.e_initial = row.last_impact_mismatch = row.max_impact_mismatch = std::nan("");
    row.d_eps_final = row.d_eps_initial = std::nan("");
    row.end_time = row.u_requested_max = row.saturated_fraction = std::nan("");
    row.message = e.what();
  }
  return row;
}

// The rows of one point, one per law; a point that does not build gives an invalid_input row
// per law.
std::vector<MechanicalSweepRow> RunPoint(const std::string& text, const std::string& source, const MechanicalSweepOptions& o,
                                         long point) {
  std::vector<ScenarioOverride> overrides = o.fixed;
  const std::vector<double> values = o.Values(point);
  for (std::size_t a = 0; a < values.size(); ++a) overrides.emplace_back(o.axes[a].key, values[a]);
  std::vector<MechanicalSweepRow> rows;
  std::optional<MechanicalScenario> scenario;
  std::string error;
  try {
    scenario = LoadMechanicalScenario(text, source, overrides);
    if (!o.controllers.empty()) scenario->SelectLaws(o.controllers);
  } catch (const std::exception& e) {
    scenario.reset();
    error = e.what();
  }
  const std::vector<std::string> names = [&] {
    if (!o.controllers.empty()) return o.controllers;
    std::vector<std::string> n;
    if (scenario) {
      for (const MechanicalScenario::Law& l : scenario->laws) n.push_back(l.name);
    } else {
      n.push_back("pd");  // the scenario's laws are unknown when it does not build
    }
    return n;
  }();
  for (std::size_t k = 0; k < names.size(); ++k) {
    rows.push_back(RunLaw(scenario ? &*scenario : nullptr, error, k, names[k], o, point, values));
  }
  return rows;
}


}  // namespace

bool MechanicalSweepOptions::IsValid(std::string* error) const {
  if (axes.empty()) return Violation("MechanicalSweepOptions", "axes", "none", "at least one KEY=LO:HI:N", error);
  for (const SweepAxis& a : axes) {
    if (!a.IsValid(error)) return false;
  }
  if (threads < 1) return Violation("MechanicalSweepOptions", "threads", std::to_string(threads), "threads >= 1", error);
  return true;
}

long MechanicalSweepOptions::Points() const {
  long points = 1;
  for (const SweepAxis& a : axes) points *= a.n;
  return points;
}

std::vector<double> MechanicalSweepOptions::Values(long point) const { return GridValues(axes, point); }

void RunMechanicalSweep(const std::string& text, const std::string& source, const MechanicalSweepOptions& options,
                        const std::function<void(const MechanicalSweepRow&)>& on_row, int rank, int ranks,
                        const std::function<bool()>& keep_going) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (ranks < 1 || rank < 0 || rank >= ranks) throw std::invalid_argument("RunMechanicalSweep: rank outside [0, ranks)");
  std::vector<long> mine;
  for (long p = rank; p < options.Points(); p += ranks) mine.push_back(p);
  RunMechanicalSweep(text, source, options, mine, on_row, keep_going);
}

void RunMechanicalSweep(const std::string& text, const std::string& source, const MechanicalSweepOptions& options,
                        const std::vector<long>& mine, const std::function<void(const MechanicalSweepRow&)>& on_row,
                        const std::function<bool()>& keep_going) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  for (std::size_t k = 0; k < mine.size(); ++k) {
    if (mine[k] < 0 || mine[k] >= options.Points() || (k > 0 && mine[k] <= mine[k - 1])) {
      throw std::invalid_argument("RunMechanicalSweep: points[" + std::to_string(k) + "] = " + std::to_string(mine[k]) +
                                  ". Violated constraint: increasing, in [0, " + std::to_string(options.Points()) + ").");
    }
  }
  // The base scenario is valid (throws otherwise) and names the laws when the options do not:
  // every point gets the same laws, so that every point has the same rows.
  MechanicalSweepOptions resolved = options;
  MechanicalScenario base = LoadMechanicalScenario(text, source, options.fixed);
  if (resolved.controllers.empty()) {
    for (const MechanicalScenario::Law& l : base.laws) resolved.controllers.push_back(l.name);
  } else {
    base.SelectLaws(resolved.controllers);
  }
  // Workers take the next point (in order); the calling thread delivers finished rows in grid
  // order. After a stop, the points already taken finish: they are contiguous, so every one of
  // them is delivered.
  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::size_t, std::vector<MechanicalSweepRow>> finished;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  int active = options.threads;
  auto worker = [&] {
    while (!stop) {
      const std::size_t k = next++;
      if (k >= mine.size()) break;
      std::vector<MechanicalSweepRow> rows = RunPoint(text, source, resolved, mine[k]);
      const std::lock_guard<std::mutex> lock(mutex);
      finished.emplace(k, std::move(rows));
      changed.notify_one();
    }
    const std::lock_guard<std::mutex> lock(mutex);
    --active;
    changed.notify_one();
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < options.threads; ++i) pool.emplace_back(worker);
  std::size_t delivered = 0;
  std::exception_ptr failure;
  std::unique_lock<std::mutex> lock(mutex);
  for (;;) {
    changed.wait(lock, [&] { return finished.count(delivered) > 0 || active == 0; });
    auto it = finished.find(delivered);
    if (it == finished.end()) break;
    const std::vector<MechanicalSweepRow> rows = std::move(it->second);
    finished.erase(it);
    lock.unlock();
    try {
      for (const MechanicalSweepRow& row : rows) on_row(row);
      ++delivered;
      if (keep_going && !keep_going()) stop = true;
    } catch (...) {  // the caller stops the sweep (Python's KeyboardInterrupt): join, then rethrow
      failure = std::current_exception();
      stop = true;
      lock.lock();
      break;
    }
    lock.lock();
  }
  lock.unlock();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

std::string MechanicalSweepCsvHeader(const std::vector<SweepAxis>& axes) {
  std::string h;
  for (const SweepAxis& a : axes) h += a.key + ",";
  return h + "controller,status,converged,d_eps_final,d_eps_initial,e_euclid_final,e_euclid_initial,reference_impacts,plant_impacts,missed_impacts,"
             "extra_impacts,last_impact_mismatch,max_impact_mismatch,contacts,sliding,end_time,u_requested_max,saturated_fraction,message\n";
}

std::string MechanicalSweepCsvLine(const MechanicalSweepRow& r) {
  std::ostringstream s;
  for (double v : r.values) s << FormatShortest(v) << ",";
  std::string message = r.message;
  for (char& c : message) {
    if (c == ',' || c == '\n') c = ';';
  }
  s << r.controller << "," << r.status << "," << (r.converged ? 1 : 0) << "," << FormatShortest(r.d_eps_final) << ","
    << FormatShortest(r.d_eps_initial) << "," << FormatShortest(r.e_final) << ","
    << FormatShortest(r.e_initial) << "," << r.reference_impacts << "," << r.plant_impacts << "," << r.missed_impacts << ","
    << r.extra_impacts << "," << FormatShortest(r.last_impact_mismatch) << "," << FormatShortest(r.max_impact_mismatch) << ","
    << r.contacts << "," << r.sliding << "," << FormatShortest(r.end_time) << "," << FormatShortest(r.u_requested_max) << ","
    << FormatShortest(r.saturated_fraction) << "," << message << "\n";
  return s.str();
}

}  // namespace hytrack

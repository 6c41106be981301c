#include "mechanical_sweep.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "figure_writer.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/mechanical_scenario.h"
#include "hytrack/scenario/sweep.h"
#include "atomic_file.h"
#include "staged_directory.h"

namespace hytrack::app {
namespace {

struct PointRow {
  std::string csv;        // the row after the axis values
  double e_final = 0.0;
  bool converged = false;
};

// Runs one grid point; a point whose values make the scenario invalid is a row, not an error.
PointRow RunPoint(const std::string& text, const std::string& source, const std::vector<ScenarioOverride>& overrides) {
  PointRow row;
  std::ostringstream s;
  try {
    const MechanicalScenario scenario = LoadMechanicalScenario(text, source, overrides);
    SimulatorOptions solver = scenario.solver;
    solver.output_dt = 0.0;  // the summary needs the start, the events and the end only
    const MechanicalResult r = MechanicalSimulator(solver).Simulate(scenario.problem);
    const TrackingEvaluation m = EvaluateImpacts(r, scenario.problem.t0, scenario.problem.t_end);
    const double last = m.last_matched.empty() ? std::nan("") : m.last_matched.back().mismatch;
    auto error = [](const MechanicalSample& x) {
      Eigen::VectorXd e(x.x_q.size() * 2);
      e << x.x_q - x.r_q, x.x_v - x.r_v;
      return e.norm();
    };
    const double e0 = error(r.samples.front()), e1 = error(r.samples.back());
    long contacts = 0;
    for (const MechanicalEvent& e : r.events) contacts += e.kind == EventKind::kStick;
    row.converged = r.ReachedEnd() && m.missed_impacts == 0 && m.extra_impacts == 0 && e1 <= 1e-3 * std::max(1.0, e0);
    row.e_final = e1;
    std::string message = r.message;
    for (char& c : message) if (c == ',' || c == '\n') c = ';';
    s << "pd," << ToString(r.status) << "," << (row.converged ? 1 : 0) << "," << FormatShortest(e1) << ","
      << FormatShortest(e0) << "," << m.reference_impact_count << "," << m.plant_impact_count << "," << m.missed_impacts
      << "," << m.extra_impacts << "," << FormatShortest(last) << "," << FormatShortest(m.max_matched_mismatch) << "," << contacts << "," << FormatShortest(r.end_time) << ","
      << FormatShortest(r.u_requested_max) << "," << FormatShortest(r.saturated_fraction) << "," << message;
  } catch (const std::exception& e) {
    std::string message = e.what();
    for (char& c : message) if (c == ',' || c == '\n') c = ';';
    s << "pd,invalid_input,0,nan,nan,0,0,0,0,nan,nan,0,nan,nan,nan," << message;
    row.e_final = std::nan("");
  }
  row.csv = s.str();
  return row;
}

}  // namespace

int RunMechanicalSweep(const SweepCommandOptions& o, const std::string& text) {
  std::ostream& err = std::cerr;
  SweepOptions options;
  try {
    if (!o.x1.empty() || !o.x2.empty()) {
      throw std::invalid_argument("--x1/--x2 name the 1-DOF initial state; an n-DOF sweep takes --set x0.q.I=LO:HI:N and x0.v.I");
    }
    for (const std::string& c : o.controllers) {
      if (c != "pd") throw std::invalid_argument("--controllers = '" + c + "'. Violated constraint: pd for an n-DOF scenario.");
    }
    for (const std::string& s : o.sets) options.axes.push_back(SweepAxis::Parse(s));
    if (options.axes.empty()) throw std::invalid_argument("an n-DOF sweep needs at least one --set KEY=LO:HI:N");
    std::string error;
    if (!options.IsValid(&error)) throw std::invalid_argument(error);
    LoadMechanicalScenario(text, o.scenario);  // the base scenario is valid
  } catch (const std::invalid_argument& e) {
    err << "hytrack sweep: " << e.what() << "\n";
    return 2;
  }
  long points = 1;
  for (const SweepAxis& a : options.axes) points *= a.n;
  auto values = [&](long point) {
    std::vector<double> v(options.axes.size());
    for (std::size_t a = options.axes.size(); a-- > 0;) {
      v[a] = options.axes[a].Value(static_cast<int>(point % options.axes[a].n));
      point /= options.axes[a].n;
    }
    return v;
  };
  std::unique_ptr<StagedDirectory> staged;
  try {
    staged = std::make_unique<StagedDirectory>(o.out);
  } catch (const std::exception& e) {
    err << "hytrack sweep: " << e.what() << "\n";
    return 4;
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<PointRow> rows(static_cast<std::size_t>(points));
  std::atomic<long> next{0};
  auto worker = [&] {
    for (long p = next++; p < points; p = next++) {
      std::vector<ScenarioOverride> overrides;
      const std::vector<double> v = values(p);
      for (std::size_t a = 0; a < v.size(); ++a) overrides.emplace_back(options.axes[a].key, v[a]);
      rows[static_cast<std::size_t>(p)] = RunPoint(text, o.scenario, overrides);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < std::max(1, o.threads); ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  try {
    std::ostringstream csv;
    for (const SweepAxis& a : options.axes) csv << a.key << ",";
    csv << "controller,status,converged,e_euclid_final,e_euclid_initial,reference_impacts,plant_impacts,missed_impacts,"
           "extra_impacts,last_impact_mismatch,max_impact_mismatch,contacts,end_time,u_requested_max,saturated_fraction,message\n";
    for (long p = 0; p < points; ++p) {
      for (double v : values(p)) csv << FormatShortest(v) << ",";
      csv << rows[static_cast<std::size_t>(p)].csv << "\n";
    }
    WriteFileAtomically(staged->path() / "sweep.csv", csv.str());
    std::vector<std::size_t> varying;
    for (std::size_t a = 0; a < options.axes.size(); ++a) {
      if (options.axes[a].n > 1) varying.push_back(a);
    }
    std::string note;
    if (varying.size() == 2) {
      std::ostringstream dat;
      dat << "# " << options.axes[varying[0]].key << " " << options.axes[varying[1]].key
          << " log10(|x - r|(t_end)) verdict(1 converged, 0 other)\n";
      double last_slow = std::nan("");
      for (long p = 0; p < points; ++p) {
        const std::vector<double> v = values(p);
        if (!std::isnan(last_slow) && v[varying[0]] != last_slow) dat << "\n";
        last_slow = v[varying[0]];
        const PointRow& r = rows[static_cast<std::size_t>(p)];
        dat << FormatShortest(v[varying[0]]) << " " << FormatShortest(v[varying[1]]) << " "
            << (std::isnan(r.e_final) ? std::string("NaN")  // an invalid point: a blank cell
                                      : FormatShortest(r.e_final > 0.0 ? std::log10(r.e_final) : -17.0))
            << " " << (r.converged ? 1 : 0) << "\n";
      }
      WriteFileAtomically(staged->path() / "map_pd.dat", dat.str());
      note = FigureWriter(staged->path())
                 .WriteHeatMaps({"pd"}, "map_", {options.axes[varying[0]].key, options.axes[varying[1]].key}, !o.no_plots,
                                "|x - r|");
    }
    staged->Commit();
    long converged = 0;
    for (const PointRow& r : rows) converged += r.converged;
    std::cout << "sweep: " << points << " points x 1 controller = " << points << " runs in " << seconds << " s ("
              << points / std::max(seconds, 1e-9) << " runs/s, " << std::max(1, o.threads) << " thread(s)); pd converged from "
              << converged << "\nwrote " << (staged->target() / "sweep.csv").string()
              << (varying.size() == 2 ? " and the heat map map_pd.*" : "") << "\n";
    if (!note.empty()) err << note;
  } catch (const std::exception& e) {
    err << "hytrack sweep: " << e.what() << "\n";
    return 4;
  }
  return 0;
}

}  // namespace hytrack::app

#include "mechanical_sweep.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>
#include <vector>

#include "atomic_file.h"
#include "figure_writer.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/mechanical_scenario.h"
#include "hytrack/scenario/mechanical_sweep.h"
#include "interrupt_guard.h"
#include "progress_meter.h"
#include "staged_directory.h"

namespace hytrack::app {
namespace {

// map_pd.dat: log10 d_ε(t_end) and the verdict over the two varying axes.
std::string HeatMapData(const MechanicalSweepOptions& options, const std::vector<MechanicalSweepRow>& rows,
                        std::size_t slow, std::size_t fast) {
  std::ostringstream dat;
  dat << "# " << options.axes[slow].key << " " << options.axes[fast].key
      << " log10(d_eps(t_end)) verdict(1 converged, 0 other)\n";
  double last_slow = std::nan("");
  for (const MechanicalSweepRow& r : rows) {
    if (!std::isnan(last_slow) && r.values[slow] != last_slow) dat << "\n";
    last_slow = r.values[slow];
    dat << FormatShortest(r.values[slow]) << " " << FormatShortest(r.values[fast]) << " "
        << (std::isnan(r.d_eps_final) ? std::string("NaN")  // an invalid point: a blank cell
                                      : FormatShortest(r.d_eps_final > 0.0 ? std::log10(r.d_eps_final) : -17.0))
        << " " << (r.converged ? 1 : 0) << "\n";
  }
  return dat.str();
}

}  // namespace

int RunMechanicalSweepCommand(const SweepCommandOptions& o, const std::string& text, int rank, int ranks) {
  std::ostream& err = std::cerr;
  const bool root = rank == 0;
  MechanicalSweepOptions options;
  try {
    if (!o.x1.empty() || !o.x2.empty()) {
      throw std::invalid_argument("--x1/--x2 name the 1-DOF initial state; an n-DOF sweep takes --set x0.q.I=LO:HI:N and x0.v.I");
    }
    for (const std::string& c : o.controllers) {
      if (c != "pd") throw std::invalid_argument("--controllers = '" + c + "'. Violated constraint: pd for an n-DOF scenario.");
    }
    for (const std::string& s : o.sets) options.axes.push_back(SweepAxis::Parse(s));
    if (options.axes.empty()) throw std::invalid_argument("an n-DOF sweep needs at least one --set KEY=LO:HI:N");
    options.threads = o.threads;
    if (!o.method.empty()) options.method = ParseIntegrationMethod(o.method);
    std::string error;
    if (!options.IsValid(&error)) throw std::invalid_argument(error);
    // The base scenario, with the method the sweep uses, is valid.
    std::vector<ScenarioOverride> method;
    if (!o.method.empty()) method.emplace_back("solver.method", o.method);
    LoadMechanicalScenario(text, o.scenario, method);
  } catch (const std::invalid_argument& e) {
    if (root) err << "hytrack sweep: " << e.what() << "\n";
    return 2;
  }
  const long points = options.Points();
  std::unique_ptr<StagedDirectory> staged;
  try {
    if (root) staged = std::make_unique<StagedDirectory>(o.out);
  } catch (const std::exception& e) {
    err << "hytrack sweep: " << e.what() << "\n";
    return 4;
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<MechanicalSweepRow> rows;
  int signal = 0;
  try {
    ProgressMeter progress("sweep", "points", o.progress_interval, 0.0, ranks);
    std::string mine;  // this rank's rows, as CSV lines in its grid order
    const long share = (points - rank + ranks - 1) / ranks;
    long done = 0;
    // SIGINT/SIGTERM with one process: the rows delivered so far stay, complete and in grid
    // order; the points running finish, no new one starts (under MPI the signal ends the
    // processes, as for 1-DOF sweeps).
    std::optional<InterruptGuard> interrupt;
    if (ranks == 1) interrupt.emplace();
    RunMechanicalSweep(
        text, o.scenario, options,
        [&](const MechanicalSweepRow& r) {
          if (ranks == 1) {
            rows.push_back(r);
          } else {
            mine += MechanicalSweepCsvLine(r);
          }
          ++done;
          if (root) progress.Update(static_cast<double>(done), static_cast<double>(share),
                                    std::to_string(done) + "/" + std::to_string(share) + " points");
        },
        rank, ranks, [&] { return ranks > 1 || InterruptGuard::Received() == 0; });
    progress.Finish();
    signal = ranks == 1 ? InterruptGuard::Received() : 0;
    if (ranks > 1) {
      // Rank r ran the points r, r + N, …: rank 0 interleaves them back into grid order.
      const std::vector<std::string> parts = GatherRankStrings(mine, rank, ranks);
      if (!root) return 0;
      std::vector<std::istringstream> in;
      for (const std::string& p : parts) in.emplace_back(p);
      for (long p = 0; p < points; ++p) {
        std::string line;
        if (!std::getline(in[static_cast<std::size_t>(p % ranks)], line)) throw std::runtime_error("a rank sent fewer rows than expected");
        MechanicalSweepRow r;  // only the CSV line and the heat map's fields are needed at rank 0
        r.point = p;
        r.values = options.Values(p);
        std::vector<std::string> cells;
        std::stringstream cs(line);
        for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
        const std::size_t a = options.axes.size();
        r.status = cells.at(a + 1);
        r.converged = cells.at(a + 2) == "1";
        r.d_eps_final = std::strtod(cells.at(a + 3).c_str(), nullptr);
        r.message = line;  // the whole line, written as it came
        rows.push_back(r);
      }
    }
  } catch (const std::exception& e) {
    err << "hytrack sweep: " << e.what() << "\n";
    return 4;
  }
  if (!root) return 0;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  try {
    std::string csv = MechanicalSweepCsvHeader(options.axes);
    for (const MechanicalSweepRow& r : rows) csv += ranks == 1 ? MechanicalSweepCsvLine(r) : r.message + "\n";
    WriteFileAtomically(staged->path() / "sweep.csv", csv);
    if (signal != 0) {
      staged->Commit();
      err << "hytrack sweep: interrupted by " << InterruptGuard::Name(signal) << " after " << rows.size() << " of "
          << points << " points; wrote their rows to " << (staged->target() / "sweep.csv").string() << "\n";
      return InterruptGuard::ExitCode(signal);
    }
    std::vector<std::size_t> varying;
    for (std::size_t a = 0; a < options.axes.size(); ++a) {
      if (options.axes[a].n > 1) varying.push_back(a);
    }
    std::string note;
    if (varying.size() == 2) {
      WriteFileAtomically(staged->path() / "map_pd.dat", HeatMapData(options, rows, varying[0], varying[1]));
      note = FigureWriter(staged->path())
                 .WriteHeatMaps({"pd"}, "map_", {options.axes[varying[0]].key, options.axes[varying[1]].key}, !o.no_plots,
                                "d_{/Symbol e}");
    }
    staged->Commit();
    long converged = 0;
    for (const MechanicalSweepRow& r : rows) converged += r.converged;
    std::cout << "sweep: " << points << " points x 1 controller = " << points << " runs in " << seconds << " s ("
              << points / std::max(seconds, 1e-9) << " runs/s, " << ranks << " process(es) x " << std::max(1, o.threads)
              << " thread(s)); pd converged from " << converged << "\nwrote " << (staged->target() / "sweep.csv").string()
              << (varying.size() == 2 ? " and the heat map map_pd.*" : "") << "\n";
    if (!note.empty()) err << note;
  } catch (const std::exception& e) {
    err << "hytrack sweep: " << e.what() << "\n";
    return 4;
  }
  return 0;
}

}  // namespace hytrack::app

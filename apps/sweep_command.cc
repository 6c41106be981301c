#include "sweep_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#ifdef HYTRACK_WITH_MPI
#include <mpi.h>
#endif

#include "compare_command.h"
#include "figure_writer.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/sweep.h"
#include "hytrack/solver/hybrid_simulator.h"
#include "interrupt_guard.h"
#include "mechanical_sweep.h"
#include "hytrack/scenario/mechanical_scenario.h"
#include "progress_meter.h"
#include "scenario_input.h"
#include "staged_directory.h"

namespace hytrack::app {
namespace {

using Clock = std::chrono::steady_clock;

// Thrown by the row sink to stop a sweep at a signal (RunSweep rethrows it after the workers).
struct SweepInterrupted {};

std::string ProgressDetail(long done, long total) {
  return std::to_string(done) + "/" + std::to_string(total) + " points";
}

// Writes sweep.csv and the heat-map data from CSV lines in grid order.
class SweepWriter {
 public:
  SweepWriter(const std::filesystem::path& dir, const SweepGrid& grid,
              const std::vector<std::string>& controllers)
      : grid_(grid), csv_(dir / "sweep.csv") {
    if (!csv_) throw std::runtime_error("cannot write " + (dir / "sweep.csv").string());
    csv_ << SweepCsvHeader(grid);
    // A heat map when exactly two axes have more than one value: over the initial state
    // (roa_<law>, the region of attraction) or over any two keys (map_<law>, e.g. a gain sweep).
    std::vector<std::size_t> varying_axes;
    for (std::size_t a = 0; a < grid.axes().size(); ++a) {
      if (grid.axes()[a].n > 1) varying_axes.push_back(a);
    }
    heat_map_ = varying_axes.size() == 2;
    if (heat_map_) {
      map_axes_ = {varying_axes[0], varying_axes[1]};
      map_prefix_ = varying_axes[0] == 0 && varying_axes[1] == 1 ? "roa_" : "map_";
    }
    // Robustness curves when exactly one --set key varies and the initial state is fixed.
    int varying = 0;
    for (std::size_t a = 2; a < grid.axes().size(); ++a) {
      if (grid.axes()[a].n > 1) {
        ++varying;
        robustness_axis_ = a;
      }
    }
    if (grid.axes()[0].n == 1 && grid.axes()[1].n == 1 && varying == 1) {
      robustness_key_ = grid.axes()[robustness_axis_].key;
      robustness_path_ = dir / ("robustness_" + robustness_key_ + ".dat");
      controllers_ = controllers;
    }
    if (heat_map_) {
      for (const std::string& c : controllers) {
        maps_[c] = std::make_unique<std::ofstream>(dir / (map_prefix_ + c + ".dat"));
        *maps_[c] << "# " << grid.axes()[map_axes_.first].key << " " << grid.axes()[map_axes_.second].key
                  << " log10(d_eps_final) verdict(1 converged, 2 converging, 0 other), law " << c << "\n";
      }
    }
  }

  bool heat_map() const { return heat_map_; }
  /// "roa_" for a map over the initial state, "map_" for one over two other keys.
  const std::string& map_prefix() const { return map_prefix_; }
  /// The keys of the heat map's x and y axes.
  std::pair<std::string, std::string> map_keys() const {
    return {grid_.axes()[map_axes_.first].key, grid_.axes()[map_axes_.second].key};
  }
  /// The one swept scenario key of a robustness sweep (no initial-state grid), or "".
  const std::string& robustness_key() const { return robustness_key_; }

  void Add(const std::string& line) {
    csv_ << line;
    if (!robustness_key_.empty()) AddRobustness(line);
    if (!heat_map_) return;
    // <axis values>,controller,status,converged,d_eps_final,...,verdict,time_to_converge
    const std::size_t keys = grid_.axes().size();
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string item; std::getline(ss, item, ',');) f.push_back(item);
    const std::string& law = f[keys];
    std::ofstream& out = *maps_.at(law);
    const double slow = std::strtod(f[map_axes_.first].c_str(), nullptr);
    const double d = std::strtod(f[keys + 3].c_str(), nullptr);
    const std::string& verdict = f[keys + 16];
    auto& last = last_x1_[law];
    if (last.first && last.second != slow) out << "\n";
    last = {true, slow};
    out << f[map_axes_.first] << " " << f[map_axes_.second] << " " << (d > 0.0 ? std::log10(d) : -17.0) << " "
        << (verdict == "converged" ? 1 : verdict == "converging" ? 2 : 0) << "\n";
  }

  void Close() {
    csv_.close();
    if (!csv_) throw std::runtime_error("writing sweep.csv failed");
    for (auto& [name, out] : maps_) out->close();
    if (robustness_key_.empty()) return;
    // value, then per law: d_eps_ultimate (the largest over the value's runs) and the fraction
    // of its runs that track: d_eps_ultimate <= 1 % of max(1, d_eps(0)).
    std::ofstream out(robustness_path_);
    out << "# " << robustness_key_;
    for (const std::string& c : controllers_) out << " " << c << ":d_eps_ultimate " << c << ":tracking_fraction";
    out << "\n";
    for (const auto& [value, laws] : robustness_) {
      out << FormatShortest(value);
      for (const std::string& c : controllers_) {
        const auto it = laws.find(c);
        if (it == laws.end()) {
          out << " NaN NaN";
          continue;
        }
        const Tally& t = it->second;
        out << " " << FormatShortest(t.ultimate) << " " << FormatShortest(t.tracking / t.runs);
      }
      out << "\n";
    }
    if (!out) throw std::runtime_error("writing " + robustness_path_.string() + " failed");
  }

 private:
  struct Tally {
    double ultimate = 0.0;
    double tracking = 0.0;
    double runs = 0.0;
  };

  void AddRobustness(const std::string& line) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string item; std::getline(ss, item, ',');) f.push_back(item);
    const std::size_t keys = grid_.axes().size();
    if (f.size() < keys + 4 || f[keys + 1] == "invalid_input") return;
    const double value = std::strtod(f[robustness_axis_].c_str(), nullptr);
    Tally& t = robustness_[value][f[keys]];
    const double ultimate = std::strtod(f[keys + 13].c_str(), nullptr);  // d_eps_ultimate
    t.ultimate = std::max(t.ultimate, ultimate);
    const double initial = std::strtod(f[keys + 6].c_str(), nullptr);  // d_eps_initial
    t.tracking += ultimate <= 1e-2 * std::max(1.0, initial) ? 1.0 : 0.0;
    t.runs += 1.0;
  }

  std::string robustness_key_;
  std::size_t robustness_axis_ = 0;
  std::filesystem::path robustness_path_;
  std::vector<std::string> controllers_;
  std::map<double, std::map<std::string, Tally>> robustness_;
  const SweepGrid& grid_;
  std::ofstream csv_;
  bool heat_map_ = false;
  std::pair<std::size_t, std::size_t> map_axes_{0, 1};
  std::string map_prefix_ = "roa_";
  std::map<std::string, std::unique_ptr<std::ofstream>> maps_;
  std::map<std::string, std::pair<bool, double>> last_x1_;
};

#ifdef HYTRACK_WITH_MPI
// Sends a string to rank 0 / receives one from `rank`.
void SendString(const std::string& s) {
  const long size = static_cast<long>(s.size());
  MPI_Send(&size, 1, MPI_LONG, 0, 1, MPI_COMM_WORLD);
  MPI_Send(s.data(), static_cast<int>(size), MPI_CHAR, 0, 2, MPI_COMM_WORLD);
}
std::string ReceiveString(int rank) {
  long size = 0;
  MPI_Recv(&size, 1, MPI_LONG, rank, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  std::string s(static_cast<std::size_t>(size), '\0');
  MPI_Recv(s.data(), static_cast<int>(size), MPI_CHAR, rank, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}
#endif

}  // namespace

CLI::App* AddSweepCommand(CLI::App& app, SweepCommandOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Run every controller over the Cartesian grid of initial states and scenario keys and write\n"
      "one summary row per run to DIR/sweep.csv, plus region-of-attraction heat maps.\n"
      "Under mpirun (when built with MPI) the points are split across the ranks.");
  cmd->add_option("--scenario", o->scenario, "YAML scenario file (default: the paper's example)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--x1", o->x1, "LO:HI:N, x1(0) grid (inclusive; default: the scenario's x0)");
  cmd->add_option("--x2", o->x2, "LO:HI:N, x2(0) grid (inclusive; default: the scenario's x0)");
  cmd->add_option("--set", o->sets, "KEY=LO:HI:N, a numeric scenario key to sweep (repeatable)");
  cmd->add_option("--controllers", o->controllers, "comma-separated laws (default: the scenario's)")
      ->delimiter(',');
  cmd->add_option("--method", o->method,
                  "integrator for every run: adams, bdf or affine (default: the scenario's)");
  cmd->add_option("-j,--threads", o->threads, "worker threads per process, >= 1")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output directory (replaced as a whole)")->capture_default_str();
  cmd->add_option("--progress-interval", o->progress_interval,
                  "seconds between progress lines when stderr is not a terminal")
      ->capture_default_str();
  cmd->add_flag("--no-plots", o->no_plots, "write the heat-map scripts and data but do not render");
  AddAllowUnverifiedFlag(cmd, &o->allow_unverified);
  return cmd;
}

std::vector<std::string> GatherRankStrings(const std::string& mine, int rank, int ranks) {
  std::vector<std::string> parts;
  if (ranks == 1) return {mine};
#ifdef HYTRACK_WITH_MPI
  if (rank != 0) {
    SendString(mine);
    return parts;
  }
  parts.push_back(mine);
  for (int r = 1; r < ranks; ++r) parts.push_back(ReceiveString(r));
#else
  (void)rank;
#endif
  return parts;
}

int RunSweepCommand(const SweepCommandOptions& o) {
  int rank = 0, ranks = 1;
#ifdef HYTRACK_WITH_MPI
  // Only under mpirun: a plain `hytrack sweep` must not need an MPI runtime.
  const bool use_mpi = std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr;
  struct MpiSession {
    bool active;
    explicit MpiSession(bool a) : active(a) { if (active) MPI_Init(nullptr, nullptr); }
    ~MpiSession() { if (active) MPI_Finalize(); }
  } mpi(use_mpi);
  if (use_mpi) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  }
#endif
  if (!o.scenario.empty()) {  // an n-DOF scenario (a top-level model: key)
    std::ifstream in(o.scenario);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (IsMechanicalScenario(text)) return RunMechanicalSweepCommand(o, text, rank, ranks);
  }
  const bool root = rank == 0;
  std::ostream& err = std::cerr;

  std::unique_ptr<ScenarioDocument> document;
  SweepOptions options;
  std::unique_ptr<SweepGrid> grid;
  std::vector<std::string> controllers;
  bool base_integrated_with_closed_form = false;
  try {
    document = std::make_unique<ScenarioDocument>(LoadScenarioDocument(o.scenario));
    std::string error;
    auto axis = [](const std::string& key, const std::string& range) {
      try {
        return SweepAxis::Parse(key + "=" + range);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("--" + key.substr(0, 2) + " " + e.what());
      }
    };
    if (!o.x1.empty()) options.axes.push_back(axis("x1_0", o.x1));
    if (!o.x2.empty()) options.axes.push_back(axis("x2_0", o.x2));
    std::vector<ScenarioOverride> fixed;  // --set KEY=WORD (gains.P=synthesize): the same at every point
    for (const std::string& text : o.sets) {
      if (text.find('=') == std::string::npos) {
        throw std::invalid_argument("--set '" + text + "'. Violated constraint: KEY=LO:HI:N.");
      }
      const std::string value = text.substr(text.find('=') + 1);
      if (value.find(':') == std::string::npos) {
        std::vector<ScenarioOverride> one = ParseSetArguments({text});
        if (!one[0].text.empty()) {
          fixed.push_back(one[0]);
          continue;
        }
      }
      try {
        options.axes.push_back(SweepAxis::Parse(text));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("--set ") + e.what());
      }
    }
    document->Fix(fixed);
    const Scenario base = document->Build();  // refused here when a fixed word does not fit
    if (!(o.progress_interval > 0.0) || !std::isfinite(o.progress_interval)) {
      throw std::invalid_argument("--progress-interval = " + FormatShortest(o.progress_interval) +
                                  ". Violated constraint: > 0 and finite.");
    }
    options.controllers = o.controllers;
    options.threads = o.threads;
    if (!o.method.empty()) options.method = ParseIntegrationMethod(o.method);
    if (!options.IsValid(&error)) throw std::invalid_argument(error);
    grid = std::make_unique<SweepGrid>(options, base.x0);
    // Every combination of the swept scenario keys (x1(0), x2(0) do not change the model) must
    // build, and Theorem 2's conditions are checked for each: the first violation is an error
    // unless --allow-unverified. Beyond kMaxChecked combinations only the two corners are.
    constexpr long kMaxChecked = 100000;
    SweepOptions keys_only = options;
    keys_only.axes.erase(std::remove_if(keys_only.axes.begin(), keys_only.axes.end(),
                                        [](const SweepAxis& a) { return a.key == "x1_0" || a.key == "x2_0"; }),
                         keys_only.axes.end());
    const SweepGrid combos(keys_only, base.x0);
    std::vector<long> to_check;
    if (combos.size() <= kMaxChecked) {
      for (long p = 0; p < combos.size(); ++p) to_check.push_back(p);
    } else {
      to_check = {0, combos.size() - 1};
    }
    controllers = options.controllers;
    if (controllers.empty()) {
      for (const ControllerSpec& c : base.controllers) controllers.push_back(c.name);
    }
    if (options.method) {  // e.g. --method affine for a model that is not affine: refused here
      Scenario with_method = base;
      with_method.solver.method = *options.method;
      with_method.SelectControllers(controllers);
      if (!with_method.IsValid(&error)) throw std::invalid_argument(error);
    }
    long violations = 0;
    std::string first_report;
    for (long p : to_check) {
      const std::vector<double> values = combos.Values(p);
      std::vector<ScenarioOverride> overrides;
      std::string where;
      for (std::size_t a = 2; a < values.size(); ++a) {
        overrides.push_back({combos.axes()[a].key, values[a]});
        where += (where.empty() ? "" : ", ") + combos.axes()[a].key + " = " + FormatShortest(values[a]);
      }
      Scenario point = document->Build(overrides);
      point.SelectControllers(controllers);
      if (TheoremTwoViolations(point).empty()) continue;
      if (violations++ == 0) {
        std::ostringstream report;
        GateTheoremTwo(point, o.allow_unverified, "sweep", report);
        first_report = report.str() + (where.empty() ? "" : "  (at the sweep point " + where + ")\n");
        if (!o.allow_unverified) break;
      }
    }
    if (violations > 0 && root) {
      if (!o.allow_unverified) {
        err << first_report;
      } else {
        err << first_report << "  " << violations << " of " << to_check.size()
            << " checked key combinations violate Theorem 2's conditions; running anyway "
               "(--allow-unverified); the theorem_two column of sweep.csv marks each row\n";
      }
    }
    if (violations > 0 && !o.allow_unverified) return 2;
    base_integrated_with_closed_form =
        base.reference_source == ReferenceSource::kIntegrated && base.closed_form_reference != nullptr;
    // When the reference violates Assumption 1 within the horizon, the runs end there. Say so
    // once, before the sweep, from one run of the base scenario. (The integrated reference is
    // integrated with each plant, so its drift, and where it fails, still differ a little by
    // point: the count after the sweep says how many runs it ended.)
    if (root) {
      Scenario probe = base;
      probe.SelectControllers({"pd"});
      SimulatorOptions solver = probe.solver;
      solver.output_dt = 0.0;
      const SimulationResult reference = HybridSimulator(solver).Simulate(probe.MakeProblem(probe.controllers[0]));
      if (reference.status == SimulationStatus::kReferenceViolatesAssumption1) {
        err << "hytrack sweep: warning: the " << ToString(base.reference_source)
            << " reference violates Assumption 1 at t = " << FormatShortest(reference.end_time) << " ("
            << reference.message << "), so every run of the sweep ends there with status "
               "reference_violates_assumption_1"
            << (base.reference_source == ReferenceSource::kIntegrated && base.closed_form_reference
                    ? ": its phase drifts from the closed form; use --set reference.source=analytic, or a shorter t_end"
                    : ": give a reference that satisfies it, or a shorter t_end")
            << " (hytrack check shows the reference)\n";
      }
    }
  } catch (const std::invalid_argument& e) {
    if (root) err << "hytrack sweep: " << e.what() << "\n";
    return 2;
  }

  try {
    std::unique_ptr<StagedDirectory> staged;
    std::unique_ptr<SweepWriter> writer;
    if (root) {
      staged = std::make_unique<StagedDirectory>(o.out);
      writer = std::make_unique<SweepWriter>(staged->path(), *grid, controllers);
    }
    ProgressMeter progress("sweep", "points", o.progress_interval, 0.0, ranks);
    const auto start = Clock::now();
    long rows = 0;
    long reference_failures = 0;  // runs ended by the reference, not by the law
    int signal = 0;
    if (ranks == 1) {
      // SIGINT/SIGTERM: the points delivered so far stay, complete and in grid order; the
      // points running finish, no new one starts (under MPI the signal ends the processes).
      const InterruptGuard interrupt;
      try {
        RunSweep(*document, options,
                 [&](const SweepRow& r) {
                   if (r.controller == controllers.front() && InterruptGuard::Received() != 0) {
                     throw SweepInterrupted();
                   }
                   writer->Add(SweepCsvLine(r));
                   ++rows;
                   if (r.status == "reference_violates_assumption_1") ++reference_failures;
                 },
                 [&](long done, long total) { progress.Update(done, total, ProgressDetail(done, total)); });
      } catch (const SweepInterrupted&) {
        signal = InterruptGuard::Received();
      }
      progress.Finish();
    } else {
#ifdef HYTRACK_WITH_MPI
      // Rank r runs the points r, r + N, …; rank 0 interleaves the ranks' rows back into grid
      // order (point p comes from rank p mod N, one row per controller), so sweep.csv is
      // identical to a single-process run.
      std::string mine;
      RunSweep(*document, options, [&](const SweepRow& r) { mine += SweepCsvLine(r); },
               [&](long done, long total) { if (root) progress.Update(done, total, ProgressDetail(done, total)); }, rank, ranks);
      if (!root) {
        SendString(mine);
      } else {
        std::vector<std::stringstream> parts(static_cast<std::size_t>(ranks));
        parts[0].str(mine);
        for (int r = 1; r < ranks; ++r) parts[static_cast<std::size_t>(r)].str(ReceiveString(r));
        for (long p = 0; p < grid->size(); ++p) {
          std::stringstream& from = parts[static_cast<std::size_t>(p % ranks)];
          for (std::size_t c = 0; c < controllers.size(); ++c) {
            std::string line;
            if (!std::getline(from, line)) throw std::runtime_error("a rank sent fewer rows than expected");
            writer->Add(line + "\n");
            ++rows;
            if (line.find(",reference_violates_assumption_1,") != std::string::npos) ++reference_failures;
          }
        }
      }
#endif
    }
    if (!root) return 0;
    writer->Close();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (signal != 0) {
      // The heat maps and curves would be partial: sweep.csv only.
      staged->Commit();
      err << "hytrack sweep: interrupted by " << InterruptGuard::Name(signal) << " after "
          << rows / static_cast<long>(controllers.size()) << " of " << grid->size()
          << " points; wrote their rows to " << (staged->target() / "sweep.csv").string() << "\n";
      return InterruptGuard::ExitCode(signal);
    }
    std::string note;
    if (reference_failures > 0) {
      // The integrated reference is integrated with each plant, so its drift can differ by run.
      note += "hytrack sweep: " + std::to_string(reference_failures) + " of " + std::to_string(rows) +
              " runs ended with reference_violates_assumption_1 (the reference's impacts accumulated: "
              "the end_time column says when); their rows say nothing about the laws" +
              (base_integrated_with_closed_form ? "; --set reference.source=analytic uses the closed form, which does not drift"
                                                : "") + "\n";
    }
    if (writer->heat_map()) {
      note += FigureWriter(staged->path())
                  .WriteHeatMaps(controllers, writer->map_prefix(), writer->map_keys(), !o.no_plots);
    }
    if (!writer->robustness_key().empty()) {
      note += FigureWriter(staged->path()).WriteRobustness(writer->robustness_key(), controllers, !o.no_plots);
    }
    staged->Commit();
    std::cout << "sweep: " << grid->size() << " points x " << controllers.size() << " controllers = "
              << rows << " runs in " << seconds << " s (" << rows / std::max(seconds, 1e-9)
              << " runs/s, " << ranks << " process(es) x " << o.threads << " thread(s))\n"
              << "wrote " << (staged->target() / "sweep.csv").string()
              << (writer->heat_map() ? (o.no_plots ? " and the heat-map data and scripts " + writer->map_prefix() + "*"
                                                   : " and the heat maps " + writer->map_prefix() + "*")
                                     : "")
              << (writer->robustness_key().empty() ? ""
                                                   : " and the robustness curves robustness_" +
                                                         writer->robustness_key() + ".*")
              << "\n";
    if (!note.empty()) err << note;
  } catch (const std::exception& e) {
    err << "hytrack sweep: " << e.what() << "\n";
    return 4;
  }
  return 0;
}

}  // namespace hytrack::app

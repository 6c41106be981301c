#include "sweep_command.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#ifdef HYTRACK_WITH_MPI
#include <mpi.h>
#endif

#include "compare_command.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/sweep.h"
#include "hytrack/solver/simulator.h"
#include "interrupt_guard.h"
#include "scenario_input.h"
#include "sweep_session.h"
#include "hytrack/scenario/sweep_definition.h"

namespace hytrack::app {
namespace {

// Thrown by the row sink to stop a sweep at a signal (RunSweep rethrows it after the workers).
struct SweepInterrupted {};

}  // namespace

CLI::App* AddSweepCommand(CLI::App& app, SweepCommandOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Run every controller over the Cartesian grid of initial states and scenario keys and write\n"
      "one summary row per run to DIR/sweep.csv, plus region-of-attraction heat maps.\n"
      "Under mpirun (when built with MPI) the points are split across the ranks.");
  CLI::Option* file =
      cmd->add_option("FILE", o->scenario, "YAML scenario file (default: the paper's example)")->check(CLI::ExistingFile);
  cmd->add_option("--scenario", o->scenario, "the same as FILE")->check(CLI::ExistingFile)->excludes(file);
  cmd->add_option("--x1", o->x1, "LO:HI:N, the grid of x1(0) = q1(0) (inclusive; default: the scenario's x0)");
  cmd->add_option("--x2", o->x2, "LO:HI:N, the grid of x2(0) = v1(0) (inclusive; default: the scenario's x0)");
  cmd->add_option("--set", o->sets,
                  "KEY=LO:HI:N, a numeric scenario key to sweep, or an initial state q<i>_0, v<i>_0 (repeatable)");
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
  cmd->add_option("--format", o->formats,
                  "comma-separated output formats: csv (always written), mat (MATLAB: sweep.csv's columns in "
                  "sweep.mat)")
      ->delimiter(',')
      ->check(CLI::IsMember({"csv", "mat"}));
  cmd->add_flag("--resume", o->resume,
                "continue the sweep recorded in the journal OUT.journal (killed, interrupted or preempted):\n"
                "only the points it lacks run; refused when the sweep's definition changed");
  cmd->add_option("--part", o->part,
                  "K/N: run the K-th of N shares of the grid (points p with p mod N = K - 1) into --out;\n"
                  "join the N part directories with `hytrack sweep-merge`");
  AddAllowUnverifiedFlag(cmd, &o->allow_unverified);
  return cmd;
}

int RunSweepCommand(const SweepCommandOptions& o) {
  int rank = 0, ranks = 1;
#ifdef HYTRACK_WITH_MPI
  // Only under mpirun: a plain `hytrack sweep` must not need an MPI runtime.
  const bool use_mpi = std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr;
#else
  const bool use_mpi = false;
#endif
  // SIGINT/SIGTERM from here on, MPI_Init included (Open MPI installs no handler for them):
  // during validation nothing is written and the exit is 128 + the signal; once the sweep runs,
  // RunSweepSession keeps every finished point. The guard outlives MPI_Finalize (declared first).
  const InterruptGuard interrupt(use_mpi ? InterruptGuard::Repeat::kRecord : InterruptGuard::Repeat::kKill);
#ifdef HYTRACK_WITH_MPI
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
  const bool root = rank == 0;
  std::ostream& err = std::cerr;

  std::unique_ptr<ScenarioDocument> document;
  SweepOptions options;
  std::unique_ptr<SweepGrid> grid;
  std::vector<std::string> controllers;
  bool base_integrated_with_closed_form = false;
  std::vector<std::string> fixed_sets;  // --set KEY=WORD as given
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
    if (!o.x1.empty()) options.axes.push_back(axis("x1_0", o.x1));  // x1 = q1, x2 = v1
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
          fixed_sets.push_back(text);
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
    grid = std::make_unique<SweepGrid>(options);
    for (const SweepAxis& a : grid->axes()) {
      bool velocity = false;
      int index = 0;
      if (InitialStateKey(a.key, &velocity, &index) && index >= base.num_dofs()) {
        throw std::invalid_argument("--set " + a.key + ". Violated constraint: a coordinate of the model (n = " +
                                    std::to_string(base.num_dofs()) + ": q1_0..q" + std::to_string(base.num_dofs()) +
                                    "_0, v1_0..v" + std::to_string(base.num_dofs()) + "_0).");
      }
    }
    // Every combination of the swept scenario keys (the initial state does not change the
    // model) must build, and Theorem 2's conditions are checked for each: the first violation
    // is an error unless --allow-unverified. Beyond kMaxChecked combinations only the two
    // corners are.
    constexpr long kMaxChecked = 100000;
    SweepOptions keys_only = options;
    keys_only.axes.erase(std::remove_if(keys_only.axes.begin(), keys_only.axes.end(),
                                        [](const SweepAxis& a) {
                                          bool velocity = false;
                                          int index = 0;
                                          return InitialStateKey(a.key, &velocity, &index);
                                        }),
                         keys_only.axes.end());
    const SweepGrid combos(keys_only);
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
      if (!with_method.IsValid(&error)) {
        const std::string member = "SimulatorOptions::method";  // the option the user wrote
        const std::size_t at = error.find(member);
        if (at != std::string::npos) error.replace(at, member.size(), "--method");
        throw std::invalid_argument(error);
      }
    }
    long violations = 0;
    std::string first_report;
    for (long p : to_check) {
      const std::vector<double> values = combos.Values(p);
      std::vector<ScenarioOverride> overrides;
      std::string where;
      for (std::size_t a = 0; a < values.size(); ++a) {
        overrides.push_back({combos.axes()[a].key, values[a]});
        where += (where.empty() ? "" : ", ") + combos.axes()[a].key + " = " + FormatShortest(values[a]);
      }
      Scenario point;
      try {
        point = document->Build(overrides);
        point.SelectControllers(controllers);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string(e.what()) + (where.empty() ? "" : " (at the sweep point " + where + ")"));
      }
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
    base_integrated_with_closed_form = base.reference_source == ReferenceSource::kIntegrated && base.reference &&
                                       base.reference->HasClosedForm();
    // When the reference violates Assumption 1 within the horizon, the runs end there. Say so
    // once, before the sweep, from one run of the base scenario. (The integrated reference is
    // integrated with each plant, so its drift, and where it fails, still differ a little by
    // point: the count after the sweep says how many runs it ended.)
    if (root && base.has_reference()) {
      Scenario probe = base;
      probe.SelectControllers({"pd"});
      SimulatorOptions solver = probe.solver;
      solver.output_dt = 0.0;
      const SimulationResult reference = Simulator(solver).Simulate(probe.MakeProblem(probe.controllers[0]));
      if (reference.status == SimulationStatus::kReferenceViolatesAssumption1) {
        err << "hytrack sweep: warning: the " << ToString(base.reference_source)
            << " reference violates Assumption 1 at t = " << FormatShortest(reference.end_time) << " ("
            << reference.message << "), so every run of the sweep ends there with status "
               "reference_violates_assumption_1"
            << (base_integrated_with_closed_form
                    ? ": its phase drifts from the closed form; use --set reference.source=analytic, or a shorter t_end"
                    : ": give a reference that satisfies it, or a shorter t_end")
            << " (hytrack check shows the reference)\n";
      }
    }
  } catch (const std::invalid_argument& e) {
    if (root) err << "hytrack sweep: " << e.what() << "\n";
    return 2;
  }

  SweepDefinition definition;
  definition.scenario_file = o.scenario;
  if (!o.scenario.empty()) {
    std::ifstream in(o.scenario, std::ios::binary);
    definition.scenario.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  definition.axes = grid->axes();
  definition.fixed = fixed_sets;
  definition.controllers = controllers;
  definition.method = o.method;
  definition.version = HytrackVersion();
  try {
    if (!o.part.empty()) std::tie(definition.part, definition.parts) = ParsePart(o.part);
  } catch (const std::invalid_argument& e) {
    if (root) err << "hytrack sweep: " << e.what() << "\n";
    return 2;
  }
  const long per_point = definition.RowsPerPoint();
  const SweepPointRunner run = [&](const std::vector<long>& points,
                                   const std::function<void(long, const std::string&)>& deliver,
                                   const std::function<bool()>& keep_going) {
    std::string rows;
    long in_point = 0;
    try {
      RunSweep(*document, options, points, [&](const SweepRow& r) {
        if (in_point == 0 && !keep_going()) throw SweepInterrupted();
        rows += SweepCsvLine(r);
        if (++in_point == per_point) {
          deliver(r.point, rows);
          rows.clear();
          in_point = 0;
        }
      });
    } catch (const SweepInterrupted&) {
      // the points delivered so far are journaled; the session says how many
    }
  };
  const auto reference_note = [&](long failures, long rows) -> std::string {
    if (failures == 0) return "";
    // The integrated reference is integrated with each plant, so its drift can differ by run.
    return "hytrack sweep: " + std::to_string(failures) + " of " + std::to_string(rows) +
           " runs ended with reference_violates_assumption_1 (the reference's impacts accumulated: "
           "the end_time column says when); their rows say nothing about the laws" +
           (base_integrated_with_closed_form ? "; --set reference.source=analytic uses the closed form, which does not drift"
                                             : "") + "\n";
  };
  return RunSweepSession(o, definition, run, rank, ranks, reference_note);
}

}  // namespace hytrack::app

#include "compare_command.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <iostream>
#include <memory>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "arc_stream_writer.h"
#include "atomic_file.h"
#include "comparison_output.h"
#include "comparison_report.h"
#include "figure_writer.h"
#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/simulator.h"
#include "interrupt_guard.h"
#include "progress_meter.h"
#include "scenario_input.h"
#include "staged_directory.h"

namespace hytrack::app {

CLI::App* AddCompareCommand(CLI::App& app, CompareOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Run every controller on the same scenario (default: the paper's Section V bouncing ball),\n"
      "print a comparison, write summary.json, one CSV per controller and Figures 2-3.");
  CLI::Option* file =
      cmd->add_option("FILE", o->scenario, "YAML scenario file (default: the paper's example)")->check(CLI::ExistingFile);
  cmd->add_option("--scenario", o->scenario, "the same as FILE")->check(CLI::ExistingFile)->excludes(file);
  AddRunOptions(cmd, o);
  return cmd;
}

void AddRunOptions(CLI::App* cmd, CompareOptions* o) {
  auto mark = [o](const char* name) {
    return [o, name](const std::string&) { o->given.insert(name); };
  };
  // The scenario's values are the defaults, so --help shows none of its own.
  cmd->add_option("--set", o->sets,
                  "KEY=VALUE: override a scenario key, a number or a word (gains.P=synthesize, "
                  "solver.method=bdf); repeatable");
  cmd->add_option("--out", o->out, "output directory (replaced as a whole)")->capture_default_str();
  cmd->add_option("--controllers", o->controllers,
                  "comma-separated laws (default: the scenario's), from: " +
                      ControllerRegistry::BuiltIn().NameList())
      ->delimiter(',');
  cmd->add_option("--t-end", o->t_end, "horizon [s], > t0 (default: the scenario's t_end; the paper's is 30)")
      ->each(mark("t_end"));
  cmd->add_option("--dt", o->dt,
                  "output grid step [s], >= 0; 0 records only the start, the jump rows and the end "
                  "(default: the scenario's solver.output_dt; the paper's is 0.01)")
      ->each(mark("dt"));
  cmd->add_option("--rtol", o->rtol, "CVODE relative tolerance, > 0 (default: the scenario's solver.rtol, 1e-10)")
      ->each(mark("rtol"));
  cmd->add_option("--atol", o->atol, "CVODE absolute tolerance, > 0 (default: the scenario's solver.atol, 1e-10)")
      ->each(mark("atol"));
  cmd->add_option("--method", o->method,
                  "integrator: adams (CVODE, non-stiff), bdf (CVODE, stiff) or affine (exact flow of "
                  "an affine model) (default: the scenario's solver.method, adams)")
      ->each(mark("method"));
  cmd->add_option("--switching", o->switching,
                  "on a switching surface that both modes push into: filippov (slide on it), stop "
                  "(end the run there) or smooth (blend the modes over solver.smoothing_width) "
                  "(default: the scenario's solver.switching, filippov)")
      ->each(mark("switching"));
  cmd->add_option("--reference", o->reference,
                  "reference source: integrated (as in (6)) or analytic (closed form (15)) "
                  "(default: the scenario's reference.source, integrated)")
      ->each(mark("reference"));
  cmd->add_option("--format", o->formats,
                  "comma-separated output formats: csv (always written), mat (MATLAB, every arc and "
                  "the summary in results.mat)")
      ->delimiter(',')
      ->check(CLI::IsMember({"csv", "mat"}));
  cmd->add_flag("--no-plots", o->no_plots, "write the figure scripts and data but do not render");
  AddProgressIntervalOption(cmd, &o->progress_interval);
  AddAllowUnverifiedFlag(cmd, &o->allow_unverified);
}

void AddProgressIntervalOption(CLI::App* cmd, double* interval) {
  cmd->add_option("--progress-interval", *interval,
                  "seconds between progress lines on stderr when it is not a terminal (a run "
                  "that takes more than 2 s reports its simulated time, rate and ETA)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
}

void AddAllowUnverifiedFlag(CLI::App* cmd, bool* allow_unverified) {
  cmd->add_flag("--allow-unverified", *allow_unverified,
                "run laws whose P, k_p, k_d violate Theorem 2's conditions (with a warning)");
}

namespace {
// Grid rows per run above which compare and simulate refuse: rows are streamed to disk, about
// 200 bytes each, so 1e8 rows are 20 GB of CSV per law.
constexpr double kMaxGridRows = 1e8;

// The fewest bytes a CSV row takes: measured 170–190 with shortest round-trip numbers, rows of
// exact zeros are shorter. A run is refused only when even this much cannot fit.
constexpr double kMinRowBytes = 100.0;

// Refuses, before running, a comparison whose CSVs cannot fit in the free space where `dir`
// (the staging directory) lies: better at once than at 3 a.m. with a full disk.
bool CheckDiskSpace(const Scenario& scenario, const std::filesystem::path& dir,
                    const std::filesystem::path& target, std::string* error) {
  std::error_code ec;
  const std::filesystem::space_info space = std::filesystem::space(dir, ec);
  if (ec) return true;  // unknown: the writer reports a full disk if it happens
  const double rows = EstimatedGridRows(scenario) * static_cast<double>(scenario.controllers.size());
  const double need = rows * kMinRowBytes;
  if (need <= static_cast<double>(space.available)) return true;
  *error = "--out " + target.string() + ": this comparison writes at least " +
           FormatShortest(std::round(need / 1e6)) + " MB of CSV (" + FormatShortest(rows) +
           " grid rows of at least " + FormatShortest(kMinRowBytes) + " bytes), and its file system has " +
           FormatShortest(std::round(static_cast<double>(space.available) / 1e6)) +
           " MB free: use a larger --dt (solver.output_dt), --dt 0 for the jump rows only, or an --out with more room";
  return false;
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}
}  // namespace

// Library messages name C++ members ("SimulatorOptions::rtol = 0. ..."); a user wrote an option
// or a scenario key. Each member is named as the option when that option was given, else as
// the scenario key.
std::string NameOptions(std::string message, const CompareOptions& o) {
  struct Name {
    const char* member;
    const char* given;
    const char* option;
    const char* key;
  };
  static const Name kNames[] = {
      {"HybridProblem::t_end", "t_end", "--t-end", "t_end"},
      {"HybridProblem::reference_source", "reference", "--reference", "reference.source"},
      {"Scenario::t_end", "t_end", "--t-end", "t_end"},
      {"Scenario::controllers.name", "", "--controllers", "controllers"},
      {"Scenario::solver.method", "method", "--method", "solver.method"},
      {"SimulatorOptions::method", "method", "--method", "solver.method"},
      {"SimulatorOptions::rtol", "rtol", "--rtol", "solver.rtol"},
      {"SimulatorOptions::atol", "atol", "--atol", "solver.atol"},
      {"SimulatorOptions::output_dt", "dt", "--dt", "solver.output_dt"},
      {"Scenario::reference_source", "reference", "--reference", "reference.source"},
  };
  for (const Name& n : kNames) {
    const std::size_t at = message.find(n.member);
    if (at == std::string::npos) continue;
    const bool given = std::string(n.given).empty() ? !o.controllers.empty() : o.given.count(n.given) > 0;
    message.replace(at, std::string(n.member).size(), given ? n.option : n.key);
  }
  return message;
}

int RunCompare(const CompareOptions& o, const std::string& command) {
  Scenario scenario;
  try {
    scenario = LoadScenarioDocument(o.scenario).Build(ParseSetArguments(o.sets));
    // An option's own word in its message: "--method = 'foo'. Violated constraint: ...".
    auto parse = [](const char* option, auto parser, const std::string& text) {
      try {
        return parser(text);
      } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        throw std::invalid_argument(std::string(option) + what.substr(what.find(" = ")));
      }
    };
    if (o.given.count("t_end")) scenario.t_end = o.t_end;
    if (o.given.count("dt")) scenario.solver.output_dt = o.dt;
    if (o.given.count("rtol")) scenario.solver.rtol = o.rtol;
    if (o.given.count("atol")) scenario.solver.atol = o.atol;
    if (o.given.count("method")) scenario.solver.method = parse("--method", ParseIntegrationMethod, o.method);
    if (o.given.count("switching")) scenario.solver.switching = parse("--switching", ParseSwitchingRule, o.switching);
    if (o.given.count("reference")) {
      if (!scenario.has_reference()) {
        throw std::invalid_argument("--reference = '" + o.reference +
                                    "'. Violated constraint: a scenario with a reference (this one runs the plant alone).");
      }
      scenario.reference_source = parse("--reference", ParseReferenceSource, o.reference);
    }
    if (!o.controllers.empty()) scenario.SelectControllers(o.controllers);
    std::string error;
    if (!scenario.IsValid(&error)) throw std::invalid_argument(NameOptions(error, o));
    // Refuse before running what would not fit on a disk.
    if (!CheckGridSize(scenario, kMaxGridRows, &error)) throw std::invalid_argument(error);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hytrack " << command << ": " << NameOptions(e.what(), o) << "\n";
    return 2;
  }
  if (!GateTheoremTwo(scenario, o.allow_unverified, command, std::cerr)) return 2;
  ReportOptions report;
  report.out = o.out;
  report.render = !o.no_plots;
  report.mat = std::find(o.formats.begin(), o.formats.end(), "mat") != o.formats.end();
  report.progress_interval = o.progress_interval;
  return RunAndReport(scenario, report, command);
}

namespace {

// Runs every law of `scenario` with its rows and events streamed into `dir` (ArcStreamWriter):
// memory stays flat in the horizon. Stops after a run that a signal interrupted.
std::vector<ControllerRun> RunStreamed(const Scenario& scenario, const std::filesystem::path& dir,
                                       double progress_interval) {
  const Simulator simulator(scenario.solver);
  const int count = static_cast<int>(scenario.controllers.size());
  const TrackingYardstick yardstick = scenario.Yardstick();
  const ArcLayout layout = ArcLayout::Of(scenario);
  const double horizon = scenario.t_end - scenario.t0;
  // Silent for the first 2 s: a short run prints nothing.
  ProgressMeter meter("compare", "simulated s", progress_interval, 2.0);
  std::vector<ControllerRun> runs;
  for (int i = 0; i < count && InterruptGuard::Received() == 0; ++i) {
    ControllerRun run;
    run.spec = scenario.controllers[i];
    TrackingEvaluationOptions options = EvaluationOptionsFor(scenario, run.spec);
    options.keep_series = false;
    TrackingEvaluator evaluator(yardstick, options, scenario.t0, scenario.t_end);
    RunProgress progress{&meter, i, count, run.spec.name, scenario.t0, scenario.t_end,
                         i * horizon, count * horizon};
    ArcStreamWriter writer(dir, run.spec.name, layout, &evaluator, progress);
    run.result = simulator.Simulate(scenario.MakeProblem(run.spec), &writer);
    writer.Close();
    run.evaluation = evaluator.Finish(run.result);
    runs.push_back(std::move(run));
  }
  meter.Finish();
  return runs;
}

}  // namespace

int RunAndReport(const Scenario& scenario, const ReportOptions& options, const std::string& command) {
  std::unique_ptr<StagedDirectory> staged;
  try {
    staged = std::make_unique<StagedDirectory>(options.out);
  } catch (const std::exception& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 4;
  }
  const std::filesystem::path& dir = staged->path();
  std::string error;
  if (!CheckDiskSpace(scenario, dir, staged->target(), &error)) {
    std::cerr << "hytrack " << command << ": " << error << "\n";
    return 4;
  }
  // Messages name the output directory, not its staging name.
  auto in_target = [&](std::string text) {
    for (std::size_t at; (at = text.find(dir.string())) != std::string::npos;) {
      text.replace(at, dir.string().size(), staged->target().string());
    }
    return text;
  };
  const InterruptGuard interrupt;
  std::vector<ControllerRun> runs;
  try {
    runs = RunStreamed(scenario, dir, options.progress_interval);
  } catch (const std::invalid_argument& e) {  // a problem the simulator refuses
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {  // a file that cannot be written
    std::cerr << "hytrack " << command << ": " << in_target(e.what()) << " (the previous output is kept)\n";
    return 4;
  }
  // A signal counts when it stopped a run or kept a law from running.
  const bool stopped = runs.size() < scenario.controllers.size() ||
                       (!runs.empty() && runs.back().result.status == SimulationStatus::kInterrupted);
  const int signal = stopped ? InterruptGuard::Received() : 0;
  std::cout << ScenarioLine(scenario) << "\n\n" << ComparisonTable(runs);
  std::vector<std::string> not_run;
  for (std::size_t i = runs.size(); i < scenario.controllers.size(); ++i) {
    not_run.push_back(scenario.controllers[i].name);
  }
  try {
    ComparisonOutput output;
    // Interrupted: the scripts and data, but no rendering of what may be a long arc.
    output.render = options.render && signal == 0;
    output.mat = options.mat;
    output.not_run = not_run;
    const std::string note = in_target(output.Write(dir, scenario, runs));
    staged->Commit();
    if (!note.empty()) std::cerr << note;
    std::cout << "\nwrote " << (staged->target() / "summary.json").string() << ", " << runs.size()
              << (runs.size() == 1 ? " CSV file" : " CSV files") << " with their event logs and figures in " << staged->target().string()
              << "\n";
  } catch (const std::exception& e) {
    std::cerr << "hytrack " << command << ": " << in_target(e.what()) << "\n";
    return 4;
  }
  if (signal != 0) {
    std::cerr << "hytrack " << command << ": interrupted by " << InterruptGuard::Name(signal)
              << (runs.empty() ? std::string() : " at t = " + FormatShortest(runs.back().result.end_time) +
                                                     " of law " + runs.back().spec.name)
              << (not_run.empty() ? std::string() : "; not run: " + Join(not_run))
              << " (the arcs up to there are written, with status interrupted)\n";
    return InterruptGuard::ExitCode(signal);
  }
  for (const ControllerRun& run : runs) {
    if (!run.result.ReachedEnd()) {
      std::cerr << "hytrack " << command << ": " << run.spec.name << " ended early: "
                << run.result.message << " (the arc up to there is written)\n";
      return 3;
    }
  }
  return 0;
}

}  // namespace hytrack::app

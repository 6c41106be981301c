#include "compare_command.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "atomic_file.h"
#include "comparison_report.h"
#include "figure_writer.h"
#include "hytrack/controllers/controller_registry.h"
#include "hytrack/models/validation.h"
#include "scenario_input.h"
#include "staged_directory.h"

namespace hytrack::app {

CLI::App* AddCompareCommand(CLI::App& app, CompareOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Run every controller on the same scenario (default: the paper's Section V bouncing ball),\n"
      "print a comparison, write summary.json, one CSV per controller and Figures 2-3.");
  auto mark = [o](const char* name) {
    return [o, name](const std::string&) { o->given.insert(name); };
  };
  cmd->add_option("--scenario", o->scenario, "YAML scenario file (default: the paper's example)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "KEY=VALUE: override a numeric scenario key (repeatable)");
  cmd->add_option("--out", o->out, "output directory (replaced as a whole)")->capture_default_str();
  cmd->add_option("--controllers", o->controllers,
                  "comma-separated laws (default: the scenario's), from: " +
                      ControllerRegistry::BuiltIn().NameList())
      ->delimiter(',');
  cmd->add_option("--t-end", o->t_end, "horizon [s], > t0")->capture_default_str()->each(mark("t_end"));
  cmd->add_option("--dt", o->dt, "output grid step [s], > 0")->capture_default_str()->each(mark("dt"));
  cmd->add_option("--rtol", o->rtol, "CVODE relative tolerance, > 0")->capture_default_str()->each(mark("rtol"));
  cmd->add_option("--atol", o->atol, "CVODE absolute tolerance, > 0")->capture_default_str()->each(mark("atol"));
  cmd->add_option("--method", o->method,
                  "integrator: adams (CVODE, non-stiff), bdf (CVODE, stiff) or affine (exact flow of an affine model)")
      ->capture_default_str()->each(mark("method"));
  cmd->add_option("--switching", o->switching,
                  "on a switching surface that both modes push into: filippov (slide on it), stop "
                  "(end the run there) or smooth (blend the modes over solver.smoothing_width)")
      ->capture_default_str()->each(mark("switching"));
  cmd->add_option("--reference", o->reference,
                  "reference source: integrated (as in (6)) or analytic (closed form (15))")
      ->capture_default_str()->each(mark("reference"));
  cmd->add_flag("--no-plots", o->no_plots, "write the figure scripts and data but do not render");
  AddAllowUnverifiedFlag(cmd, &o->allow_unverified);
  return cmd;
}

void AddAllowUnverifiedFlag(CLI::App* cmd, bool* allow_unverified) {
  cmd->add_flag("--allow-unverified", *allow_unverified,
                "run laws whose P, k_p, k_d violate Theorem 2's conditions (with a warning)");
}

namespace {
// Grid rows per run above which compare and simulate refuse (about 100 bytes each in memory).
constexpr double kMaxGridRows = 1e8;
}  // namespace

int RunCompare(const CompareOptions& o, const std::string& command) {
  Scenario scenario;
  try {
    scenario = LoadScenarioDocument(o.scenario).Build(ParseSetArguments(o.sets));
    if (o.given.count("t_end")) scenario.t_end = o.t_end;
    if (o.given.count("dt")) {
      if (!(o.dt > 0.0)) {
        throw std::invalid_argument("--dt = " + FormatShortest(o.dt) + ". Violated constraint: dt > 0.");
      }
      scenario.solver.output_dt = o.dt;
    }
    if (o.given.count("rtol")) scenario.solver.rtol = o.rtol;
    if (o.given.count("atol")) scenario.solver.atol = o.atol;
    if (o.given.count("method")) scenario.solver.method = ParseIntegrationMethod(o.method);
    if (o.given.count("switching")) scenario.solver.switching = ParseSwitchingRule(o.switching);
    if (o.given.count("reference")) scenario.reference_source = ParseReferenceSource(o.reference);
    if (!o.controllers.empty()) scenario.SelectControllers(o.controllers);
    std::string error;
    if (!scenario.IsValid(&error)) throw std::invalid_argument(error);
    // Refuse before running what would not fit: every row is held until the run ends.
    if (!CheckGridSize(scenario, kMaxGridRows, &error)) throw std::invalid_argument(error);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 2;
  }
  if (!GateTheoremTwo(scenario, o.allow_unverified, command, std::cerr)) return 2;
  return RunAndReport(scenario, o.out, !o.no_plots, command);
}

int RunAndReport(const Scenario& scenario, const std::string& out, bool render,
                 const std::string& command) {
  std::unique_ptr<StagedDirectory> staged;
  try {
    staged = std::make_unique<StagedDirectory>(out);
  } catch (const std::exception& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 4;
  }
  const std::vector<ControllerRun> runs = RunComparison(scenario);
  std::cout << "Scenario '" << scenario.name << "': t in [" << scenario.t0 << ", " << scenario.t_end
            << "], x(0) = (" << scenario.x0(0) << ", " << scenario.x0(1) << "), reference "
            << ToString(scenario.reference_source) << ", " << ToString(scenario.solver.method)
            << " rtol = " << scenario.solver.rtol << ", atol = " << scenario.solver.atol << "\n\n"
            << ComparisonTable(runs);
  try {
    const std::filesystem::path& dir = staged->path();
    for (const ControllerRun& run : runs) WriteFileAtomically(dir / (run.spec.name + ".csv"), ArcCsv(run));
    std::string note = FigureWriter(dir).Write(runs, render);
    for (std::size_t at; (at = note.find(dir.string())) != std::string::npos;) {
      note.replace(at, dir.string().size(), staged->target().string());
    }
    WriteFileAtomically(dir / "summary.json", SummaryJson(scenario, runs).dump(2) + "\n");
    staged->Commit();
    if (!note.empty()) std::cerr << note;
    std::cout << "\nwrote " << (staged->target() / "summary.json").string() << ", " << runs.size()
              << " CSV files and figures in " << staged->target().string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 4;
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
